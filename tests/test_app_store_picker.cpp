// Picking against a store's occupancy grid and leaf splats: points under pixels land on the true surface
// (an analytic sphere and the procedural terrain, intersected independently here) within one sample
// spacing, with nothing streamed below the root; rays that miss find nothing; and a double click through
// ViewerControls re-centres the orbit on the picked point.
#include "app/store_picker.h"
#include "app/store_view.h"
#include "app/viewer_controls.h"
#include "geom/procedural.h"
#include "render/camera.h"
#include "render/gl_context.h"
#include "stream/streamer.h"

#include "stream_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ps::app {
namespace {

constexpr std::size_t kSphereSamples = 100000;

std::string sphere_store() {
  static const std::string path =
      test::procedural_store(ProceduralSurface::sphere, 3, kSphereSamples, "picker_sphere");
  return path;
}

/// Nearest t > 0 where origin + t * dir (unit) meets the unit sphere, or -1.
double ray_sphere(const glm::dvec3& o, const glm::dvec3& d) {
  const double b = glm::dot(o, d), c = glm::dot(o, o) - 1.0, disc = b * b - c;
  if (disc < 0.0) return -1.0;
  const double t = -b - std::sqrt(disc);
  return t > 0.0 ? t : -1.0;
}

render::Camera sphere_camera() {
  render::Camera c;
  c.eye = {0.4, 0.9, 3.6};
  c.target = {0.0, 0.0, 0.0};
  c.up = {0.0, 1.0, 0.0};
  c.fov_y_deg = 40.0;
  return c;
}

/// Only the pinned top streamed: what a viewer holds before any detail has arrived.
void expect_nothing_below_root_resident(const Store& store) {
  stream::StreamConfig config;
  config.budgets.gpu_bytes = stream::Streamer::minimum_budgets(stream::Hierarchy(store)).gpu_bytes;
  stream::Streamer streamer(store, config);
  stream::FramePlan plan;
  while (streamer.prime(plan)) {
  }
  const stream::Hierarchy& h = streamer.hierarchy();
  for (std::int32_t n = 0; n < std::int32_t(h.size()); ++n)
    if (n != h.root() && h[n].bytes() > 0) {
      EXPECT_FALSE(streamer.resident(n)) << "node " << n;
    }
}

TEST(StorePicker, SphereHitsWithinOneSampleSpacing) {
  const Store store(sphere_store());
  ASSERT_GT(store.depth(), 1);
  expect_nothing_below_root_resident(store);
  const StorePicker picker(store);
  const double spacing = std::sqrt(4.0 * std::numbers::pi / double(kSphereSamples));
  EXPECT_LT(picker.voxel_size(), 1.0) << "the grid is finer than the sphere";
  const render::Camera cam = sphere_camera();
  const int w = 320, h = 240;
  int hits = 0, misses = 0, on_splat = 0;
  for (int y = 4; y < h; y += 16)
    for (int x = 4; x < w; x += 16) {
      const glm::dvec3 d = render::pixel_ray(cam, x + 0.5, y + 0.5, w, h);
      const double t_true = ray_sphere(cam.eye, d);
      const std::optional<PickHit> hit = picker.pick(cam.eye, d);
      if (t_true < 0.0) {
        // Off the sphere by more than a couple of voxels: nothing there to pick.
        const double closest = glm::length(cam.eye + glm::dot(-cam.eye, d) * d);
        if (closest > 1.0 + 3.0 * picker.voxel_size()) {
          EXPECT_FALSE(hit) << x << "," << y;
          ++misses;
        }
        continue;
      }
      ASSERT_TRUE(hit) << x << "," << y;
      ++hits;
      on_splat += hit->on_splat;
      const glm::dvec3 truth = cam.eye + t_true * d;
      // Grazing rays meet the surface at a shallow angle: judge the distance to the surface, and the
      // distance along the ray only where the ray is steep.
      EXPECT_LE(std::abs(glm::length(hit->point) - 1.0), spacing) << x << "," << y;
      if (-glm::dot(d, truth) > 0.5) {
        EXPECT_LE(glm::length(hit->point - truth), spacing) << x << "," << y;
      }
      EXPECT_NEAR(glm::length(hit->point - cam.eye), hit->t, 1e-9);
    }
  EXPECT_GT(hits, 60);
  EXPECT_GT(misses, 60);
  EXPECT_GE(on_splat, hits * 9 / 10) << "the leaf splats, not just the voxels, answer nearly every pick";
}

TEST(StorePicker, TerrainHitsWithinOneSampleSpacing) {
  const Store store(test::terrain_store());
  const StorePicker picker(store);
  const double spacing = 1000.0 / std::sqrt(200000.0);
  const render::Camera cam = test::terrain_camera(100.0, 150.0, 180.0, 500.0, 600.0);
  const int w = 320, h = 240;
  int hits = 0;
  for (int y = 60; y < h; y += 20)
    for (int x = 8; x < w; x += 24) {
      const glm::dvec3 d = render::pixel_ray(cam, x + 0.5, y + 0.5, w, h);
      // The true surface by bisection of z - height(x, y) along the ray (the terrain's slope is bounded).
      auto above = [&](double t) {
        const glm::dvec3 p = cam.eye + t * d;
        return p.z > terrain_height(p.x, p.y);
      };
      double lo = 0.0, hi = 0.0;
      for (double t = 1.0; t < 4000.0; t += 1.0)
        if (!above(t)) {
          lo = t - 1.0, hi = t;
          break;
        }
      if (hi == 0.0) continue;
      const glm::dvec3 p_hi = cam.eye + hi * d;
      if (p_hi.x < 0.0 || p_hi.x > 1000.0 || p_hi.y < 0.0 || p_hi.y > 1000.0) continue;
      for (int i = 0; i < 60; ++i) (above(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
      const glm::dvec3 truth = cam.eye + lo * d;
      const std::optional<PickHit> hit = picker.pick(cam.eye, d);
      ASSERT_TRUE(hit) << x << "," << y;
      ++hits;
      EXPECT_TRUE(hit->on_splat) << x << "," << y;
      EXPECT_LE(std::abs(hit->point.z - terrain_height(hit->point.x, hit->point.y)), spacing) << x << "," << y;
      const glm::dvec2 g = terrain_gradient(truth.x, truth.y);
      if (std::abs(glm::dot(d, glm::normalize(glm::dvec3(-g.x, -g.y, 1.0)))) > 0.5) {
        EXPECT_LE(glm::length(hit->point - truth), spacing) << x << "," << y;
      }
    }
  EXPECT_GT(hits, 50);
}

TEST(StorePicker, DoubleClickRecentresTheOrbitOnTheSurface) {
  const Store store(sphere_store());
  const StorePicker picker(store);
  const int w = 320, h = 240;
  const render::Camera home = sphere_camera();
  Bounds b;
  b.extend({-1, -1, -1});
  b.extend({1, 1, 1});
  ViewerControls v(home, home.up, b);
  v.set_viewport(w, h);
  v.set_picker([&](const render::Camera& c, double x, double y) -> std::optional<glm::dvec3> {
    const glm::dvec3 d = render::pixel_ray(c, x, y, w, h);
    if (auto hit = picker.pick(c.eye, d)) return hit->point;
    return std::nullopt;
  });
  const double x = 200.5, y = 90.5;
  v.press(MouseButton::left, false, x, y, 10.0);
  v.release(MouseButton::left);
  ASSERT_TRUE(v.press(MouseButton::left, false, x, y, 10.2));
  v.release(MouseButton::left);
  const glm::dvec3 d = render::pixel_ray(home, x, y, w, h);
  const glm::dvec3 truth = home.eye + ray_sphere(home.eye, d) * d;
  const double spacing = std::sqrt(4.0 * std::numbers::pi / double(kSphereSamples));
  EXPECT_LE(glm::length(v.camera().target - truth), spacing);
  EXPECT_LE(glm::length(v.camera().eye - home.eye), 1e-9);

  // A double click on empty space leaves the orbit alone.
  const glm::dvec3 target = v.camera().target;
  v.press(MouseButton::left, false, 2.0, 2.0, 20.0);
  v.release(MouseButton::left);
  EXPECT_FALSE(v.press(MouseButton::left, false, 2.0, 2.0, 20.1));
  v.release(MouseButton::left);
  EXPECT_EQ(v.camera().target, target);
}

TEST(StorePicker, DepthBufferPickAgreesOnTheDrawnSurface) {
  // The viewer's pick for content without a grid (a splat PLY, a point set) reads the frame's depth.
  auto context = render::create_headless_context();
  stream::StreamConfig config;
  config.deterministic = true;
  StoreContent content(test::terrain_store(), config);
  const render::Camera cam = test::terrain_camera(100.0, 150.0, 180.0, 500.0, 600.0);
  render::RenderTarget target(320, 240);
  for (int i = 0; i < 40; ++i) content.draw(cam, target, render::RenderSettings{});
  ASSERT_TRUE(content.last_frame().stream.complete);
  const double spacing = 1000.0 / std::sqrt(200000.0);
  int picked = 0;
  for (double y = 100.5; y < 240.0; y += 35.0)
    for (double x = 20.5; x < 320.0; x += 70.0) {
      const std::optional<glm::dvec3> p = pick_from_depth(cam, target, x, y);
      ASSERT_TRUE(p) << x << "," << y;
      ++picked;
      EXPECT_LE(std::abs(p->z - terrain_height(p->x, p->y)), spacing) << x << "," << y;
      const glm::dvec3 ray = render::pixel_ray(cam, x, y, 320, 240);
      EXPECT_LT(glm::length(glm::cross(*p - cam.eye, ray)), 1e-6 * glm::length(*p - cam.eye)) << "on the pixel's ray";
    }
  EXPECT_GE(picked, 16);
  EXPECT_FALSE(pick_from_depth(cam, target, -1.0, 10.0)) << "outside the image";
}

}  // namespace
}  // namespace ps::app
