#include "render/camera_path.h"

#include "io/input_error.h"
#include "io/json.h"

#include <cmath>
#include <stdexcept>

namespace ps::render {
namespace {

struct PathReader {
  const std::string& path;

  double number(const JsonValue& obj, const char* key, double fallback, double lo, double hi,
                const std::string& where) {
    const JsonValue* v = obj.find(key);
    if (!v) return fallback;
    if (!v->is_number() || !(v->as_number() >= lo && v->as_number() <= hi))
      throw InputError(
          path, 0, 1,
          where + "\"" + key + "\" as a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v->as_number();
  }

  glm::dvec3 vec3(const JsonValue& obj, const char* key, const glm::dvec3* fallback, const std::string& where) {
    const JsonValue* v = obj.find(key);
    if (!v) {
      if (!fallback) throw InputError(path, 0, 1, where + "member \"" + key + "\": [x, y, z]");
      return *fallback;
    }
    if (!v->is_array() || v->as_array().size() != 3)
      throw InputError(path, 0, 1, where + "\"" + key + "\" as an array of three numbers");
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
      const JsonValue& e = v->as_array()[std::size_t(i)];
      if (!e.is_number() || !std::isfinite(e.as_number()))
        throw InputError(path, 0, 1, where + "finite numbers in \"" + key + "\"");
      out[i] = e.as_number();
    }
    return out;
  }

  Camera camera(const JsonValue& f, double fov, const std::string& where) {
    if (!f.is_object()) throw InputError(path, 0, 1, where + "an object with \"eye\" and \"target\"");
    static const glm::dvec3 z_up(0.0, 0.0, 1.0);
    Camera c;
    c.eye = vec3(f, "eye", nullptr, where);
    c.target = vec3(f, "target", nullptr, where);
    c.up = vec3(f, "up", &z_up, where);
    c.fov_y_deg = number(f, "fov_y", fov, 1e-3, 179.0, where);
    check(c, where);
    return c;
  }

  void check(const Camera& c, const std::string& where) {
    try {
      (void)c.rotation();
    } catch (const std::invalid_argument& e) {
      throw InputError(path, 0, 1, where + "a usable camera: " + e.what());
    }
  }

  std::vector<Camera> list(const JsonValue& doc, const char* key, double fov) {
    std::vector<Camera> out;
    const JsonValue* v = doc.find(key);
    if (!v) return out;
    if (!v->is_array()) throw InputError(path, 0, 1, std::string("\"") + key + "\" as an array of cameras");
    for (std::size_t i = 0; i < v->as_array().size(); ++i)
      out.push_back(camera(v->as_array()[i], fov, std::string(key) + "[" + std::to_string(i) + "]: "));
    return out;
  }
};

}  // namespace

std::vector<Camera> read_camera_path(const std::string& path) {
  const JsonValue doc = read_json_file(path);
  if (!doc.is_object()) throw InputError(path, 0, 1, "a JSON object with \"frames\" or \"keyframes\"");
  PathReader r{path};
  const double fov = r.number(doc, "fov_y", 45.0, 1e-3, 179.0, "");
  std::vector<Camera> cams = r.list(doc, "frames", fov);
  const std::vector<Camera> keys = r.list(doc, "keyframes", fov);
  const double between = r.number(doc, "frames_between", 0.0, 0.0, 1e6, "");
  if (between != std::floor(between)) throw InputError(path, 0, 1, "\"frames_between\" as a whole number");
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
        r.check(c, "keyframes " + std::to_string(k - 1) + "-" + std::to_string(k) + ": ");
        cams.push_back(c);
      }
    }
    cams.push_back(keys[k]);
  }
  if (cams.empty()) throw InputError(path, 0, 1, "at least one camera in \"frames\" or \"keyframes\"");
  return cams;
}

}  // namespace ps::render
