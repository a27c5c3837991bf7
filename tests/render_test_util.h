// Shared by the render tests: one headless context per test binary, CPU ray casting through pixel
// centres with the same camera model (an independent check of the GPU's per-pixel work).
#pragma once

#include "render/camera.h"
#include "render/gl_context.h"
#include "render/render_target.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

namespace ps::test {

inline render::GlContext& gl() {
  static std::unique_ptr<render::GlContext> context = render::create_headless_context();
  context->make_current();
  return *context;
}

struct Ray {
  glm::dvec3 origin, dir;  ///< world space; dir not normalized (eye-space z component -1)
};

/// The ray through the centre of pixel (x, y), rows counted bottom-up as OpenGL does.
inline Ray pixel_ray(const render::Camera& cam, int width, int height, int x, int y) {
  const double t = std::tan(0.5 * cam.fov_y_deg * std::numbers::pi / 180.0);
  const double aspect = double(width) / double(height);
  const glm::dvec3 eye_dir(((x + 0.5) / width * 2.0 - 1.0) * t * aspect, ((y + 0.5) / height * 2.0 - 1.0) * t, -1.0);
  return {cam.eye, glm::transpose(cam.rotation()) * eye_dir};
}

/// Eye-space depth (distance along the view axis) of a world point.
inline double eye_depth(const render::Camera& cam, const glm::dvec3& p) { return -(cam.rotation() * (p - cam.eye)).z; }

}  // namespace ps::test
