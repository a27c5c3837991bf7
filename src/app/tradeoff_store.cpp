// `phongsplat tradeoff STORE`: the runtime's knobs (--sse, splat budget) against shading error and frame
// time, each picture the deterministic runtime's converged frame (tradeoff.h).
#include "app/store_view.h"
#include "app/tradeoff.h"
#include "io/input_error.h"
#include "io/store_reader.h"
#include "render/stream_renderer.h"
#include "stream/hierarchy.h"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace ps::app {
namespace {

struct Converged {
  std::unique_ptr<stream::Streamer> streamer;
  std::unique_ptr<render::StreamRenderer> renderer;
};

// A deterministic runtime streamed at `camera` until its cut is complete and nothing more uploads.
Converged converge(const Store& store, stream::StreamConfig config, const render::Camera& camera, int w, int h) {
  config.deterministic = true;
  Converged c;
  c.streamer = std::make_unique<stream::Streamer>(store, config);
  c.renderer = std::make_unique<render::StreamRenderer>(*c.streamer);
  c.renderer->prime();
  for (int i = 0; i < 100000; ++i) {
    const render::StreamFrame f = c.renderer->stream(camera, w, h);
    if (f.stream.complete && f.stream.upload_bytes == 0) break;
  }
  return c;
}

std::string box_text(const Bounds& b) {
  char text[160];
  std::snprintf(text, sizeof text, "%.6g %.6g %.6g to %.6g %.6g %.6g", b.min.x, b.min.y, b.min.z, b.max.x, b.max.y,
                b.max.z);
  return text;
}

}  // namespace

using namespace tradeoff_detail;

TradeoffResult run_store_tradeoff(const std::string& path, const TradeoffOptions& o, const std::vector<double>& sse,
                                  const std::vector<std::uint64_t>& budgets, double reference_sse,
                                  const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  const Store store(path);
  const stream::Hierarchy hierarchy(store);
  TradeoffResult result;
  const Bounds bounds = store_data_bounds(store, hierarchy[0].bounds);
  result.diagonal = glm::length(bounds.extent());
  result.samples = store.meta()["counts"]["points"].whole(0, ~0ull);
  const double epsilon = store.meta()["parameters"]["epsilon"].number();
  const int w = o.render.width, h = o.render.height;
  const std::vector<render::Camera> cameras = views_around(bounds, o);
  render::RenderTarget target(w, h);
  render::RenderSettings settings = o.render.settings;

  std::vector<RenderedView> reference;
  if (!o.reference_input.empty()) {
    // Ground truth from outside the store, in the input's coordinates as the store's views are.
    ReferencePictures ref = render_reference(o.reference_input, nullptr, o.reference_factor * epsilon, o, cameras, target);
    const Bounds& b = ref.bounds;
    const double slack = 1e-3 * result.diagonal;
    if (b.empty() || glm::any(glm::greaterThan(b.min, bounds.max + slack)) ||
        glm::any(glm::lessThan(b.max, bounds.min - slack)))
      throw InputError(o.reference_input, "a reference of the store's data: its bounds (" + box_text(b) +
                                              ") do not meet the store's (" + box_text(bounds) + ")");
    reference = std::move(ref.views);
    result.reference = ref.mesh ? "mesh " + o.reference_input + " (" + std::to_string(ref.primitives) + " triangles)"
                                : "finest fit of " + o.reference_input + " (epsilon " + number(o.reference_factor * epsilon, 4) +
                                      ", " + std::to_string(ref.primitives) + " Phong splats)";
  } else {
    std::uint64_t reference_splats = 0;
    settings.mode = render::ShadingMode::phong;
    for (const render::Camera& cam : cameras) {
      stream::StreamConfig config;
      config.sse_px = reference_sse;
      Converged c = converge(store, config, cam, w, h);
      reference_splats = std::max(reference_splats, c.renderer->render(cam, target, settings).stream.splats_drawn);
      reference.push_back(read_view(target));
    }
    result.reference = "the store's converged frame at --sse " + number(reference_sse, 6) + ", no budget (up to " +
                       std::to_string(reference_splats) + " Phong splats)";
  }
  result.reference_image = reference.front().color;
  say("reference: " + result.reference);

  const std::uint64_t minimum = stream::Streamer::minimum_budgets(hierarchy).splats;
  for (const double s : sse)
    for (const std::uint64_t b : budgets) {
      stream::StreamConfig config;
      config.sse_px = s;
      if (b) config.budgets.splats = std::max(b, minimum);
      ++result.settings;
      // The cut does not depend on the mode: one converged runtime per view draws every mode.
      for (std::size_t v = 0; v < cameras.size(); ++v) {
        Converged c = converge(store, config, cameras[v], w, h);
        for (const render::ShadingMode mode : o.modes) {
          settings.mode = mode;
          render::StreamFrame f;
          TradeoffRow row;
          row.ms_frame = timed_median_ms(o.repeat, [&] { f = c.renderer->render(cameras[v], target, settings); });
          row.mode = mode;
          row.epsilon = epsilon;
          row.epsilon_relative = epsilon / result.diagonal;
          row.splats = f.stream.splats_drawn;
          row.bytes = 32 * f.stream.splats_drawn;
          row.view = int(v);
          row.sse_px = s;
          row.budget_splats = b ? config.budgets.splats : 0;
          record(result, row, target, reference[v], o.inset);
        }
      }
      say("--sse " + number(s, 6) + (b ? ", budget " + std::to_string(config.budgets.splats) + " splats" : ", no budget") +
          ": done");
    }
  return result;
}

}  // namespace ps::app
