// Camera walks for soak runs, shared by tests and benchmarks (no test-only dependencies).
#pragma once

#include "geom/point_set.h"
#include "render/camera.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ps::test {

/// A seeded random walk around `bounds`, for soak runs: the eye wanders on spheres about a target that
/// itself wanders inside the bounds, its distance between 0.1 and 1.5 diagonals, so that the cut keeps
/// refining and coarsening (loads and evictions in every stretch). `up` is the walk's vertical.
inline std::vector<render::Camera> random_walk(const Bounds& bounds, int count, std::uint64_t seed,
                                              const glm::dvec3& up = {0.0, 0.0, 1.0}) {
  std::uint64_t state = seed * 0x9E3779B97F4A7C15ull + 1;
  auto uniform = [&] {  // splitmix64 -> [-1, 1)
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) / double(1ull << 52) - 1.0;
  };
  const glm::dvec3 c = bounds.center(), e = bounds.extent();
  const double diag = glm::length(e);
  const glm::dvec3 u = glm::normalize(up);
  const glm::dvec3 a = glm::normalize(glm::cross(u, std::abs(u.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
  const glm::dvec3 b = glm::cross(u, a);
  glm::dvec3 target = c;
  double azimuth = 0.0, elevation = 0.6, distance = 0.8 * diag;
  std::vector<render::Camera> path;
  for (int i = 0; i < count; ++i) {
    azimuth += 0.05 * uniform();
    elevation = std::clamp(elevation + 0.02 * uniform(), 0.15, 1.3);
    distance = std::clamp(distance * (1.0 + 0.03 * uniform()), 0.1 * diag, 1.5 * diag);
    target = glm::clamp(target + 0.01 * diag * glm::dvec3(uniform(), uniform(), uniform()), bounds.min, bounds.max);
    render::Camera cam;
    cam.target = target;
    cam.eye = target + distance * (std::cos(elevation) * (std::cos(azimuth) * a + std::sin(azimuth) * b) +
                                   std::sin(elevation) * u);
    cam.up = u;
    cam.fov_y_deg = 45.0;
    path.push_back(cam);
  }
  return path;
}

}  // namespace ps::test
