// Turntable orbit, pan and dolly zoom for `phongsplat view`, and its eye-frame lighting presets.
#include "app/viewer_controls.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ps::app {
namespace {

constexpr double kMaxElevation = 89.0 * std::numbers::pi / 180.0;
constexpr double kZoomPerStep = 0.85;
constexpr double kMinDistance = 1e-4, kMaxDistance = 1e4;  // relative to the home distance

/// Rodrigues: `v` turned by `angle` (radians, right-handed) about the unit vector `axis`.
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}

struct Axes {
  glm::dvec3 right, up, back;
};

/// The camera's eye frame in world coordinates: the rows of Camera::rotation().
Axes axes_of(const render::Camera& cam) {
  const glm::dmat3 r = glm::transpose(cam.rotation());  // columns = rows of the world-to-eye rotation
  return {r[0], r[1], r[2]};
}

/// Angle of `offset` above the plane perpendicular to the unit vector `up`.
double elevation(const glm::dvec3& offset, const glm::dvec3& up) {
  return std::asin(std::clamp(glm::dot(glm::normalize(offset), up), -1.0, 1.0));
}

}  // namespace

ViewerControls::ViewerControls(const render::Camera& home, const glm::dvec3& world_up, const Bounds& bounds)
    : home_(home), cam_(home) {
  if (!(glm::length(world_up) > 0.0)) throw std::invalid_argument("world up is zero");
  world_up_ = glm::normalize(world_up);
  cam_.up = axes_of(home).up;  // orthonormal from here on; the same eye frame
  home_distance_ = glm::length(home.eye - home.target);
  if (bounds.empty()) {
    center_ = home.target;
    radius_ = 0.5 * home_distance_;
  } else {
    center_ = bounds.center();
    radius_ = std::max(0.5 * glm::length(bounds.extent()), 1e-12);
  }
}

void ViewerControls::set_viewport(int width, int height) {
  viewport_w_ = std::max(width, 1);
  viewport_h_ = std::max(height, 1);
}

bool ViewerControls::press(MouseButton button, bool shift, double x, double y, double time_s) {
  if (state_ != State::idle) return false;  // a second button during a drag changes nothing
  bool recentred = false;
  if (button == MouseButton::left && !shift && time_s >= 0.0) {
    const bool twice = time_s - last_click_time_ <= kDoubleClickSeconds &&
                       std::hypot(x - last_click_x_, y - last_click_y_) <= kDoubleClickPixels;
    if (twice && picker_) {
      if (const std::optional<glm::dvec3> p = picker_(camera(), x, y)) {
        recenter(*p);
        recentred = true;
      }
    }
    last_click_time_ = twice ? -1e9 : time_s;  // a third click starts a new pair
    last_click_x_ = x, last_click_y_ = y;
  }
  state_ = button == MouseButton::left && !shift ? State::orbiting : State::panning;
  drag_button_ = button;
  last_x_ = x, last_y_ = y;
  return recentred;
}

void ViewerControls::release(MouseButton button) {
  if (state_ != State::idle && button == drag_button_) state_ = State::idle;
}

bool ViewerControls::move(double x, double y) {
  const double dx = x - last_x_, dy = y - last_y_;
  last_x_ = x, last_y_ = y;
  if (state_ == State::idle || (dx == 0.0 && dy == 0.0)) return false;
  if (state_ == State::orbiting) {
    const double per_pixel = std::numbers::pi / double(viewport_h_);
    if (fly_)
      look(-dx * per_pixel, -dy * per_pixel);  // drag right looks right, drag up looks up
    else
      orbit(-dx * per_pixel, dy * per_pixel);  // grab the model: drag right turns it right, down tips it forward
  } else {
    pan(dx, dy);
  }
  return true;
}

bool ViewerControls::scroll(double steps) {
  if (steps == 0.0) return false;
  const double before = distance();
  zoom(steps);
  return distance() != before;
}

void ViewerControls::reset() {
  cam_ = home_;
  cam_.up = axes_of(home_).up;
  moved_ = false;
}

void ViewerControls::orbit(double yaw, double pitch) {
  glm::dvec3 offset = cam_.eye - cam_.target;
  glm::dvec3 up = cam_.up;
  // Yaw about world up: the elevation is unchanged.
  offset = rotate(offset, world_up_, yaw);
  up = rotate(up, world_up_, yaw);
  // Pitch about the camera's right axis (rotating by -pitch raises the eye), limited in elevation and
  // never tipping the camera's up below the horizon: at a pole both directions lower the elevation, but
  // only one of them comes back without turning the view upside down.
  pitch = std::clamp(pitch, -0.5 * std::numbers::pi, 0.5 * std::numbers::pi);
  const glm::dvec3 right = glm::normalize(glm::cross(up, offset));
  const double limit = std::max(kMaxElevation, std::abs(elevation(offset, world_up_)));
  const double upright = std::min(0.0, glm::dot(up, world_up_));
  auto within = [&](double t) {
    return std::abs(elevation(rotate(offset, right, -t * pitch), world_up_)) <= limit &&
           glm::dot(rotate(up, right, -t * pitch), world_up_) >= upright;
  };
  double t = 1.0;
  if (!within(1.0)) {  // the largest fraction of the pitch that stays within the limit
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 40; ++i) (within(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
    t = lo;
  }
  offset = rotate(offset, right, -t * pitch);
  up = rotate(up, right, -t * pitch);
  const glm::dvec3 back = glm::normalize(offset);
  cam_.eye = cam_.target + offset;
  cam_.up = glm::normalize(up - glm::dot(up, back) * back);
  moved_ = true;
}

void ViewerControls::pan(double dx, double dy) {
  const Axes a = axes_of(cam_);
  const double half_fov = 0.5 * cam_.fov_y_deg * std::numbers::pi / 180.0;
  const double per_pixel = 2.0 * distance() * std::tan(half_fov) / double(viewport_h_);
  const glm::dvec3 delta = (-dx * a.right + dy * a.up) * per_pixel;
  cam_.eye += delta;
  cam_.target += delta;
  moved_ = true;
}

void ViewerControls::zoom(double steps) {
  const glm::dvec3 back = axes_of(cam_).back;
  const double d = std::clamp(distance() * std::pow(kZoomPerStep, steps), kMinDistance * home_distance_,
                              kMaxDistance * home_distance_);
  cam_.eye = cam_.target + d * back;
  moved_ = true;
}

void ViewerControls::recenter(const glm::dvec3& point) {
  const glm::dvec3 offset = cam_.eye - point;
  if (!(glm::length(offset) > 1e-9 * std::max(home_distance_, 1e-300))) return;
  const glm::dvec3 back = glm::normalize(offset);
  glm::dvec3 up = cam_.up - glm::dot(cam_.up, back) * back;
  if (!(glm::length(up) > 1e-6)) up = world_up_ - glm::dot(world_up_, back) * back;
  if (!(glm::length(up) > 1e-6)) return;  // looking along world up at a point straight below: keep the view
  cam_.target = point;
  cam_.up = glm::normalize(up);
  moved_ = true;
}

void ViewerControls::frame_all() {
  const double half_y = 0.5 * cam_.fov_y_deg * std::numbers::pi / 180.0;
  const double half_x = std::atan(std::tan(half_y) * double(viewport_w_) / double(viewport_h_));
  const double d = radius_ / std::sin(std::min(half_x, half_y)) * 1.02;
  const glm::dvec3 back = axes_of(cam_).back;
  cam_.target = center_;
  cam_.eye = center_ + d * back;
  moved_ = true;
}

void ViewerControls::fly(double forward, double right, double distance) {
  if (forward == 0.0 && right == 0.0) return;
  const Axes a = axes_of(cam_);
  const glm::dvec3 delta = (-forward * a.back + right * a.right) * distance;
  cam_.eye += delta;
  cam_.target += delta;
  moved_ = true;
}

void ViewerControls::look(double yaw, double pitch) {
  // Turning about the eye is orbiting the eye about the target with the roles swapped.
  // offset = view direction: raising it looks up, and the yaw that moves an eye right turns a view right.
  std::swap(cam_.eye, cam_.target);
  orbit(yaw, pitch);
  std::swap(cam_.eye, cam_.target);
}

render::Camera ViewerControls::camera() const {
  if (!moved_) return home_;
  render::Camera c = cam_;
  c.near = std::max(glm::length(c.eye - center_) - 1.5 * radius_, 1e-3 * distance());
  return c;
}

double ViewerControls::distance() const { return glm::length(cam_.eye - cam_.target); }

LightingPreset lighting_preset(int index) {
  const glm::dvec3 upper_left = glm::normalize(glm::dvec3(-0.6, 0.7, 0.5));
  const glm::dvec3 lower_right = glm::normalize(glm::dvec3(0.7, -0.4, 0.6));
  switch (((index % kLightingPresets) + kLightingPresets) % kLightingPresets) {
    case 0: return {"headlight", 1.0f, {}};
    case 1: return {"headlight + key light (upper left)", 0.55f, {{upper_left, glm::vec3(0.6f)}}};
    default:
      return {"headlight + key + fill lights", 0.45f,
              {{upper_left, glm::vec3(0.55f)}, {lower_right, glm::vec3(0.3f)}}};
  }
}

glm::dvec3 eye_to_world(const render::Camera& camera, const glm::dvec3& d) {
  const Axes a = axes_of(camera);
  return d.x * a.right + d.y * a.up + d.z * a.back;
}

}  // namespace ps::app
