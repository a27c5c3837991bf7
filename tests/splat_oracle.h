// An independent judge of coverage: is a sample on a splat? Written from the paper's definition of a
// splat (Botsch, Spernat, Kobbelt 2004, Sec. 3: an ellipse with centre c and tangent axes u, v of radii
// a = |u|, b = |v| in the plane through c they span; Sec. 4: clip lines in the ellipse's normalized
// parameters) and the fields of ps::Splat only. It calls none of Splat's functions (covers, params,
// plane_distance, plane_normal, kept_by_clips) nor SplatParams, which the cover algorithm itself uses, so a
// bug there cannot hide in the judgment.
#pragma once

#include "splat/splat.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace ps::test {

/// Where a point lies relative to one splat, from the splat's fields.
struct OracleFootprint {
  bool valid = false;     ///< both radii > 0 (else there is no ellipse)
  double distance = 0.0;  ///< |distance of p from the splat's plane|
  double level = 0.0;     ///< (x/a)^2 + (y/b)^2 of p's orthogonal projection onto the plane
  bool clipped = false;   ///< an active clip line removes the projection
};

inline OracleFootprint oracle_footprint(const Splat& s, const glm::dvec3& p) {
  OracleFootprint f;
  const glm::dvec3 U(double(s.axis_u.x), double(s.axis_u.y), double(s.axis_u.z));
  const glm::dvec3 V(double(s.axis_v.x), double(s.axis_v.y), double(s.axis_v.z));
  const double a = std::sqrt(U.x * U.x + U.y * U.y + U.z * U.z);
  const double b = std::sqrt(V.x * V.x + V.y * V.y + V.z * V.z);
  if (!(a > 0.0) || !(b > 0.0)) return f;
  f.valid = true;
  const glm::dvec3 eu = U / a, ev = V / b;
  // The plane's unit normal, eu x ev written out.
  glm::dvec3 n(eu.y * ev.z - eu.z * ev.y, eu.z * ev.x - eu.x * ev.z, eu.x * ev.y - eu.y * ev.x);
  n /= std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  const glm::dvec3 d = p - s.center;
  const double h = d.x * n.x + d.y * n.y + d.z * n.z;
  f.distance = std::abs(h);
  const glm::dvec3 q = d - h * n;  // the projection onto the plane, relative to the centre
  const double x = q.x * eu.x + q.y * eu.y + q.z * eu.z;  // tangent coordinates along u and v
  const double y = q.x * ev.x + q.y * ev.y + q.z * ev.z;
  const double xu = x / a, yv = y / b;  // the ellipse's normalized parameters
  f.level = xu * xu + yv * yv;
  // Sec. 4: a line A u + B v + C = 0 in those parameters; the side where it is negative is cut away.
  // The line (0, 0, C) is the inactive one.
  for (const ClipLine& l : s.clip)
    if ((l.a != 0.0f || l.b != 0.0f) && double(l.a) * xu + double(l.b) * yv + double(l.c) < 0.0) f.clipped = true;
  return f;
}

/// p lies within `epsilon` of the splat's plane (relative slack 1e-9) and projects inside its clipped
/// ellipse (level at most 1 + `level_slack`).
inline bool oracle_covers(const Splat& s, const glm::dvec3& p, double epsilon, double level_slack = 1e-9) {
  const OracleFootprint f = oracle_footprint(s, p);
  return f.valid && f.distance <= epsilon * (1.0 + 1e-9) && f.level <= 1.0 + level_slack && !f.clipped;
}

/// The cosine of the angle between a splat's two axes (0 for the orthogonal frame the definition needs;
/// 1 when an axis is zero).
inline double oracle_axes_cosine(const Splat& s) {
  const glm::dvec3 U(s.axis_u), V(s.axis_v);
  const double a = std::sqrt(U.x * U.x + U.y * U.y + U.z * U.z), b = std::sqrt(V.x * V.x + V.y * V.y + V.z * V.z);
  if (!(a > 0.0) || !(b > 0.0)) return 1.0;
  return std::abs(U.x * V.x + U.y * V.y + U.z * V.z) / (a * b);
}

/// Brute force over all splats: the number of `points` that no splat covers (oracle_covers).
inline std::size_t oracle_uncovered(const std::vector<glm::dvec3>& points, const std::vector<Splat>& splats,
                                    double epsilon, double level_slack = 1e-9) {
  std::vector<double> reach(splats.size());
  for (std::size_t i = 0; i < splats.size(); ++i) {
    const glm::dvec3 U(splats[i].axis_u), V(splats[i].axis_v);
    // Every covered point lies within max(a, b) of the centre in the plane and epsilon off it.
    reach[i] = std::sqrt(std::max(glm::dot(U, U), glm::dot(V, V))) * (1.0 + 1e-6) +
               2.0 * epsilon;
  }
  std::size_t missing = 0;
  for (const glm::dvec3& p : points) {
    bool ok = false;
    for (std::size_t i = 0; i < splats.size() && !ok; ++i) {
      const glm::dvec3 d = p - splats[i].center;
      if (d.x * d.x + d.y * d.y + d.z * d.z > reach[i] * reach[i]) continue;
      ok = oracle_covers(splats[i], p, epsilon, level_slack);
    }
    missing += !ok;
  }
  return missing;
}

}  // namespace ps::test
