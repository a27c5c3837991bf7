#include "app/view_content.h"

#include <cmath>
#include <cstdio>

namespace ps::app {

render::FrameStats SceneContent::draw(const render::Camera& camera, render::RenderTarget& target,
                                      const render::RenderSettings& settings) {
  return last_ = scene_.draw(camera, target, settings);
}

void SceneContent::describe(std::vector<std::string>& lines) const {
  const bool mesh = scene_.mesh != nullptr && scene_.splats == nullptr;
  lines.push_back(count_text(double(last_.drawn)) + " of " + count_text(double(last_.submitted)) +
                  (mesh ? " triangles drawn" : " splats drawn"));
}

std::optional<glm::dvec3> SceneContent::pick(const render::Camera& camera, const render::RenderTarget& target,
                                             double x, double y) {
  return pick_from_depth(camera, target, x, y);
}

std::optional<glm::dvec3> pick_from_depth(const render::Camera& camera, const render::RenderTarget& target, double x,
                                          double y) {
  const int px = int(std::floor(x)), py = int(std::floor(y));
  if (px < 0 || py < 0 || px >= target.width() || py >= target.height()) return std::nullopt;
  const std::vector<float> surface = target.read_surface();  // bottom-up rows of (normal, eye depth)
  const std::size_t at = (std::size_t(target.height() - 1 - py) * std::size_t(target.width()) + std::size_t(px)) * 4;
  const double depth = surface[at + 3];
  if (!(depth > 0.0)) return std::nullopt;
  const glm::dvec3 d = render::pixel_ray(camera, x, y, target.width(), target.height());
  const glm::dvec3 forward = -glm::transpose(camera.rotation())[2];  // minus the third row (back)
  return camera.eye + d * (depth / glm::dot(d, forward));
}

std::string count_text(double n) {
  char buf[32];
  if (n >= 1e9)
    std::snprintf(buf, sizeof buf, "%.2fG", n / 1e9);
  else if (n >= 1e6)
    std::snprintf(buf, sizeof buf, "%.2fM", n / 1e6);
  else if (n >= 1e4)
    std::snprintf(buf, sizeof buf, "%.0fk", n / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}

std::string size_text(double bytes) {
  char buf[32];
  if (bytes >= double(1ull << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / double(1ull << 30));
  else if (bytes >= double(1ull << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1ull << 20));
  else if (bytes >= 1024.0)
    std::snprintf(buf, sizeof buf, "%.0f KiB", bytes / 1024.0);
  else
    std::snprintf(buf, sizeof buf, "%.0f B", bytes);
  return buf;
}

}  // namespace ps::app
