#include "app/popping.h"

#include "render/image_io.h"
#include "render/render_target.h"
#include "render/stream_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ps::app {
namespace {

std::uint64_t uncovered(const render::RenderTarget& target) {
  const std::vector<float> s = target.read_surface();  // eye depth 0 where nothing was drawn
  std::uint64_t n = 0;
  for (std::size_t i = 3; i < s.size(); i += 4) n += s[i] == 0.0f;
  return n;
}

}  // namespace

PoppingRun measure_popping(const Store& store, const render::Camera& camera, int width, int height,
                           const render::RenderSettings& settings, stream::StreamConfig config, int max_frames,
                           const std::string& frames_dir) {
  config.deterministic = true;
  stream::Streamer streamer(store, config);
  render::StreamRenderer renderer(streamer);
  renderer.prime();
  render::RenderTarget target(width, height);
  PoppingRun run;
  run.fade_frames = config.fade_frames;
  run.min_psnr_db = std::numeric_limits<double>::infinity();
  render::Image previous;
  std::uint64_t previous_uncovered = 0;
  for (int f = 0; f < max_frames; ++f) {
    const render::StreamFrame frame = renderer.render(camera, target, settings);
    const render::Image image = render::image_from_gl(target.read_color(), width, height);
    const std::uint64_t empty = uncovered(target);
    if (!frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05d.png", f);
      render::write_png(frames_dir + name, image);
    }
    ++run.frames;
    run.max_splats = std::max(run.max_splats, frame.stream.splats_drawn);
    if (f > 0) {
      run.max_dssim = std::max(run.max_dssim, 1.0 - render::ssim(previous, image));
      run.min_psnr_db = std::min(run.min_psnr_db, render::psnr(previous, image));
      if (empty > previous_uncovered)
        run.max_uncovered_increase = std::max(run.max_uncovered_increase, empty - previous_uncovered);
    }
    previous = image;
    previous_uncovered = empty;
    const stream::StreamStats& s = frame.stream;
    if (s.complete && s.upload_bytes == 0 && s.nodes_fading == 0) {
      run.settled = true;
      break;
    }
  }
  return run;
}

}  // namespace ps::app
