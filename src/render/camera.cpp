#include "render/camera.h"

#include "io/input_error.h"
#include "io/json.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ps::render {

glm::dmat3 Camera::rotation() const {
  const glm::dvec3 back = eye - target;
  const double len = glm::length(back);
  if (!(len > 0.0)) throw std::invalid_argument("camera eye equals target");
  const glm::dvec3 z = back / len;
  const glm::dvec3 xr = glm::cross(up, z);
  if (glm::length(xr) < 1e-12 * glm::length(up)) throw std::invalid_argument("camera up is parallel to the view direction");
  const glm::dvec3 x = glm::normalize(xr), y = glm::cross(z, x);
  return glm::transpose(glm::dmat3(x, y, z));  // rows x, y, z: world -> eye
}

double Camera::near_plane() const {
  if (near > 0.0) return near;
  return std::max(1e-3 * glm::length(eye - target), 1e-12);
}

glm::dmat4 Camera::projection(double aspect) const {
  const double f = 1.0 / std::tan(0.5 * fov_y_deg * std::numbers::pi / 180.0);
  glm::dmat4 p(0.0);
  p[0][0] = f / aspect;
  p[1][1] = f;
  p[3][2] = near_plane();  // clip z = near
  p[2][3] = -1.0;          // clip w = -z_eye
  return p;
}

glm::dvec3 pixel_ray(const Camera& camera, double x, double y, int width, int height) {
  const double t = std::tan(0.5 * camera.fov_y_deg * std::numbers::pi / 180.0);
  const double aspect = double(width) / double(height);
  const double ndc_x = 2.0 * x / double(width) - 1.0, ndc_y = 1.0 - 2.0 * y / double(height);
  const glm::dvec3 eye_dir(ndc_x * t * aspect, ndc_y * t, -1.0);
  return glm::normalize(glm::transpose(camera.rotation()) * eye_dir);  // eye to world: the inverse rotation
}

Camera orbit_camera(const Bounds& bounds, double azimuth_deg, double elevation_deg, const glm::dvec3& up,
                    double aspect, double fov_y_deg) {
  Camera cam;
  cam.fov_y_deg = fov_y_deg;
  cam.up = glm::normalize(up);
  const glm::dvec3 center = bounds.center();
  const double radius = std::max(0.5 * glm::length(bounds.extent()), 1e-12);
  const double half_y = 0.5 * fov_y_deg * std::numbers::pi / 180.0;
  const double half_x = std::atan(std::tan(half_y) * aspect);
  const double distance = radius / std::sin(std::min(half_x, half_y)) * 1.02;
  // A frame around `up`: any perpendicular as azimuth 0.
  const glm::dvec3 a = std::abs(cam.up.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 side = glm::normalize(glm::cross(cam.up, a)), front = glm::cross(side, cam.up);
  const double az = azimuth_deg * std::numbers::pi / 180.0, el = elevation_deg * std::numbers::pi / 180.0;
  const glm::dvec3 dir = std::cos(el) * (std::cos(az) * front + std::sin(az) * side) + std::sin(el) * cam.up;
  cam.target = center;
  cam.eye = center + distance * dir;
  if (std::abs(std::sin(el)) > 0.9999) cam.up = front;  // looking straight along up
  cam.near = std::max(distance - 1.5 * radius, 1e-3 * distance);
  return cam;
}

Camera read_camera_json(const std::string& path) {
  const JsonValue doc = read_json_file(path);
  if (!doc.is_object()) throw InputError(path, 0, 1, "a JSON object with eye and target");
  auto vec3 = [&](const char* key, bool required, glm::dvec3 fallback) {
    const JsonValue* v = doc.find(key);
    if (!v) {
      if (required) throw InputError(path, 0, 1, std::string("member \"") + key + "\": [x, y, z]");
      return fallback;
    }
    if (!v->is_array() || v->as_array().size() != 3)
      throw InputError(path, 0, 1, std::string("\"") + key + "\" as an array of three numbers");
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
      const JsonValue& e = v->as_array()[std::size_t(i)];
      if (!e.is_number() || !std::isfinite(e.as_number()))
        throw InputError(path, 0, 1, std::string("finite numbers in \"") + key + "\"");
      out[i] = e.as_number();
    }
    return out;
  };
  auto number = [&](const char* key, double fallback, double lo, double hi) {
    const JsonValue* v = doc.find(key);
    if (!v) return fallback;
    if (!v->is_number() || !(v->as_number() >= lo && v->as_number() <= hi))
      throw InputError(path, 0, 1, std::string("\"") + key + "\" as a number in [" + std::to_string(lo) + ", " +
                                       std::to_string(hi) + "]");
    return v->as_number();
  };
  Camera cam;
  cam.eye = vec3("eye", true, {});
  cam.target = vec3("target", true, {});
  cam.up = vec3("up", false, {0, 1, 0});
  cam.fov_y_deg = number("fov_y", 40.0, 1e-3, 179.0);
  cam.near = number("near", 0.0, 0.0, 1e300);
  cam.far = number("far", 0.0, 0.0, 1e300);
  try {
    (void)cam.rotation();
  } catch (const std::invalid_argument& e) {
    throw InputError(path, 0, 1, std::string("a usable camera: ") + e.what());
  }
  return cam;
}

}  // namespace ps::render
