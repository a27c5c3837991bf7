// The viewer's camera state machine without a window: orbit keeps the distance and the view upright,
// zoom never reaches the target, pan moves eye and target together, reset restores the home camera, and
// the eye-frame lights map to world space with the camera's rotation.
//
// src/app is compiled into the phongsplat executable only, and test_app_* link ps_io, so the (GL-free)
// implementation is compiled into this test directly.
#include "app/viewer_controls.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ps::app {
namespace {

constexpr double kPi = std::numbers::pi;

Bounds unit_box() {
  Bounds b;
  b.extend({-1, -1, -1});
  b.extend({1, 1, 1});
  return b;
}

render::Camera home_camera() {
  render::Camera c;
  c.eye = {0, 1, 5};
  c.target = {0, 0, 0};
  c.up = {0, 1, 0};
  c.near = 0.5;
  return c;
}

double elevation_deg(const render::Camera& c) {
  return std::asin(glm::normalize(c.eye - c.target).y) * 180.0 / kPi;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(ViewerControls, HomeCameraIsReturnedUnchanged) {
  const ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  const render::Camera c = v.camera();
  expect_near(c.eye, home_camera().eye, 0.0);
  EXPECT_EQ(c.near, 0.5);
}

TEST(ViewerControls, OrbitKeepsDistanceAndTarget) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  const double d = v.distance();
  for (int i = 0; i < 50; ++i) v.orbit(0.3, 0.07 * (i % 7 - 3));
  EXPECT_NEAR(v.distance(), d, 1e-9 * d);
  expect_near(v.camera().target, {0, 0, 0});
}

TEST(ViewerControls, PositiveYawMovesTheEyeRight) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.orbit(0.1, 0.0);
  EXPECT_GT(v.camera().eye.x, 0.0);
  EXPECT_NEAR(elevation_deg(v.camera()), elevation_deg(home_camera()), 1e-9);
}

TEST(ViewerControls, PitchStopsShortOfThePoles) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  for (int i = 0; i < 20; ++i) v.orbit(0.0, 0.5);
  EXPECT_LE(elevation_deg(v.camera()), 89.0 + 1e-6);
  EXPECT_GT(elevation_deg(v.camera()), 88.9);
  EXPECT_GT(v.camera().up.y, 0.0) << "upside down";
  for (int i = 0; i < 40; ++i) v.orbit(0.0, -0.5);
  EXPECT_GE(elevation_deg(v.camera()), -89.0 - 1e-6);
  EXPECT_GT(v.camera().up.y, 0.0);
}

TEST(ViewerControls, StraightDownHomeCanStillTurnAndTilt) {
  render::Camera top;  // as orbit_camera builds it for elevation 90: up is the azimuth-0 front
  top.eye = {0, 5, 0};
  top.up = {0, 0, -1};
  ViewerControls v(top, {0, 1, 0}, unit_box());
  v.orbit(0.4, 0.2);  // cannot go beyond the pole
  EXPECT_NEAR(elevation_deg(v.camera()), 90.0, 1e-6);
  EXPECT_NO_THROW((void)v.camera().rotation());
  v.orbit(0.0, -0.3);  // but can come down
  EXPECT_NEAR(elevation_deg(v.camera()), 90.0 - 0.3 * 180.0 / kPi, 1e-6);
}

TEST(ViewerControls, ZoomNeverReachesTheTarget) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  const glm::dvec3 dir = glm::normalize(home_camera().eye);
  const double d = v.distance();
  v.zoom(1.0);
  EXPECT_LT(v.distance(), d);
  for (int i = 0; i < 10000; ++i) v.zoom(3.0);
  EXPECT_GT(v.distance(), 0.0);
  EXPECT_NEAR(v.distance(), 1e-4 * d, 1e-12);
  EXPECT_GT(glm::dot(v.camera().eye - v.camera().target, dir), 0.0) << "passed through the target";
  EXPECT_FALSE(v.scroll(1.0)) << "clamped: nothing changes";
  EXPECT_GT(v.camera().near, 0.0);
  for (int i = 0; i < 10000; ++i) v.zoom(-3.0);
  EXPECT_NEAR(v.distance(), 1e4 * d, 1e-6 * d);
}

// Where a world point appears in a width x height viewport (pixels, y down, the centre at (w/2, h/2)),
// from the camera's eye, target and up alone: a pinhole of vertical field fov_y_deg with square pixels.
// Written here from the geometry (not Camera::rotation or ray_direction), so that pan is judged by what
// it must do to the picture, not by the formula it uses.
glm::dvec2 project(const render::Camera& c, const glm::dvec3& p, int width, int height) {
  const glm::dvec3 forward = glm::normalize(c.target - c.eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, c.up));
  const glm::dvec3 up = glm::cross(right, forward);
  const glm::dvec3 d = p - c.eye;
  const double depth = glm::dot(d, forward);
  const double focal = 0.5 * height / std::tan(0.5 * c.fov_y_deg * kPi / 180.0);  // pixels
  return {0.5 * width + focal * glm::dot(d, right) / depth, 0.5 * height - focal * glm::dot(d, up) / depth};
}

// Pan grabs the point at the target's depth: after a drag by (dx, dy) pixels the old target must appear
// dx, dy pixels from where it was (the centre), and the view must only translate (same offset eye -
// target, same frame). A pan that does nothing leaves it at the centre; one of the wrong sign, at
// (400 - dx, 300 - dy); one of the wrong scale, short of or past the cursor.
TEST(ViewerControls, PanMovesEyeAndTargetTogether) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.set_viewport(800, 600);
  const render::Camera before = v.camera();
  ASSERT_EQ(before.fov_y_deg, 40.0) << "the numbers below assume the default field of view";
  {
    const glm::dvec2 centre = project(before, before.target, 800, 600);
    EXPECT_NEAR(centre.x, 400.0, 1e-9);
    EXPECT_NEAR(centre.y, 300.0, 1e-9);
  }
  v.pan(120.0, -45.0);
  const render::Camera after = v.camera();
  expect_near(after.eye - after.target, before.eye - before.target);
  const glm::dvec2 grabbed = project(after, before.target, 800, 600);
  EXPECT_NEAR(grabbed.x, 400.0 + 120.0, 1e-6) << "the old target must follow the cursor across";
  EXPECT_NEAR(grabbed.y, 300.0 - 45.0, 1e-6) << "and up";
  // The same by hand for the home camera, eye (0, 1, 5) looking at the origin with up +y: right is +x,
  // the screen's up is (0, 5, -1) / sqrt(26); at the target's depth sqrt(26) the 600 pixels of height
  // span 2 sqrt(26) tan(20 deg), and the camera moves opposite to the drag: -120 pixels along right and
  // -45 pixels along up.
  const double d = std::sqrt(26.0);
  const double metre_per_pixel = 2.0 * d * std::tan(20.0 * kPi / 180.0) / 600.0;
  const glm::dvec3 screen_up = glm::dvec3(0.0, 5.0, -1.0) / d;
  const glm::dvec3 expected = metre_per_pixel * (-120.0 * glm::dvec3(1, 0, 0) - 45.0 * screen_up);
  expect_near(after.target - before.target, expected, 1e-12);
  expect_near(after.eye - before.eye, expected, 1e-12);
  EXPECT_LT(after.target.x, -0.1) << "dragging right moves the camera left";
  EXPECT_LT(after.target.y, -0.05) << "dragging up moves the camera down";
  // The view only translates: every point at the target's depth moves by the drag on screen (a turn or
  // a roll would move the corners differently from the centre).
  for (const glm::dvec3 offset : {glm::dvec3(1, 0, 0), glm::dvec3(0, 5, -1) / std::sqrt(26.0), glm::dvec3(-0.7, -0.3, 0.06)}) {
    const glm::dvec2 was = project(before, before.target + offset, 800, 600);
    const glm::dvec2 now = project(after, before.target + offset, 800, 600);
    EXPECT_NEAR(now.x - was.x, 120.0, 1e-6);
    EXPECT_NEAR(now.y - was.y, -45.0, 1e-6);
  }

  // The point at target depth follows the cursor: a full-height drag pans by the visible height.
  ViewerControls w(home_camera(), {0, 1, 0}, unit_box());
  w.set_viewport(800, 600);
  w.pan(0.0, 600.0);
  const double visible = 2.0 * glm::length(home_camera().eye) * std::tan(20.0 * kPi / 180.0);
  EXPECT_NEAR(glm::length(w.camera().target), visible, 1e-9);
  expect_near(w.camera().target, visible * screen_up, 1e-9);  // dragging down moves the camera up
}

// The same grab rule from a turned, zoomed camera in a wide viewport: the amount scales with the
// distance and the viewport height, the direction with the camera's own frame.
TEST(ViewerControls, PanFollowsTheCursorFromAnyView) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.set_viewport(1280, 400);
  v.orbit(2.1, -0.6);
  v.zoom(3.0);
  for (const glm::dvec2 drag : {glm::dvec2(-200.0, 0.0), glm::dvec2(0.0, 37.5), glm::dvec2(333.0, -150.0)}) {
    const render::Camera before = v.camera();
    const glm::dvec2 at = project(before, before.target, 1280, 400);
    EXPECT_NEAR(at.x, 640.0, 1e-9);
    EXPECT_NEAR(at.y, 200.0, 1e-9);
    v.pan(drag.x, drag.y);
    const render::Camera after = v.camera();
    const glm::dvec2 grabbed = project(after, before.target, 1280, 400);
    EXPECT_NEAR(grabbed.x, 640.0 + drag.x, 1e-6) << drag.x << ", " << drag.y;
    EXPECT_NEAR(grabbed.y, 200.0 + drag.y, 1e-6) << drag.x << ", " << drag.y;
    expect_near(after.eye - after.target, before.eye - before.target, 1e-9);
    // Moved by |drag| pixels' worth at the target's depth, in the image plane.
    const double per_pixel = 2.0 * v.distance() * std::tan(20.0 * kPi / 180.0) / 400.0;
    EXPECT_NEAR(glm::length(after.target - before.target), glm::length(drag) * per_pixel, 1e-9);
    EXPECT_NEAR(glm::dot(after.target - before.target, before.eye - before.target), 0.0, 1e-9);
  }
}

TEST(ViewerControls, DragStateMachine) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.set_viewport(800, 600);
  EXPECT_FALSE(v.move(10, 10)) << "idle";
  v.press(MouseButton::left, false, 10, 10);
  EXPECT_TRUE(v.orbiting());
  v.press(MouseButton::right, false, 10, 10);  // ignored during a drag
  EXPECT_TRUE(v.orbiting());
  EXPECT_FALSE(v.move(10, 10)) << "no motion";
  const double d = v.distance();
  EXPECT_TRUE(v.move(110, 10));
  EXPECT_NEAR(v.distance(), d, 1e-9);
  EXPECT_LT(v.camera().eye.x, 0.0) << "drag right: the model turns right, the eye goes left";
  v.release(MouseButton::right);
  EXPECT_TRUE(v.orbiting()) << "not the button that started it";
  v.release(MouseButton::left);
  EXPECT_FALSE(v.dragging());
  const glm::dvec3 eye = v.camera().eye;
  EXPECT_FALSE(v.move(300, 300));
  expect_near(v.camera().eye, eye, 0.0);

  for (auto [button, shift] : {std::pair{MouseButton::left, true}, std::pair{MouseButton::right, false},
                               std::pair{MouseButton::middle, false}}) {
    v.press(button, shift, 0, 0);
    EXPECT_TRUE(v.panning());
    const glm::dvec3 offset = v.camera().eye - v.camera().target;
    EXPECT_TRUE(v.move(25, -5));
    expect_near(v.camera().eye - v.camera().target, offset);
    v.release(button);
    EXPECT_FALSE(v.dragging());
  }
}

TEST(ViewerControls, ResetRestoresHome) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.orbit(1.0, 0.3);
  v.pan(40, 40);
  v.zoom(5);
  v.reset();
  const render::Camera c = v.camera();
  expect_near(c.eye, home_camera().eye, 0.0);
  expect_near(c.target, home_camera().target, 0.0);
  EXPECT_EQ(c.near, home_camera().near);
}

TEST(ViewerControls, NearPlaneFollowsTheBoundingSphereOnceMoved) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.orbit(0.2, 0.0);
  const double r = std::sqrt(3.0);
  EXPECT_NEAR(v.camera().near, std::max(glm::length(home_camera().eye) - 1.5 * r, 1e-3 * v.distance()), 1e-9);
  v.zoom(8);  // inside the sphere: a small fraction of the distance
  EXPECT_NEAR(v.camera().near, 1e-3 * v.distance(), 1e-12);
}

TEST(ViewerControls, EyeLightsFollowTheCamera) {
  render::Camera c = home_camera();
  expect_near(eye_to_world(c, {0, 0, 1}), glm::normalize(c.eye - c.target));
  ViewerControls v(c, {0, 1, 0}, unit_box());
  v.orbit(kPi, 0.0);  // behind the model: the "upper left" light is still upper left of the viewer
  const render::Camera b = v.camera();
  const glm::dmat3 frame = glm::transpose(b.rotation());  // columns: right, up, back
  const glm::dvec3 l = eye_to_world(b, glm::normalize(glm::dvec3(-0.6, 0.7, 0.5)));
  EXPECT_LT(glm::dot(l, frame[0]), 0.0);
  EXPECT_GT(glm::dot(l, frame[1]), 0.0);
  EXPECT_GT(glm::dot(l, frame[2]), 0.0);
  EXPECT_NEAR(glm::length(l), 1.0, 1e-12);
}

TEST(ViewerControls, LightingPresetsCycle) {
  EXPECT_TRUE(lighting_preset(0).lights.empty());
  EXPECT_EQ(lighting_preset(1).lights.size(), 1u);
  EXPECT_EQ(lighting_preset(2).lights.size(), 2u);
  EXPECT_EQ(lighting_preset(kLightingPresets).lights.size(), 0u);
  for (int i = 0; i < kLightingPresets; ++i) {
    const LightingPreset p = lighting_preset(i);
    EXPECT_LE(p.lights.size() + 1, 4u) << "PS_MAX_LIGHTS";
    float facing = p.headlight;  // diffuse intensity on a surface facing the viewer
    for (const EyeLight& l : p.lights) facing += l.color.x * float(std::max(l.direction.z, 0.0));
    EXPECT_GT(facing, 0.7f) << p.name;
    EXPECT_LT(facing, 1.1f) << p.name;
  }
}


TEST(ViewerControls, DoubleClickRecentresOnThePickedPoint) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.set_viewport(800, 600);
  int asked = 0;
  double asked_x = 0.0;
  v.set_picker([&](const render::Camera&, double x, double) -> std::optional<glm::dvec3> {
    ++asked;
    asked_x = x;
    return glm::dvec3(0.5, 0.25, 0.0);
  });
  EXPECT_FALSE(v.press(MouseButton::left, false, 100, 100, 1.0));
  v.release(MouseButton::left);
  EXPECT_EQ(asked, 0) << "one click picks nothing";
  EXPECT_FALSE(v.press(MouseButton::left, false, 101, 100, 1.0 + 2 * ViewerControls::kDoubleClickSeconds));
  v.release(MouseButton::left);
  EXPECT_EQ(asked, 0) << "too slow";
  EXPECT_FALSE(v.press(MouseButton::left, false, 140, 100, 1.0 + 2 * ViewerControls::kDoubleClickSeconds + 0.1));
  v.release(MouseButton::left);
  EXPECT_EQ(asked, 0) << "too far apart";
  const glm::dvec3 eye = v.camera().eye;
  EXPECT_TRUE(v.press(MouseButton::left, false, 141, 101, 1.0 + 2 * ViewerControls::kDoubleClickSeconds + 0.2));
  v.release(MouseButton::left);
  EXPECT_EQ(asked, 1);
  EXPECT_EQ(asked_x, 141.0);
  expect_near(v.camera().target, {0.5, 0.25, 0.0});
  expect_near(v.camera().eye, eye);  // the eye stays; the view turns
  v.orbit(0.7, 0.2);  // now about the picked point
  expect_near(v.camera().target, {0.5, 0.25, 0.0});
  EXPECT_NEAR(glm::length(v.camera().eye - glm::dvec3(0.5, 0.25, 0.0)), glm::length(eye - glm::dvec3(0.5, 0.25, 0.0)),
              1e-9);
}

TEST(ViewerControls, FrameAllFitsTheBoundsAlongTheViewDirection) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.set_viewport(800, 600);
  v.orbit(0.4, 0.1);
  v.pan(300, -200);
  v.zoom(-6);
  const glm::dvec3 dir = glm::normalize(v.camera().eye - v.camera().target);
  v.frame_all();
  const render::Camera c = v.camera();
  expect_near(c.target, {0, 0, 0});
  expect_near(glm::normalize(c.eye - c.target), dir);
  // The sphere of radius sqrt(3) touches the vertical field of view (the narrower one at 800x600).
  const double half = 0.5 * c.fov_y_deg * kPi / 180.0;
  EXPECT_NEAR(std::sqrt(3.0) / glm::length(c.eye), std::sin(half) / 1.02, 1e-9);
}

TEST(ViewerControls, FlyLooksAboutTheEyeAndMovesAlongTheView) {
  ViewerControls v(home_camera(), {0, 1, 0}, unit_box());
  v.set_viewport(800, 600);
  v.set_fly(true);
  const render::Camera before = v.camera();
  const glm::dmat3 frame = glm::transpose(before.rotation());  // columns: right, up, back
  v.press(MouseButton::left, false, 400, 300);
  EXPECT_TRUE(v.move(440, 280));  // drag right and up: look right and up
  v.release(MouseButton::left);
  const render::Camera after = v.camera();
  expect_near(after.eye, before.eye);  // looking turns about the eye
  const glm::dvec3 fwd = glm::normalize(after.target - after.eye);
  EXPECT_GT(glm::dot(fwd, frame[0]), 0.0) << "right";
  EXPECT_GT(glm::dot(fwd, frame[1]), 0.0) << "up";
  EXPECT_NEAR(glm::length(after.target - after.eye), glm::length(before.target - before.eye), 1e-9);

  const glm::dvec3 right = glm::transpose(after.rotation())[0];
  v.fly(1.0, 0.5, 2.0);
  expect_near(v.camera().eye, after.eye + 2.0 * fwd + 1.0 * right);
  expect_near(v.camera().target - v.camera().eye, after.target - after.eye);
  v.set_fly(false);
  v.press(MouseButton::left, false, 0, 0);
  v.move(50, 0);
  EXPECT_TRUE(v.orbiting());
  expect_near(v.camera().target, after.target + 2.0 * fwd + 1.0 * right);  // orbiting turns about the target
}

}  // namespace
}  // namespace ps::app
