// Cameras in the input's own (double) coordinates, and the matrices the GPU gets from them.
#pragma once

#include "geom/point_set.h"

#include <glm/glm.hpp>

#include <string>

namespace ps::render {

/// A pinhole camera. All positions in object space, double precision.
struct Camera {
  glm::dvec3 eye{0.0, 0.0, 1.0};
  glm::dvec3 target{0.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fov_y_deg = 40.0;  ///< vertical field of view
  double near = 0.0;        ///< near plane distance; 0 = automatic (a small fraction of the distance to target)
  double far = 0.0;         ///< informational: the projection is reversed-Z with far at infinity

  /// World-to-eye rotation (rows: right, up, back), orthonormal. Throws std::invalid_argument when eye ==
  /// target or up is parallel to the view direction.
  glm::dmat3 rotation() const;
  double near_plane() const;
  /// Reversed-Z perspective with the far plane at infinity: ndc z = near / -z_eye, in [0, 1]
  /// (with glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE), depth test GREATER, clear depth 0).
  glm::dmat4 projection(double aspect) const;
};

/// A camera orbiting the bounding sphere of `bounds` at azimuth/elevation (degrees) around `up`, at the
/// distance where the sphere just fills the narrower field of view.
Camera orbit_camera(const Bounds& bounds, double azimuth_deg, double elevation_deg, const glm::dvec3& up,
                    double aspect, double fov_y_deg = 40.0);

/// World-space direction (unit length) of the ray from the eye through the point (x, y) of a width x
/// height image (pixels, origin at the top-left corner, y down; pixel centres at half-integers), as
/// `camera.projection(width / height)` maps it.
glm::dvec3 pixel_ray(const Camera& camera, double x, double y, int width, int height);

/// Reads {"eye":[x,y,z],"target":[x,y,z],"up":[x,y,z],"fov_y":deg,"near":n,"far":f} (near, far, up and
/// fov_y optional). Throws InputError naming the file and the problem.
Camera read_camera_json(const std::string& path);

}  // namespace ps::render
