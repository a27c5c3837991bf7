// Minimum-area enclosing ellipse with prescribed axis directions (the splat's tangent frame).
#pragma once

#include <glm/glm.hpp>

#include <span>

namespace ps {

/// An ellipse whose axes are the coordinate axes of the 2-d frame it was fitted in.
struct AxisEllipse {
  glm::dvec2 center{0.0};
  double radius_x = 0.0;
  double radius_y = 0.0;
  double area() const;
  /// ((x - cx) / rx)^2 + ((y - cy) / ry)^2; <= 1 inside. Radii must be > 0.
  double level(const glm::dvec2& p) const;
};

/// The axis-aligned ellipse of (near) minimum area that contains every point of `points`, found as
/// min over the aspect ratio k of (minimum enclosing circle of (x, k*y)), with Welzl's algorithm for the
/// circle and golden-section search over log k. The area is convex in log k (the feasible set of
/// (log 1/rx, log 1/ry) is convex), so the search finds the optimum; the result is within 1e-7 relative
/// area of it, then inflated by 2e-6 so that the containment survives rounding to float.
/// Every input point satisfies level(p) <= 1. Both radii are at least `min_radius` (>= 0): clusters of
/// one point or of collinear points would otherwise get zero radii. Empty input gives a zero ellipse.
AxisEllipse min_enclosing_axis_ellipse(std::span<const glm::dvec2> points, double min_radius);

/// Smallest circle containing all points (Welzl 1991, iterative move-to-front form, expected O(n) for the
/// deterministic shuffle it applies). Returns the centre in .xy and the radius in .z.
glm::dvec3 min_enclosing_circle(std::span<const glm::dvec2> points);

}  // namespace ps
