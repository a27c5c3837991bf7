// A store as view content: the streaming runtime draws each frame from what has arrived (the loader
// threads read ahead; the frame never waits for I/O unless --deterministic), picking goes through the
// occupancy grid (store_picker.h), and the HUD reports the runtime's budgets and counters.
#pragma once

#include "app/store_picker.h"
#include "app/view_content.h"
#include "render/stream_renderer.h"
#include "stream/streamer.h"

#include <memory>
#include <optional>
#include <set>
#include <string>

namespace ps::app {

/// Warnings for stderr, each printed once ("phongsplat: warning: ...").
class Warnings {
 public:
  void warn(const std::vector<std::string>& warnings);

 private:
  std::set<std::string> seen_;
};

/// Warns about the store's damaged nodes (their ancestors are drawn instead) and starts the runtime;
/// budgets below what the store needs are a UsageError naming the minimum.
std::unique_ptr<stream::Streamer> start_streamer(const Store& store, const stream::StreamConfig& config,
                                                 Warnings& warnings);

class StoreContent : public ViewContent {
 public:
  /// Opens the store and starts the runtime (UsageError for budgets below the store's minimum), and
  /// uploads the pinned top. Warnings (damaged nodes) go to stderr.
  StoreContent(const std::string& dir, const stream::StreamConfig& config);

  Bounds bounds() const override { return bounds_; }
  render::FrameStats draw(const render::Camera& camera, render::RenderTarget& target,
                          const render::RenderSettings& settings) override;
  bool settling() const override;
  void describe(std::vector<std::string>& lines) const override;
  std::optional<glm::dvec3> pick(const render::Camera& camera, const render::RenderTarget& target, double x,
                                 double y) override;
  std::optional<double> surface_distance(const glm::dvec3& eye, const glm::dvec3& dir) const override;
  std::optional<std::string> scale_sse(double factor) override;
  std::optional<std::string> scale_splat_budget(double factor) override;
  std::optional<std::string> stats_row(std::size_t index) const override;
  void warm_up() override { renderer_->warm_up(); }

  const render::StreamFrame& last_frame() const { return last_; }
  const Store& store() const { return store_; }

 private:
  Store store_;
  Warnings warnings_;  ///< before streamer_: start_streamer() uses it
  std::unique_ptr<stream::Streamer> streamer_;
  std::unique_ptr<render::StreamRenderer> renderer_;
  std::unique_ptr<StorePicker> picker_;  ///< null when the store has no readable occupancy grid
  Bounds bounds_;
  render::StreamFrame last_;
};

/// The input's bounds as the store's meta.json records them, else `fallback` (also when they are missing,
/// damaged or empty: they only frame views).
Bounds store_data_bounds(const Store& store, const Bounds& fallback);

}  // namespace ps::app
