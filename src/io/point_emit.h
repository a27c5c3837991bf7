// Internal to src/io: the checks every reader applies to a record before handing it out, so that all
// formats treat bad values alike and keep ReadStats the same way.
#pragma once

#include "geom/point_set.h"
#include "io/point_source.h"

#include <algorithm>
#include <cmath>

namespace ps::detail {

inline bool all_finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

/// `n` scaled to unit length, or the zero vector (= unknown) when it is zero-length or not finite.
inline glm::vec3 unit_or_zero(const glm::dvec3& n) {
  if (!all_finite(n)) return glm::vec3(0.0f);
  const double m = std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)});
  if (!(m > 0.0)) return glm::vec3(0.0f);
  const glm::dvec3 s = n / m;  // avoids overflow/underflow in the length
  return glm::vec3(s / std::sqrt(glm::dot(s, s)));
}

/// Counts one record and appends it to `out` unless its position is not finite. The normal is
/// normalized (zero and counted in stats.normals_invalid when it cannot be); `normal`/`color` are used
/// only when the source has that attribute. Returns true when the point was handed out.
inline bool emit_point(PointSet& out, ReadStats& stats, bool has_normals, bool has_colors, const glm::dvec3& p,
                       const glm::dvec3& normal, const glm::u8vec3& color) {
  ++stats.records;
  if (!all_finite(p)) {
    ++stats.skipped_nonfinite;
    return false;
  }
  out.positions.push_back(p);
  if (has_normals) {
    const glm::vec3 n = unit_or_zero(normal);
    if (n == glm::vec3(0.0f)) ++stats.normals_invalid;
    out.normals.push_back(n);
  }
  if (has_colors) out.colors.push_back(color);
  ++stats.accepted;
  return true;
}

/// A colour channel given as a real number in [0, 1], scaled to 8 bits (clamped; NaN gives 0).
inline std::uint8_t unit_to_8bit(double v) {
  if (!(v > 0.0)) return 0;
  if (v >= 1.0) return 255;
  return static_cast<std::uint8_t>(std::lround(v * 255.0));
}

}  // namespace ps::detail
