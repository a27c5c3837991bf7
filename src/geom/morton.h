// Morton (Z-order) codes: spatially coherent, deterministic orders for samples and octree keys.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace ps {

/// Interleaves the low 21 bits of x, y, z (x in bit 0, y in bit 1, z in bit 2, ...).
std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z);

/// Indices 0..n-1 sorted along a Morton curve over the positions' bounding box (21 bits per axis), ties
/// by index: deterministic whatever the thread count. Runs in parallel.
std::vector<std::uint32_t> morton_order(const std::vector<glm::dvec3>& positions);

}  // namespace ps
