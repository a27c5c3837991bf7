#include "render/camera_path.h"

#include "io/input_error.h"
#include "io/json_io.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

namespace ps::render {
namespace {

struct PathReader {
  const std::string& path;

  // A finite [x, y, z] (JSON has no NaN, but 1e999 reads as infinity); `fallback` when absent and optional.
  glm::dvec3 vec3(const JsonField& f, const glm::dvec3* fallback) const {
    if (!f.exists() && fallback) return *fallback;
    const std::vector<double> v = f.numbers(3);
    for (std::size_t i = 0; i < 3; ++i)
      if (!std::isfinite(v[i])) f[i].fail("a finite number");
    return {v[0], v[1], v[2]};
  }

  Camera camera(const JsonField& f, double fov) const {
    if (!f.exists() || !f.value().is_object()) f.fail("an object with \"eye\" and \"target\"");
    static const glm::dvec3 z_up(0.0, 0.0, 1.0);
    Camera c;
    c.eye = vec3(f["eye"], nullptr);
    c.target = vec3(f["target"], nullptr);
    c.up = vec3(f["up"], &z_up);
    c.fov_y_deg = f["fov_y"].number_or(fov, 1e-3, 179.0);
    check(c, f.where());
    return c;
  }

  void check(const Camera& c, const std::string& where) const {
    try {
      (void)c.rotation();
    } catch (const std::invalid_argument& e) {
      throw InputError(path, where + ": not a usable camera: " + e.what());
    }
  }

  std::vector<Camera> list(const JsonField& f, double fov) const {
    std::vector<Camera> out;
    if (!f.exists()) return out;
    if (!f.value().is_array()) f.fail("an array of cameras");
    for (std::size_t i = 0; i < f.size(); ++i) out.push_back(camera(f[i], fov));
    return out;
  }
};

}  // namespace

std::vector<Camera> read_camera_path(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  const JsonField root(doc, path);
  if (!doc.is_object()) root.fail("an object with \"frames\" or \"keyframes\"");
  const PathReader r{path};
  const double fov = root["fov_y"].number_or(45.0, 1e-3, 179.0);
  std::vector<Camera> cams = r.list(root["frames"], fov);
  const std::vector<Camera> keys = r.list(root["keyframes"], fov);
  const double between = root["frames_between"].exists() ? double(root["frames_between"].whole(0, 1000000)) : 0.0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (k > 0) {
      const Camera &a = keys[k - 1], &b = keys[k];
      for (int i = 1; i <= int(between); ++i) {
        const double t = double(i) / (between + 1.0);
        Camera c = a;
        c.eye = glm::mix(a.eye, b.eye, t);
        c.target = glm::mix(a.target, b.target, t);
        c.up = glm::mix(a.up, b.up, t);
        c.fov_y_deg = a.fov_y_deg + t * (b.fov_y_deg - a.fov_y_deg);
        r.check(c, "keyframes " + std::to_string(k - 1) + "-" + std::to_string(k));
        cams.push_back(c);
      }
    }
    cams.push_back(keys[k]);
  }
  if (cams.empty()) throw InputError(path, "expected at least one camera in \"frames\" or \"keyframes\"");
  return cams;
}

}  // namespace ps::render
