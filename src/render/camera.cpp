#include "render/camera.h"

#include "io/input_error.h"
#include "io/json_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ps::render {

glm::dmat3 Camera::rotation() const {
  const glm::dvec3 back = eye - target;
  const double len = glm::length(back);
  if (!(len > 0.0)) throw std::invalid_argument("camera eye equals target");
  const glm::dvec3 z = back / len;
  const glm::dvec3 xr = glm::cross(up, z);
  const double up_len = glm::length(up);
  if (!(up_len > 0.0) || !std::isfinite(up_len)) throw std::invalid_argument("camera up is not a direction (zero length)");
  if (!(glm::length(xr) >= 1e-12 * up_len)) throw std::invalid_argument("camera up is parallel to the view direction");
  const glm::dvec3 x = glm::normalize(xr), y = glm::cross(z, x);
  return glm::transpose(glm::dmat3(x, y, z));  // rows x, y, z: world -> eye
}

double Camera::near_plane() const {
  if (near > 0.0) return near;
  return std::max(1e-3 * glm::length(eye - target), std::numeric_limits<double>::min());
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

namespace {

// A finite [x, y, z] (JSON has no NaN, but 1e999 reads as infinity).
glm::dvec3 finite_vec3(const JsonField& f) {
  const std::vector<double> v = f.numbers(3);
  for (std::size_t i = 0; i < 3; ++i)
    if (!std::isfinite(v[i])) f[i].fail("a finite number");
  return {v[0], v[1], v[2]};
}

}  // namespace

Camera read_camera_json(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  const JsonField root(doc, path);
  if (!doc.is_object()) root.fail("an object with \"eye\" and \"target\"");
  Camera cam;
  cam.eye = finite_vec3(root["eye"]);
  cam.target = finite_vec3(root["target"]);
  cam.up = root["up"].exists() ? finite_vec3(root["up"]) : glm::dvec3(0, 1, 0);
  cam.fov_y_deg = root["fov_y"].number_or(40.0, 1e-3, 179.0);
  cam.near = root["near"].number_or(0.0, 0.0, 1e300);
  cam.far = root["far"].number_or(0.0, 0.0, 1e300);
  try {
    (void)cam.rotation();
  } catch (const std::invalid_argument& e) {
    throw InputError(path, std::string("not a usable camera: ") + e.what());
  }
  return cam;
}

}  // namespace ps::render
