// The interactive camera of `phongsplat view`: a turntable orbit around the target, pan, and dolly zoom
// driven by mouse events, plus the viewer's lighting presets. Free of OpenGL and GLFW so that it can be
// unit-tested; cmd_view.cpp feeds it the window's events.
#pragma once

#include "geom/point_set.h"
#include "render/camera.h"

#include <glm/glm.hpp>

#include <functional>
#include <optional>
#include <vector>

namespace ps::app {

enum class MouseButton { left, right, middle };

/// Camera state machine. Idle until a button goes down: left orbits, right, middle or shift+left pans;
/// releasing that button returns to idle. Cursor positions are window coordinates (pixels, y down), the
/// same units as the viewport size given to set_viewport().
///
/// Orbit turns the eye around the target about `world_up` (horizontal drag) and about the camera's right
/// axis (vertical drag), carrying the camera's up vector along so that the view never degenerates; the
/// elevation above the plane perpendicular to world_up stays within +-89 degrees (or the home camera's,
/// when it starts beyond that, e.g. looking straight down), and the camera's up never tips below the
/// horizon (the view never turns upside down). Pan moves eye and target together so that the
/// point at target depth follows the cursor. Zoom scales the eye-target distance, which never drops below
/// 1e-4 of the home distance nor exceeds 1e4 of it: the eye never reaches or passes the target.
///
/// Fly mode (set_fly): a left drag turns the view about the eye instead (yaw about world_up, pitch within
/// the same limits), and fly() moves eye and target together along the view and right axes.
/// A double click (two left presses within kDoubleClickSeconds and kDoubleClickPixels) asks the picker
/// for the surface point under the cursor and re-centres the orbit there (recenter()).
class ViewerControls {
 public:
  /// `home`: the starting camera (what reset() restores); `world_up`: the turntable axis (non-zero);
  /// `bounds`: the model's, for the near plane once the camera has moved. Throws std::invalid_argument
  /// when home.eye == home.target or world_up is zero.
  ViewerControls(const render::Camera& home, const glm::dvec3& world_up, const Bounds& bounds);

  /// Window size in cursor units; scales drags (a drag over the full height orbits 180 degrees).
  void set_viewport(int width, int height);

  /// `time_s`: the event's time in seconds (any monotonic clock) for double-click detection; negative
  /// times never make a double click. Returns true when this press re-centred the orbit.
  bool press(MouseButton button, bool shift, double x, double y, double time_s = -1.0);
  void release(MouseButton button);
  /// Cursor moved; returns true when the camera changed.
  bool move(double x, double y);
  /// Scroll by `steps` (positive = towards the target); returns true when the camera changed.
  bool scroll(double steps);
  void reset();

  /// The surface point seen through cursor position (x, y) by `camera`, or nothing (double-click picking).
  using Picker = std::function<std::optional<glm::dvec3>(const render::Camera& camera, double x, double y)>;
  void set_picker(Picker picker) { picker_ = std::move(picker); }
  static constexpr double kDoubleClickSeconds = 0.4, kDoubleClickPixels = 5.0;

  /// Orbit about `point` from now on: the eye stays, the view turns to look at it. Ignored when `point`
  /// is (nearly) the eye.
  void recenter(const glm::dvec3& point);
  /// Frames the bounds: the same view direction, target at the bounds' centre, at the distance where
  /// their bounding sphere fills the narrower field of view (as orbit_camera places it).
  void frame_all();
  /// Fly mode on or off (what a left drag does; see the class comment).
  void set_fly(bool on) { fly_ = on; }
  bool flying() const { return fly_; }
  /// Moves eye and target by (forward, right) x `distance` along the view and right axes.
  void fly(double forward, double right, double distance);
  /// Turns the view about the eye (fly mode's look): yaw about world up, pitch about the right axis.
  void look(double yaw, double pitch);

  /// The operations the events map to, for scripted use and tests. Angles in radians; a positive yaw
  /// moves the eye to its right, a positive pitch raises it. Pan in cursor units (right, down).
  void orbit(double yaw, double pitch);
  void pan(double dx, double dy);
  void zoom(double steps);

  bool dragging() const { return state_ != State::idle; }
  bool orbiting() const { return state_ == State::orbiting; }
  bool panning() const { return state_ == State::panning; }

  /// The home camera itself until something moved; afterwards the current eye, target and up with the
  /// near plane at the front of the bounding sphere (as orbit_camera places it), at least 1e-3 of the
  /// eye-target distance.
  render::Camera camera() const;
  double distance() const;  ///< eye to target

 private:
  enum class State { idle, orbiting, panning };
  render::Camera home_, cam_;
  glm::dvec3 world_up_;
  glm::dvec3 center_;
  double radius_, home_distance_;
  bool moved_ = false, fly_ = false;
  State state_ = State::idle;
  Picker picker_;
  double last_click_time_ = -1e9, last_click_x_ = 0.0, last_click_y_ = 0.0;
  MouseButton drag_button_ = MouseButton::left;
  double last_x_ = 0.0, last_y_ = 0.0;
  int viewport_w_ = 1, viewport_h_ = 1;
};

/// A light in the eye frame: x right, y up, z towards the viewer; direction points towards the light.
struct EyeLight {
  glm::dvec3 direction;
  glm::vec3 color;
};

/// The lighting presets L cycles through: 0 headlight only; 1 headlight and a key light from the upper
/// left; 2 those and a dimmer fill light from the lower right. Intensities are chosen so that a surface
/// facing the viewer stays near 1 in every preset.
struct LightingPreset {
  const char* name;
  float headlight;
  std::vector<EyeLight> lights;
};
constexpr int kLightingPresets = 3;
/// Preset `index` modulo kLightingPresets.
LightingPreset lighting_preset(int index);

/// World-space direction of an eye-frame direction under `camera` (the inverse of its view rotation),
/// for RenderSettings::lights, which are world-space: recomputed every frame, the lights stay fixed
/// relative to the viewer while the model turns. Throws std::invalid_argument like Camera::rotation().
glm::dvec3 eye_to_world(const render::Camera& camera, const glm::dvec3& eye_direction);

}  // namespace ps::app
