#include "app/store_view.h"

#include "app/usage_error.h"
#include "app/render_store.h"
#include "io/input_error.h"
#include "io/json_io.h"

#include <algorithm>
#include <cstdio>

namespace ps::app {

Bounds store_data_bounds(const Store& store, const Bounds& fallback) {
  // Only a framing hint: bounds that are missing (a hand-made store) or damaged frame by the fallback.
  try {
    const JsonField b = store.meta()["bounds"];
    if (!b.exists()) return fallback;
    const std::vector<double> lo = b["min"].numbers(3), hi = b["max"].numbers(3);
    Bounds out;
    for (int i = 0; i < 3; ++i) {
      out.min[i] = lo[std::size_t(i)];
      out.max[i] = hi[std::size_t(i)];
    }
    return out.empty() ? fallback : out;
  } catch (const InputError&) {
    return fallback;
  }
}

void Warnings::warn(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings)
    if (seen_.insert(w).second) std::fprintf(stderr, "phongsplat: warning: %s\n", w.c_str());
}

std::unique_ptr<stream::Streamer> start_streamer(const Store& store, const stream::StreamConfig& config,
                                                 Warnings& warnings) {
  std::vector<std::string> damage;
  for (std::size_t i = 0; i < store.nodes().size(); ++i)
    if (!store.damage(i).empty()) damage.push_back(store.damage(i) + "; its ancestors are drawn instead");
  warnings.warn(damage);
  try {
    return std::make_unique<stream::Streamer>(store, config);
  } catch (const stream::BudgetError& e) {
    throw UsageError(e.what());
  }
}

StoreContent::StoreContent(const std::string& dir, const stream::StreamConfig& config)
    : store_(dir), streamer_(start_streamer(store_, config, warnings_)) {
  bounds_ = store_data_bounds(store_, streamer_->hierarchy()[0].bounds);
  renderer_ = std::make_unique<render::StreamRenderer>(*streamer_);
  warnings_.warn(renderer_->prime());
  try {
    picker_ = std::make_unique<StorePicker>(store_);
  } catch (const InputError& e) {
    warnings_.warn({std::string(e.what()) + "; picking uses the loaded splats only"});
  }
}

render::FrameStats StoreContent::draw(const render::Camera& camera, render::RenderTarget& target,
                                      const render::RenderSettings& settings) {
  last_ = renderer_->render(camera, target, settings);
  warnings_.warn(last_.warnings);
  return last_.render;
}

bool StoreContent::settling() const {
  return !last_.stream.complete || last_.stream.upload_bytes > 0 || last_.stream.nodes_fading > 0;
}

void StoreContent::describe(std::vector<std::string>& lines) const {
  const stream::StreamStats& s = last_.stream;
  const stream::StreamConfig& c = streamer_->config();
  char buf[160];
  lines.push_back(count_text(double(s.splats_drawn)) + " splats (budget " + count_text(double(c.budgets.splats)) +
                  "), " + std::to_string(s.nodes_drawn) + " nodes drawn");
  lines.push_back("GPU " + size_text(double(s.gpu_bytes)) + " / " + size_text(double(c.budgets.gpu_bytes)) +
                  ", cache " + size_text(double(s.cache_bytes)) + " / " + size_text(double(c.budgets.cache_bytes)));
  lines.push_back("upload " + size_text(double(s.upload_bytes)) + " / " + size_text(double(c.budgets.upload_bytes)) +
                  " a frame, " + std::to_string(s.nodes_missing) + " nodes loading" +
                  (s.nodes_failed ? ", " + std::to_string(s.nodes_failed) + " unreadable" : ""));
  std::snprintf(buf, sizeof buf, "SSE %.3g px (worst drawn %.3g px)%s, %u fading", c.sse_px, s.max_sse_px,
                s.complete ? "" : ", refining", s.nodes_fading);
  lines.push_back(buf);
}

std::optional<glm::dvec3> StoreContent::pick(const render::Camera& camera, const render::RenderTarget& target,
                                             double x, double y) {
  if (picker_) {
    const glm::dvec3 d = render::pixel_ray(camera, x, y, target.width(), target.height());
    if (const std::optional<PickHit> hit = picker_->pick(camera.eye, d)) return hit->point;
    return std::nullopt;
  }
  return pick_from_depth(camera, target, x, y);
}

std::optional<double> StoreContent::surface_distance(const glm::dvec3& eye, const glm::dvec3& dir) const {
  if (!picker_) return std::nullopt;
  if (const std::optional<PickHit> hit = picker_->pick_voxel(eye, dir)) return hit->t;
  return std::nullopt;
}

std::optional<std::string> StoreContent::stats_row(std::size_t index) const {
  std::string row = stream_csv_row(index, last_);
  if (!row.empty() && row.back() == '\n') row.pop_back();
  return row;
}

std::optional<std::string> StoreContent::scale_sse(double factor) {
  const stream::StreamConfig& c = streamer_->config();
  const double sse = std::clamp(c.sse_px * factor, 1.0 / 64.0, 1024.0);
  streamer_->retune(sse, c.budgets.splats);
  char buf[64];
  std::snprintf(buf, sizeof buf, "SSE threshold: %.3g px", sse);
  return buf;
}

std::optional<std::string> StoreContent::scale_splat_budget(double factor) {
  const stream::StreamConfig& c = streamer_->config();
  const double want = std::clamp(double(c.budgets.splats) * factor, 1.0, 4e9);
  const std::uint64_t got = streamer_->retune(c.sse_px, std::uint64_t(want));
  return "splat budget: " + count_text(double(got)) + (double(got) > want ? " (the root's size, the least)" : "");
}

}  // namespace ps::app
