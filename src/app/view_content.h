// What `phongsplat view` shows: a Scene (a splat PLY, a point set or mesh fitted on the fly, or a mesh),
// or a store drawn through the streaming runtime (store_view.h). The window loop (cmd_view.cpp) talks to
// either through this interface. Every call needs the window's GL context current.
#pragma once

#include "app/scene.h"
#include "render/camera.h"
#include "render/render_target.h"

#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ps::app {

class ViewContent {
 public:
  virtual ~ViewContent() = default;
  virtual Bounds bounds() const = 0;
  /// Draws one frame (a store also streams: selection, loads that have arrived, uploads).
  virtual render::FrameStats draw(const render::Camera& camera, render::RenderTarget& target,
                                  const render::RenderSettings& settings) = 0;
  /// True while more frames of an unchanged camera would still change the image (detail loading).
  virtual bool settling() const = 0;
  /// Lines for the heads-up display about the last frame (after the viewer's own fps line).
  virtual void describe(std::vector<std::string>& lines) const = 0;
  /// The surface point seen through (x, y) (pixels of `target`, y down) by `camera`, or nothing. `target`
  /// holds the last frame drawn with that camera.
  virtual std::optional<glm::dvec3> pick(const render::Camera& camera, const render::RenderTarget& target, double x,
                                         double y) = 0;
  /// Distance from `eye` to the surface along the unit `dir`, from what is in memory (never reads a file),
  /// or nothing when none is known; the fly speed scales with it.
  virtual std::optional<double> surface_distance(const glm::dvec3& eye, const glm::dvec3& dir) const = 0;
  /// The viewer's keys for stores: scale the SSE threshold or the splat budget. Return a line to print,
  /// or nothing when the content has no such setting.
  virtual std::optional<std::string> scale_sse(double) { return std::nullopt; }
  virtual std::optional<std::string> scale_splat_budget(double) { return std::nullopt; }
  /// Compiles the renderer's shader variants before the first frame (SplatRenderer::warm_up).
  virtual void warm_up() = 0;
  /// A store: the last frame's row of `render STORE --stats` (without its newline); else nothing.
  virtual std::optional<std::string> stats_row(std::size_t) const { return std::nullopt; }
};

/// A Scene as view content: picking reads the last frame's depth.
class SceneContent : public ViewContent {
 public:
  explicit SceneContent(Scene scene) : scene_(std::move(scene)) {}
  Bounds bounds() const override { return scene_.bounds; }
  render::FrameStats draw(const render::Camera& camera, render::RenderTarget& target,
                          const render::RenderSettings& settings) override;
  bool settling() const override { return false; }
  void describe(std::vector<std::string>& lines) const override;
  std::optional<glm::dvec3> pick(const render::Camera& camera, const render::RenderTarget& target, double x,
                                 double y) override;
  std::optional<double> surface_distance(const glm::dvec3&, const glm::dvec3&) const override { return std::nullopt; }
  void warm_up() override {
    if (scene_.splat_renderer) scene_.splat_renderer->warm_up();
  }

 private:
  Scene scene_;
  render::FrameStats last_;
};

/// The point of `target`'s last frame under pixel (x, y) (y down) by its eye depth, or nothing where the
/// frame is empty there.
std::optional<glm::dvec3> pick_from_depth(const render::Camera& camera, const render::RenderTarget& target, double x,
                                          double y);

/// "1.23M", "456k", "789".
std::string count_text(double n);
/// "12.3 MiB", "1.00 GiB".
std::string size_text(double bytes);

}  // namespace ps::app
