#include "app/scene.h"

#include "app/fit_pipeline.h"
#include "io/input_error.h"
#include "io/mesh.h"
#include "io/splat_ply.h"

#include <stdexcept>

namespace ps::app {

render::FrameStats Scene::draw(const render::Camera& camera, render::RenderTarget& target,
                               const render::RenderSettings& settings) {
  if (mesh) return mesh_renderer->render(camera, *mesh, target, settings);
  const render::SplatBatch* batches[] = {splats.get()};
  return splat_renderer->render(camera, batches, target, settings);
}

Scene load_scene(const std::string& input, const RenderOptions& options) {
  Scene scene;
  if (options.mesh_mode) {
    Mesh mesh = read_mesh(input);
    if (mesh.triangles.empty())  // a point set in a mesh format (an OFF or OBJ without faces)
      throw InputError(input, "no faces to draw with --mode mesh (a point set: render it without --mode mesh)");
    compute_corner_normals(mesh, 45.0);
    scene.bounds = bounds_of(mesh.vertices);
    scene.mesh_renderer = std::make_unique<render::MeshRenderer>();
    scene.mesh = std::make_unique<render::MeshBatch>(mesh);
    return scene;
  }
  // Framed by what the input holds: the samples' box, as the splat files `fit` and `export` write record
  // it (so that a mesh, its samples and its splats are framed alike), else a splat file's ellipses (their
  // extents, not just their centres: one large splat is a picture, not a point).
  std::vector<Splat> splats;
  if (is_splat_ply(input)) {
    splats = read_splat_ply(input, &scene.bounds);
    if (scene.bounds.empty())
      for (const Splat& s : splats) {
        scene.bounds.extend(s.center - s.half_extent());
        scene.bounds.extend(s.center + s.half_extent());
      }
  } else {
    const LoadedSamples in = load_samples(input, options.sampling, 0, options.quiet);
    CoverParams params;
    splats = fit_samples(in.points, params, options.epsilon, options.quiet).splats;
    scene.bounds = in.bounds;
  }
  if (splats.empty()) throw std::runtime_error(input + ": no splats to draw");
  scene.splat_renderer = std::make_unique<render::SplatRenderer>();
  scene.splats = std::make_unique<render::SplatBatch>(splats);
  return scene;
}

}  // namespace ps::app
