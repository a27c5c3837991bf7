// Splats placed in octree nodes, for the compact encoding's test (tests/test_splat_compact.cpp) and its
// report (tools/bench/report_compact.cpp), which must measure the same placements.
#pragma once

#include "geom/random.h"
#include "splat/compact_splat.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ps::test {

/// A splat with the node it is encoded relative to and the child octant its centre lies in.
struct Placed {
  Splat splat;
  NodeFrame frame;
  std::uint8_t octant;
};

/// Splats of a cover placed in the cells of an octree over their centres, `depth` levels down; each
/// keeps the child octant its centre lies in. Colours are random (from `seed`), to check that they survive.
inline std::vector<Placed> place(const std::vector<Splat>& splats, int depth, std::uint64_t seed) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const Splat& s : splats) lo = glm::min(lo, s.center), hi = glm::max(hi, s.center);
  const double size = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}) * 1.01;
  const glm::dvec3 origin = 0.5 * (lo + hi) - 0.5 * size;
  const double cell = size / double(1 << depth);
  SplitMix64 rng(seed);
  std::vector<Placed> out;
  for (Splat s : splats) {
    const glm::dvec3 i = glm::clamp(glm::floor((s.center - origin) / cell), 0.0, double((1 << depth) - 1));
    const NodeFrame f{origin + i * cell, origin + (i + 1.0) * cell};
    const glm::dvec3 mid = 0.5 * (f.min + f.max);
    const int oct = int(s.center.x >= mid.x) | int(s.center.y >= mid.y) << 1 | int(s.center.z >= mid.z) << 2;
    s.color = {std::uint8_t(rng.next()), std::uint8_t(rng.next()), std::uint8_t(rng.next())};
    out.push_back({s, f, std::uint8_t(oct)});
  }
  return out;
}

/// The angle between two vectors, accurate near 0 and pi.
inline double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}
/// A float vector as a unit double vector.
inline glm::dvec3 dir(const glm::vec3& v) {
  return glm::normalize(glm::dvec3(v));
}
/// The node scale S of the compact encoding, derived independently of it: the power of two with
/// S/2 <= largest extent < S.
inline double scale_of(const NodeFrame& f) {
  const glm::dvec3 e = f.max - f.min;
  const double m = std::max({e.x, e.y, e.z});
  return m > 0.0 ? std::exp2(std::floor(std::log2(m)) + 1.0) : 1.0;
}

/// Largest value and root mean square of a series of errors.
struct Stat {
  double max = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  void add(double x) {
    max = std::max(max, x);
    sum2 += x * x;
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum2 / double(n)) : 0.0; }
};

/// A random unit vector (rejection sampling in the unit ball).
inline glm::dvec3 random_unit(SplitMix64& rng) {
  for (;;) {
    const glm::dvec3 p(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (glm::length(p) > 0.1 && glm::length(p) <= 1.0) return glm::normalize(p);
  }
}

}  // namespace ps::test
