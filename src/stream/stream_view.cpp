#include "stream/stream_view.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace ps::stream {

double StreamView::pixels_per_unit_at_unit_distance() const {
  return double(viewport_height) / (2.0 * std::tan(0.5 * fov_y_deg * std::numbers::pi / 180.0));
}

Frustum frustum_of(const StreamView& v) {
  // Eye-space planes through the eye, turned into world space: a plane with eye-space normal m is
  // m . (R (p - eye)) >= 0, i.e. (R^T m) . p - (R^T m) . eye >= 0.
  const double ty = std::tan(0.5 * v.fov_y_deg * std::numbers::pi / 180.0), tx = ty * v.aspect;
  const glm::dvec3 eye_normals[4] = {
      {1.0, 0.0, -tx},   // left:   x >= -tx * (-z)
      {-1.0, 0.0, -tx},  // right
      {0.0, 1.0, -ty},   // bottom
      {0.0, -1.0, -ty},  // top
  };
  const glm::dmat3 to_world = glm::transpose(v.rotation);
  Frustum f;
  for (const glm::dvec3& m : eye_normals) {
    const glm::dvec3 n = glm::normalize(to_world * m);
    f.planes[std::size_t(f.count++)] = glm::dvec4(n, -glm::dot(n, v.eye));
  }
  if (v.near > 0.0) {
    const glm::dvec3 forward = -glm::dvec3(v.rotation[0][2], v.rotation[1][2], v.rotation[2][2]);
    f.planes[std::size_t(f.count++)] = glm::dvec4(forward, -glm::dot(forward, v.eye) - v.near);
  }
  return f;
}

bool intersects(const Frustum& f, const Bounds& b) {
  if (b.empty()) return false;
  for (int i = 0; i < f.count; ++i) {
    const glm::dvec4& p = f.planes[std::size_t(i)];
    // The box corner farthest along the plane normal (the "positive vertex").
    const glm::dvec3 corner(p.x >= 0.0 ? b.max.x : b.min.x, p.y >= 0.0 ? b.max.y : b.min.y,
                            p.z >= 0.0 ? b.max.z : b.min.z);
    if (p.x * corner.x + p.y * corner.y + p.z * corner.z + p.w < 0.0) return false;
  }
  return true;
}

double distance_to_box(const glm::dvec3& p, const Bounds& b) {
  const glm::dvec3 d = glm::max(glm::max(b.min - p, p - b.max), glm::dvec3(0.0));
  return std::sqrt(glm::dot(d, d));
}

double projected_error_px(const StreamView& v, double error, const Bounds& box) {
  const double d = distance_to_box(v.eye, box);
  if (!(d > 0.0)) return std::numeric_limits<double>::infinity();
  return error * v.pixels_per_unit_at_unit_distance() / d;
}

}  // namespace ps::stream
