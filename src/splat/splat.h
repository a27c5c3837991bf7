// The Phong splat (Botsch, Spernat, Kobbelt 2004, Sec. 3): an ellipse in object space with a linearly
// varying normal field, a colour and up to two clip lines.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>

#include <array>
#include <vector>

namespace ps {

/// A clip line in the splat's (u, v) parameters (Sec. 4): the point is clipped where a*u + b*v + c < 0.
/// (0, 0, 1) is the inactive line that clips nothing.
struct ClipLine {
  float a = 0.0f, b = 0.0f, c = 1.0f;
  bool active() const { return a != 0.0f || b != 0.0f; }
  /// True where the point with parameters (u, v) is kept.
  bool keeps(double u, double v) const { return a * u + b * v + c >= 0.0; }
};

/// One Phong splat.
/// Geometry, Eq. 1: for a point q, u = U.(q - c) / r_u and v = V.(q - c) / r_v with U = axis_u / r_u,
/// V = axis_v / r_v, r_u = |axis_u|, r_v = |axis_v|; q projects inside iff u^2 + v^2 <= 1.
/// Normal field, Eq. 2: N(u, v) = normal + u * alpha * U + v * beta * V (unnormalized).
/// `normal` (n-bar) is stored at unit length; alpha and beta are scaled to match.
struct Splat {
  glm::dvec3 center{0.0};    ///< c, object space
  glm::vec3 axis_u{0.0f};    ///< U * r_u; orthogonal to axis_v; r_u >= 0
  glm::vec3 axis_v{0.0f};    ///< V * r_v
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  ///< n-bar, the normal at the centre, unit length
  float alpha = 0.0f;        ///< tilt of the normal along U per unit of u
  float beta = 0.0f;         ///< tilt of the normal along V per unit of v
  glm::u8vec3 color{200};    ///< sRGB
  std::array<ClipLine, 2> clip{};

  double radius_u() const { return glm::length(glm::dvec3(axis_u)); }
  double radius_v() const { return glm::length(glm::dvec3(axis_v)); }
  /// Unit normal of the supporting plane, U x V.
  glm::dvec3 plane_normal() const;
  /// Half the ellipse's extent along each world axis: c +- sqrt(U_i^2 + V_i^2) bounds c + cos t U + sin t V
  /// exactly (before rounding).
  glm::dvec3 half_extent() const {
    const glm::dvec3 u(axis_u), v(axis_v);
    return glm::sqrt(u * u + v * v);
  }
  /// Eq. 1 parameters (u, v) of q (orthogonal projection for points off the plane). Radii must be > 0.
  glm::dvec2 params(const glm::dvec3& q) const;
  /// Signed distance of q from the supporting plane, along plane_normal().
  double plane_distance(const glm::dvec3& q) const;
  /// Eq. 2 evaluated and normalized at (u, v).
  glm::dvec3 normal_at(double u, double v) const;
  /// True where q projects inside the ellipse (with relative slack `tol` on u^2+v^2) and no clip line
  /// removes it.
  bool covers(const glm::dvec3& q, double tol = 0.0) const;
  /// True where neither clip line removes the point with parameters (u, v) (the ellipse is not tested).
  bool kept_by_clips(double u, double v) const { return clip[0].keeps(u, v) && clip[1].keeps(u, v); }
  int clip_count() const { return int(clip[0].active()) + int(clip[1].active()); }
};

/// Splat::params and Splat::covers for many points against one splat: the same arithmetic (the same bits;
/// Splat's own functions call it), with the axes converted and their squared lengths computed once
/// instead of per point. `splat` must outlive it, unchanged.
struct SplatParams {
  explicit SplatParams(const Splat& s)
      : splat(s), center(s.center), au(s.axis_u), av(s.axis_v), uu(glm::dot(au, au)), vv(glm::dot(av, av)) {}
  /// Eq. 1 parameters (u, v) of q, as Splat::params.
  glm::dvec2 operator()(const glm::dvec3& q) const {
    const glm::dvec3 d = q - center;
    return {uu > 0.0 ? glm::dot(au, d) / uu : 0.0, vv > 0.0 ? glm::dot(av, d) / vv : 0.0};
  }
  /// Splat::covers(q, tol) given q's parameters `uv`.
  bool covers(const glm::dvec2& uv, double tol = 0.0) const {
    return uu > 0.0 && vv > 0.0 && !(glm::dot(uv, uv) > 1.0 + tol) && splat.kept_by_clips(uv.x, uv.y);
  }
  const Splat& splat;
  glm::dvec3 center, au, av;
  double uu, vv;
};

/// `rings` x `spokes` points spread evenly by area over the unit disc of (u, v): ring i at radius
/// sqrt((i + 1/2) / rings), odd rings turned by half a spoke. Each stands for 1 / (rings * spokes) of it.
std::vector<glm::dvec2> unit_disc_points(int rings, int spokes);

}  // namespace ps
