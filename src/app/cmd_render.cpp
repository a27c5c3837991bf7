// `phongsplat render`: splats (or samples fitted on the fly, or a mesh as ground truth) -> PNG, headless.
#include "app/commands.h"
#include "app/render_options.h"
#include "app/render_store.h"
#include "app/scene.h"
#include "app/stream_options.h"
#include "io/atomic_file.h"
#include "io/json_io.h"
#include "render/gl_context.h"
#include "render/image_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <fstream>
#include <memory>

namespace ps::app {
namespace {

constexpr const char* kHelp =
    "usage: phongsplat render INPUT -o OUT.png [options]\n"
    "       phongsplat render STORE -o OUT.png [options] [stream options]\n"
    "       phongsplat render STORE --camera-path PATH.json [--frames DIR] [--stats FILE.csv] [stream options]\n"
    "\n"
    "Renders INPUT headless (EGL, no display needed) with the Phong splatting passes of Botsch et al. 2004.\n"
    "INPUT is a splat PLY (from `phongsplat fit`), or a point set / mesh that is fitted on the fly, or with\n"
    "--mode mesh a mesh drawn by the ground-truth renderer (per-pixel Phong shading of its triangles).\n"
    "\n"
    "options:\n"
    "  -o, --output FILE.png   image to write (required)\n"
    "  --mode M                flat | gouraud | phong (default) | mesh\n"
    RENDER_OPTIONS_HELP
    "  --stats FILE.json       write splats submitted/drawn/culled and milliseconds per pass\n"
    "  --depth FILE.pfm        eye-space depth per pixel (PFM, 0 = background)\n"
    "  --normals FILE.png      eye-space normals as colours (n * 0.5 + 0.5)\n"
    "  --epsilon E|auto        fitting tolerance for point/mesh input (default auto, as in `fit --help`)\n"
    "  --samples N             mesh input: samples to fit (default 100000)\n"
    "  --quiet                 no progress on stderr\n"
    "\n"
    "STORE (a directory from `phongsplat build`) is drawn through the streaming runtime: each frame selects\n"
    "the nodes whose geometric error projects above --sse pixels, within the budgets, streams them to the GPU\n"
    "and draws every surface region once. One image streams until the view's cut is complete, then draws it.\n"
    "stream options:\n"
    "  --camera-path FILE.json camera per frame (docs/FORMAT.md, \"Camera path\"); every frame is drawn\n"
    "  --orbit-frames N        a path of N frames once around the store from --view, closing in to half\n"
    "                          the framing distance (instead of --camera-path)\n"
    "  --frames DIR            with a path: DIR/frame_00000.png, ...\n"
    "  --stats FILE.csv        with a store: one row per frame (splats, bytes, errors, nodes, milliseconds)\n"
    "  --max-frames N          one image: stream at most N frames before drawing (default 10000)\n"
    STREAM_OPTIONS_HELP
    "  -h, --help              this text\n";

void write_stats(const std::string& path, const render::FrameStats& st, const std::string& mode, int w, int h,
                 const std::string& renderer) {
  nlohmann::ordered_json j;
  j["mode"] = mode;
  j["width"] = w;
  j["height"] = h;
  j["submitted"] = st.submitted;
  j["drawn"] = st.drawn;
  j["culled"] = st.submitted - st.drawn;
  // GPU timer milliseconds to the microsecond, as the store's stats have them.
  j["ms_visibility"] = json_rounded(st.ms_visibility, 3);
  j["ms_accumulate"] = json_rounded(st.ms_accumulate, 3);
  j["ms_normalize"] = json_rounded(st.ms_normalize, 3);
  j["ms_total"] = json_rounded(st.ms_total(), 3);
  j["gl_renderer"] = renderer;
  const std::string text = json_text(j) + "\n";
  write_file_atomic(path, text.data(), text.size());
}

// Every file the command will write, checked before anything is drawn: a folder that does not exist or
// cannot be written fails the command with nothing written (before, `--depth /missing/d.pfm` failed after
// the PNG was written).
void check_outputs_writable(const std::vector<std::pair<const char*, std::optional<std::string>>>& outputs) {
  namespace fs = std::filesystem;
  for (const auto& [option, path] : outputs) {
    if (!path) continue;
    std::error_code ec;
    if (fs::is_directory(*path, ec))
      throw std::runtime_error(std::string(option) + " " + *path + ": a file to write, not a folder");
    fs::path dir = fs::path(*path).parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec) || access(dir.c_str(), W_OK) != 0)
      throw std::runtime_error(std::string(option) + " " + *path + ": expected a writable folder " + dir.string() +
                               " to write it in");
  }
}

}  // namespace

void write_surface_outputs(const render::RenderTarget& target, const std::optional<std::string>& depth,
                           const std::optional<std::string>& normals) {
  if (!depth && !normals) return;
  const std::vector<float> surface = target.read_surface();
  const std::size_t n = std::size_t(target.width()) * std::size_t(target.height());
  if (depth) {
    std::vector<float> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = surface[4 * i + 3];
    render::write_pfm(*depth, d, target.width(), target.height());
  }
  if (normals) {
    std::vector<std::uint8_t> rgba(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c)
        rgba[4 * i + std::size_t(c)] = std::uint8_t(std::lround(std::clamp(surface[4 * i + std::size_t(c)] * 0.5f + 0.5f, 0.0f, 1.0f) * 255.0f));
      rgba[4 * i + 3] = 255;
    }
    render::write_png(*normals, render::image_from_gl(rgba, target.width(), target.height()));
  }
}

int cmd_render(const Arguments& args) {
  CLI::App app("phongsplat render", "render");
  setup_cli(app, kHelp);
  std::optional<std::string> output, stats_path, depth_path, normals_path;
  RenderOptions view;
  StoreRenderJob job;
  std::optional<long long> orbit_frames, max_frames;
  std::vector<std::string> inputs;
  add_text(app, "-o,--output", output, "FILE.png");
  add_render_options(app, view);
  add_text(app, "--stats", stats_path);
  add_text(app, "--depth", depth_path, "FILE.pfm");
  add_text(app, "--normals", normals_path, "FILE.png");
  const std::vector<CLI::Option*> stream_options = add_stream_options(app, job.stream);
  add_text(app, "--camera-path", job.camera_path, "FILE.json");
  add_text(app, "--frames", job.frames_dir, "DIR");
  add_whole(app, "--orbit-frames", orbit_frames, 1, 1000000);
  add_whole(app, "--max-frames", max_frames, 1, 1ll << 40);
  add_positionals(app, inputs);
  if (!parse_cli(app, args)) return 0;
  const bool stream_given = any_given(stream_options);
  job.orbit_frames = orbit_frames.value_or(0);
  job.max_frames = max_frames.value_or(job.max_frames);
  if (inputs.size() != 1) throw UsageError("expected exactly one INPUT, got " + std::to_string(inputs.size()));
  if (depth_path && depth_path->size() > 4 && depth_path->substr(depth_path->size() - 4) == ".exr")
    throw UsageError("--depth: EXR is not supported, write .pfm");
  check_outputs_writable({{"-o", output}, {"--stats", stats_path}, {"--depth", depth_path}, {"--normals", normals_path}});
  if (is_store(inputs[0])) {
    job.store = inputs[0];
    job.output = output;
    job.stats = stats_path;
    job.depth = depth_path;
    job.normals = normals_path;
    return render_store(job, view);
  }
  if (stream_given || job.camera_path || job.frames_dir || job.orbit_frames || max_frames)
    throw UsageError("--sse, --budget-*, --deterministic, --threads, --camera-path, --orbit-frames, --frames and "
                     "--max-frames need a STORE");
  if (!output) throw UsageError("-o OUT.png is required");

  auto context = render::create_headless_context();
  render::RenderTarget target(view.width, view.height);
  Scene scene = load_scene(inputs[0], view);
  const render::FrameStats st = scene.draw(make_camera(view, scene.bounds), target, view.settings);
  render::write_png(*output, render::image_from_gl(target.read_color(), target.width(), target.height()));
  write_surface_outputs(target, depth_path, normals_path);
  const std::string mode = view.mesh_mode ? "mesh" : render::to_string(view.settings.mode);
  if (stats_path) write_stats(*stats_path, st, mode, view.width, view.height, context->description());
  return 0;
}

}  // namespace ps::app
