// What `render` and `view` draw: splats (read from a splat PLY, or fitted on the fly to a point set or
// mesh) or, in mesh mode, a mesh for the ground-truth renderer. Needs a current GL context.
#pragma once

#include "app/render_options.h"
#include "render/mesh_renderer.h"
#include "render/splat_renderer.h"

#include <memory>
#include <string>

namespace ps::app {

struct Scene {
  std::unique_ptr<render::SplatRenderer> splat_renderer;
  std::unique_ptr<render::SplatBatch> splats;
  std::unique_ptr<render::MeshRenderer> mesh_renderer;
  std::unique_ptr<render::MeshBatch> mesh;
  Bounds bounds;

  render::FrameStats draw(const render::Camera& camera, render::RenderTarget& target,
                          const render::RenderSettings& settings);
};

/// Loads `input` as `options` say (mesh mode, sampling, epsilon). Throws InputError for bad input and
/// std::runtime_error when there is nothing to draw.
Scene load_scene(const std::string& input, const RenderOptions& options);

}  // namespace ps::app
