// Camera, size and look options shared by `render` and `view`.
#pragma once

#include "app/usage_error.h"
#include "render/camera.h"
#include "io/point_source.h"
#include "render/frame.h"

#include <optional>
#include <string>
#include <utility>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace ps::app {

#define RENDER_OPTIONS_HELP                                                                                  \
  "  --size WxH              image size in pixels (default 800x600)\n"                                     \
  "  --view AZ,EL            orbit the bounding sphere: azimuth, elevation in degrees (default 30,20)\n"     \
  "  --up AXIS               the up axis for --view: x, y, z, -x, -y or -z (default y)\n"                  \
  "  --fov DEG               vertical field of view for --view (default 40)\n"                              \
  "  --camera FILE.json      {\"eye\":[x,y,z],\"target\":[x,y,z],\"up\":[x,y,z],\"fov_y\":deg,\"near\":n}\n" \
  "                          in the input's own coordinates (overrides --view)\n"                          \
  "  --background R,G,B      sRGB in [0,1] (default 1,1,1)\n"                                              \
  "  --cull                  back-face culling of splats (closed models)\n"                                \
  "  --blend-depth F         splats blend where their depths differ by less than F radii (default 0.1)\n"   \
  "  --sigma S               Gaussian blending kernel width, in radii (default 0.4)\n"                   \
  "  --late-depth-test       benchmarks: the exact depth test only, after shading (same picture, slower)\n"

struct RenderOptions {
  bool mesh_mode = false;                ///< --mode mesh: the ground-truth renderer
  std::optional<double> epsilon;         ///< --epsilon, fitting point/mesh input on the fly; none = auto
  MeshSampling sampling{.samples = 100000};  ///< --samples, for mesh input
  bool quiet = false;
  int width = 800, height = 600;
  bool size_given = false, samples_given = false;  ///< --size, --samples were on the command line
  double azimuth = 30.0, elevation = 20.0, fov = 40.0;
  glm::dvec3 up{0.0, 1.0, 0.0};
  std::optional<render::Camera> camera;  ///< from --camera
  render::RenderSettings settings;
};

/// Registers the options above and --mode, --epsilon, --samples, --quiet on `app`; each writes into
/// `options` while parsing (bad values are usage errors; a bad camera file is an InputError, thrown by
/// parse_cli). `options` must outlive the parse.
void add_render_options(CLI::App& app, RenderOptions& options);

/// WxH with whole numbers in 1..16384 (std::invalid_argument otherwise).
std::pair<int, int> parse_image_size(const std::string& text);

/// The camera file's camera, or the orbit camera around `bounds`.
render::Camera make_camera(const RenderOptions& options, const Bounds& bounds);

}  // namespace ps::app
