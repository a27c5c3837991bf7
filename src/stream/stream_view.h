// What the streaming runtime needs to know of a camera: where it is, where it looks, and how many pixels
// an object-space length becomes at a distance. Double precision throughout (store coordinates may be UTM
// or ECEF); no GL.
#pragma once

#include "geom/point_set.h"

#include <glm/glm.hpp>

#include <array>

namespace ps::stream {

/// A pinhole view in store coordinates. `rotation` is world-to-eye (rows: right, up, back), as
/// render::Camera::rotation() returns it; the eye looks down -z of eye space.
struct StreamView {
  glm::dvec3 eye{0.0};
  glm::dmat3 rotation{1.0};
  double fov_y_deg = 40.0;
  double aspect = 1.0;        ///< width / height
  int viewport_height = 600;  ///< pixels
  double near = 0.0;          ///< near plane distance (> 0); 0 = no near plane culling

  /// Pixels per object unit at distance 1 along the view axis: viewport_height / (2 tan(fov_y / 2)).
  double pixels_per_unit_at_unit_distance() const;
};

/// The view's frustum as inward-facing planes (a, b, c, d): a point p is inside a plane when
/// a p.x + b p.y + c p.z + d >= 0. Left, right, bottom, top, and near when the view has one.
struct Frustum {
  std::array<glm::dvec4, 5> planes{};
  int count = 0;
};
Frustum frustum_of(const StreamView& view);

/// False only when `box` lies entirely outside one plane (conservative: may say true for a box that
/// misses the frustum near its corners).
bool intersects(const Frustum& frustum, const Bounds& box);

/// Euclidean distance from `p` to the nearest point of `box` (0 inside).
double distance_to_box(const glm::dvec3& p, const Bounds& box);

/// Screen-space error in pixels: `geometric_error` (object units) projected at the nearest point of `box`,
/// error * pixels_per_unit_at_unit_distance / distance (after Cesium 3D Tiles' screen-space error, with the
/// distance to the box instead of to a bounding sphere). Infinite when the eye is inside the box.
double projected_error_px(const StreamView& view, double geometric_error, const Bounds& box);

}  // namespace ps::stream
