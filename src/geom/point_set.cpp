#include "geom/point_set.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>

namespace ps {

void PointSet::append(const PointSet& other) {
  const std::size_t before = size();
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  const bool want_normals = has_normals() || other.has_normals();
  const bool want_colors = has_colors() || other.has_colors();
  if (want_normals) {
    normals.resize(before, glm::vec3(0.0f));
    if (other.has_normals())
      normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    normals.resize(size(), glm::vec3(0.0f));
  }
  if (want_colors) {
    colors.resize(before, glm::u8vec3(128));
    if (other.has_colors()) colors.insert(colors.end(), other.colors.begin(), other.colors.end());
    colors.resize(size(), glm::u8vec3(128));
  }
}

Bounds bounds_of(const std::vector<glm::dvec3>& positions) {
  Bounds b;
  for (const auto& p : positions) b.extend(p);
  return b;
}

std::size_t drop_duplicate_positions(PointSet& points) {
  const std::size_t n = points.size();
  if (n < 2) return 0;
  // One pass over an open-addressing table of the positions seen (their bit patterns, -0 as +0), so that
  // each repeat of an earlier position is found in expected constant time (a sort by position cost 2%
  // of a terrain build).
  auto bits = [&](std::uint32_t i) {
    const glm::dvec3& p = points.positions[i];
    return std::array<std::uint64_t, 3>{std::bit_cast<std::uint64_t>(p.x + 0.0), std::bit_cast<std::uint64_t>(p.y + 0.0),
                                        std::bit_cast<std::uint64_t>(p.z + 0.0)};
  };
  auto mix = [](std::uint64_t h) {  // splitmix64's finalizer
    h ^= h >> 30, h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27, h *= 0x94d049bb133111ebull;
    return h ^ (h >> 31);
  };
  const std::size_t capacity = std::bit_ceil(2 * n);
  const std::size_t mask = capacity - 1;
  constexpr std::uint32_t kEmpty = 0xffffffffu;
  std::vector<std::uint32_t> table(capacity, kEmpty);
  std::vector<std::uint8_t> drop(n, 0);
  std::size_t dropped = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto key = bits(i);
    std::size_t h = mix(key[0] ^ mix(key[1] ^ mix(key[2]))) & mask;
    for (;; h = (h + 1) & mask) {
      if (table[h] == kEmpty) {
        table[h] = i;
        break;
      }
      if (bits(table[h]) == key) {  // a later index of the same position
        drop[i] = 1, ++dropped;
        break;
      }
    }
  }
  if (!dropped) return 0;
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (drop[i]) continue;
    points.positions[w] = points.positions[i];
    if (points.has_normals()) points.normals[w] = points.normals[i];
    if (points.has_colors()) points.colors[w] = points.colors[i];
    ++w;
  }
  points.positions.resize(w);
  if (points.has_normals()) points.normals.resize(w);
  if (points.has_colors()) points.colors.resize(w);
  return dropped;
}

}  // namespace ps
