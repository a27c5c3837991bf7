// Image tests of the Phong splat passes on llvmpipe (Sec. 4): coverage and depth of single splats against
// CPU ray casting, clip lines, viewport-filling splats, far-from-origin scenes.
#include "render/splat_renderer.h"
#include "render_test_util.h"

#include "geom/analytic_surfaces.h"
#include "render/image_io.h"
#include "splat/cover.h"

#include <epoxy/gl.h>

#include <cmath>
#include <iostream>

namespace ps {
namespace {

using test::gl;

constexpr int kW = 512, kH = 512;

struct Frame {
  std::vector<float> surface;  // nx, ny, nz, eye depth
  std::vector<float> depth;    // reversed-Z depth buffer
  render::Image color;
  render::FrameStats stats;
};

Frame draw(const std::vector<Splat>& splats, const render::Camera& cam, render::ShadingMode mode,
           int w = kW, int h = kH, const glm::dvec3* origin = nullptr) {
  gl();
  static render::SplatRenderer* renderer = new render::SplatRenderer();  // lives as long as the context
  render::RenderTarget target(w, h);
  const render::SplatBatch batch = origin ? render::SplatBatch(splats, *origin) : render::SplatBatch(splats);
  const render::SplatBatch* batches[] = {&batch};
  render::RenderSettings settings;
  settings.mode = mode;
  Frame f;
  f.stats = renderer->render(cam, batches, target, settings);
  f.surface = target.read_surface();
  f.depth = target.read_depth();
  f.color = render::image_from_gl(target.read_color(), w, h);
  return f;
}

render::Camera front_camera(double distance) {
  render::Camera cam;
  cam.eye = {0, 0, distance};
  cam.target = {0, 0, 0};
  cam.up = {0, 1, 0};
  cam.fov_y_deg = 40.0;
  cam.near = 0.1;
  return cam;
}

Splat make_splat(const glm::dvec3& c, const glm::dvec3& u, const glm::dvec3& v) {
  Splat s;
  s.center = c;
  s.axis_u = glm::vec3(u);
  s.axis_v = glm::vec3(v);
  s.normal = glm::vec3(glm::normalize(glm::cross(u, v)));
  return s;
}

// Compares the rendered mask and depth buffer with CPU ray casting through every pixel centre.
struct MaskComparison {
  std::size_t analytic = 0, rendered = 0, mismatched = 0, mismatched_far_from_edge = 0;
  double worst_depth_rel = 0.0;
};

MaskComparison compare(const Splat& s, const render::Camera& cam, const Frame& f) {
  MaskComparison m;
  const glm::dvec3 np = s.plane_normal();
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const test::Ray r = test::pixel_ray(cam, kW, kH, x, y);
      const double denom = glm::dot(r.dir, np);
      bool inside = false;
      double edge = 1.0, depth = 0.0;
      if (denom != 0.0) {
        const double t = glm::dot(s.center - r.origin, np) / denom;
        const glm::dvec3 q = r.origin + t * r.dir;
        const glm::dvec2 uv = s.params(q);
        const double r2 = glm::dot(uv, uv);
        edge = std::abs(r2 - 1.0);
        for (const ClipLine& l : s.clip)
          if (l.active()) edge = std::min(edge, std::abs(l.a * uv.x + l.b * uv.y + l.c));
        inside = t > 0.0 && r2 <= 1.0 && s.clip[0].keeps(uv.x, uv.y) && s.clip[1].keeps(uv.x, uv.y);
        depth = test::eye_depth(cam, q);
      }
      const std::size_t i = std::size_t(y) * kW + std::size_t(x);
      const bool drawn = f.depth[i] > 0.0f;
      m.analytic += inside;
      m.rendered += drawn;
      if (inside != drawn) {
        ++m.mismatched;
        m.mismatched_far_from_edge += edge > 2e-3;
      }
      if (inside && drawn) {
        const double rendered_depth = cam.near / double(f.depth[i]);  // reversed Z: d = near / z_eye
        m.worst_depth_rel = std::max(m.worst_depth_rel, std::abs(rendered_depth - depth) / depth);
      }
    }
  return m;
}

TEST(SplatPass, HeadOnSplatCoversTheAnalyticArea) {
  const render::Camera cam = front_camera(5.0);
  const Splat s = make_splat({0, 0, 0}, {0.6, 0, 0}, {0, 0.3, 0});
  const Frame f = draw({s}, cam, render::ShadingMode::flat);
  const double px_per_unit = (kH / 2.0) / (5.0 * std::tan(20.0 * std::numbers::pi / 180.0));
  const double expected = std::numbers::pi * 0.6 * 0.3 * px_per_unit * px_per_unit;
  const MaskComparison m = compare(s, cam, f);
  std::cout << "head-on: " << m.rendered << " pixels, expected " << expected << "\n";
  EXPECT_NEAR(double(m.rendered), expected, 0.01 * expected);
  EXPECT_EQ(f.stats.drawn, 1u);
  EXPECT_EQ(m.mismatched_far_from_edge, 0u);
  EXPECT_LT(m.worst_depth_rel, 1e-5);
}

TEST(SplatPass, SplatAtEightyDegreesMatchesTheProjectedEllipse) {
  const render::Camera cam = front_camera(3.0);
  const double a = 80.0 * std::numbers::pi / 180.0;
  // Normal tilted 80 degrees away from the view axis, about the vertical: a thin, perspective ellipse.
  const glm::dvec3 u(std::cos(a), 0.0, -std::sin(a)), v(0.0, 1.0, 0.0);
  const Splat s = make_splat({0.2, -0.1, 0.0}, 1.0 * u, 0.5 * v);
  const Frame f = draw({s}, cam, render::ShadingMode::flat);
  const MaskComparison m = compare(s, cam, f);
  std::cout << "80 degrees: " << m.rendered << " pixels drawn, " << m.analytic << " analytic, " << m.mismatched
            << " differ (all within 2e-3 of the boundary: " << (m.mismatched_far_from_edge == 0) << "), worst depth "
            << m.worst_depth_rel << "\n";
  ASSERT_GT(m.analytic, 1000u);
  EXPECT_NEAR(double(m.rendered), double(m.analytic), 0.01 * double(m.analytic));
  EXPECT_EQ(m.mismatched_far_from_edge, 0u);
  EXPECT_LT(m.worst_depth_rel, 1e-5);
}

TEST(SplatPass, ClipLineCutsAlongTheProjectedLine) {
  const render::Camera cam = front_camera(4.0);
  const double a = 50.0 * std::numbers::pi / 180.0;
  const glm::dvec3 u(std::cos(a), 0.0, -std::sin(a)), v(0.0, 1.0, 0.0);
  Splat s = make_splat({0, 0, 0}, 0.8 * u, 0.8 * v);
  const glm::vec2 dir = glm::normalize(glm::vec2(0.6f, 0.8f));
  s.clip[0] = {dir.x, dir.y, 0.2f};  // keeps 0.6u + 0.8v >= -0.2
  const Frame f = draw({s}, cam, render::ShadingMode::flat);
  const MaskComparison m = compare(s, cam, f);
  std::cout << "clip line: " << m.rendered << " drawn, " << m.analytic << " analytic, " << m.mismatched << " differ\n";
  ASSERT_GT(m.analytic, 5000u);
  EXPECT_EQ(m.mismatched_far_from_edge, 0u);
  EXPECT_LT(double(m.mismatched), 0.01 * double(m.analytic));
  // Without the line the splat covers clearly more: the cut is really there.
  Splat whole = s;
  whole.clip[0] = ClipLine{};
  EXPECT_GT(double(compare(whole, cam, draw({whole}, cam, render::ShadingMode::flat)).rendered), 1.2 * double(m.rendered));
}

TEST(SplatPass, SplatFillingTheWholeViewportRendersCorrectly) {
  // A splat far larger than the view, seen from close by at an angle: every pixel is on it (point sprites
  // would be capped at 255 px here), with exact depth everywhere.
  const render::Camera cam = front_camera(0.5);
  const glm::dvec3 u = glm::normalize(glm::dvec3(1.0, 0.0, -0.3)), v(0.0, 1.0, 0.0);
  const Splat s = make_splat({0, 0, -0.2}, 50.0 * u, 50.0 * v);
  const Frame f = draw({s}, cam, render::ShadingMode::phong);
  const MaskComparison m = compare(s, cam, draw({s}, cam, render::ShadingMode::flat));
  EXPECT_EQ(m.analytic, std::size_t(kW) * kH);
  EXPECT_EQ(m.rendered, std::size_t(kW) * kH);
  EXPECT_LT(m.worst_depth_rel, 1e-5);
  std::size_t lit = 0;
  for (std::size_t i = 0; i < f.color.rgba.size(); i += 4) lit += f.color.rgba[i] < 250;  // not background
  EXPECT_EQ(lit, std::size_t(kW) * kH);
}

TEST(SplatPass, SplatCrossingTheEyePlaneCoversItsVisiblePartAndLittleMore) {
  // Ground under and behind the camera, the eye 0.3 above it: the ellipse's projection is unbounded, and
  // the vertex stage bounds the part in front of the near plane (chord ends and tangent points). Coverage
  // must match ray casting, and the fragments shaded must stay near that part's box, not the viewport
  // (GL_FRAGMENT_SHADER_INVOCATIONS per splat pass; measured 1.04 and 1.08 times the covered pixels; the
  // whole viewport, as the vertex stage drew before, would be 2.4 and 3.3 times).
  gl();
  ASSERT_TRUE(epoxy_has_gl_extension("GL_ARB_pipeline_statistics_query"));
  for (const double radius : {5.0, 1.2}) {
    render::Camera cam = front_camera(1.0);
    cam.target = {0.0, 0.0, -5.0};
    const Splat s = make_splat({0.3, -0.3, -0.2}, {radius, 0, 0}, {0, 0, -0.8 * radius});
    GLuint query = 0;
    glGenQueries(1, &query);  // glCreateQueries rejects this target on Mesa 22.3
    glBeginQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB, query);
    const Frame f = draw({s}, cam, render::ShadingMode::gouraud);
    glEndQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB);
    GLuint64 invocations = 0;
    glGetQueryObjectui64v(query, GL_QUERY_RESULT, &invocations);
    glDeleteQueries(1, &query);
    const MaskComparison m = compare(s, cam, f);
    std::cout << "radius " << radius << ": " << m.analytic << " pixels analytic, " << m.mismatched
              << " differ, " << invocations << " fragment invocations\n";
    EXPECT_GT(m.analytic, std::size_t(kW) * kH / 8);
    EXPECT_LT(m.analytic, std::size_t(kW) * kH * 3 / 4);
    EXPECT_EQ(m.mismatched_far_from_edge, 0u);
    // Two splat passes; the normalization pass shades every pixel once.
    const double per_pass = (double(invocations) - double(kW) * kH) / 2.0;
    EXPECT_LT(per_pass, 1.3 * double(m.analytic)) << "the quad is much larger than the splat";
  }
}

TEST(SplatPass, GroundSplatsTowardsTheHorizonGetQuadsTheirSize) {
  // The projected ellipse's discriminant, as a difference of two products, cancels for a small splat far
  // away and its sign is noise: the vertex stage then took the projection for unbounded and drew the
  // whole viewport, or a box that missed the splat. Ground splats of 0.8 m seen from 45 m up, out to 1.5 km
  // (a fly-through over a city): every one must get a quad of a few pixels.
  gl();
  render::Camera cam;
  cam.eye = {0.0, 45.0, 0.0};
  cam.target = {0.0, 0.0, -300.0};
  cam.up = {0.0, 1.0, 0.0};
  cam.fov_y_deg = 50.0;
  cam.near = 0.5;
  std::vector<Splat> splats;
  std::uint64_t state = 12345;
  auto uniform = [&state] {  // xorshift, in [0, 1)
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return double(state >> 11) / double(1ull << 53);
  };
  for (int i = 0; i < 4000; ++i) {
    const double z = -150.0 - 1350.0 * uniform(), x = (uniform() - 0.5) * 0.9 * -z, a = 6.28 * uniform();
    splats.push_back(make_splat({x, 0.0, z}, 0.8 * glm::dvec3(std::cos(a), 0, std::sin(a)),
                                0.5 * glm::dvec3(-std::sin(a), 0, std::cos(a))));
  }
  GLuint query = 0;
  glGenQueries(1, &query);  // glCreateQueries rejects this target on Mesa 22.3
  glBeginQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB, query);
  const Frame f = draw(splats, cam, render::ShadingMode::gouraud);
  glEndQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB);
  GLuint64 invocations = 0;
  glGetQueryObjectui64v(query, GL_QUERY_RESULT, &invocations);
  glDeleteQueries(1, &query);
  const double per_splat = (double(invocations) - double(kW) * kH) / 2.0 / double(splats.size());
  std::cout << f.stats.drawn << " of " << splats.size() << " drawn, " << per_splat
            << " fragment invocations per splat and pass\n";
  EXPECT_EQ(f.stats.drawn, splats.size());
  EXPECT_LT(per_splat, 100.0);  // llvmpipe shades whole 4x4 blocks: a few per small quad
}

TEST(SplatPass, ModelFarFromTheOriginRendersLikeAtTheOrigin) {
  const PointSet pts = sample_analytic(AnalyticSurface::torus, 20000, 2);
  CoverParams params;
  params.epsilon = 2e-3;
  const std::vector<Splat> near_splats = cover_point_set(pts, params).splats;
  const glm::dvec3 shift(6.4e6, 0.0, 3e6);
  std::vector<Splat> far_splats = near_splats;
  for (Splat& s : far_splats) s.center += shift;
  render::Camera cam = front_camera(4.0);
  cam.eye = {1.5, 2.5, 3.0};
  const Frame a = draw(near_splats, cam, render::ShadingMode::phong);
  cam.eye += shift;
  cam.target += shift;
  const glm::dvec3 far_origin = shift;  // the batch origin, kept in double
  const Frame b = draw(far_splats, cam, render::ShadingMode::phong, kW, kH, &far_origin);
  const double p = render::psnr(a.color, b.color);
  std::cout << "far from origin: PSNR " << p << " dB\n";
  EXPECT_GT(p, 50.0);
  // Naive float positions (origin at 0) would be off by ~0.25 m at 6.4e6 m: visibly broken.
  const glm::dvec3 zero(0.0);
  const Frame naive = draw(far_splats, cam, render::ShadingMode::phong, kW, kH, &zero);
  EXPECT_LT(render::psnr(a.color, naive.color), 30.0);
}

// A scan in nanometres or at astronomical scale: the vertex stage's conic takes fourth powers of eye-space
// lengths, which underflow or overflow float there (every splat drew as a one-pixel dot at 1e-10 and at
// 1e12 before eye space was rescaled, frame.glsl).
TEST(SplatPass, ModelsAtAnyScaleRenderLikeAtUnitScale) {
  const PointSet pts = sample_analytic(AnalyticSurface::torus, 20000, 2);
  CoverParams params;
  params.epsilon = 2e-3;
  const std::vector<Splat> unit = cover_point_set(pts, params).splats;
  render::Camera cam = front_camera(4.0);
  cam.eye = {1.5, 2.5, 3.0};
  cam.near = 0.0;  // automatic: scales with the distance
  const Frame a = draw(unit, cam, render::ShadingMode::phong);
  std::size_t covered = 0;
  for (std::size_t i = 0; i < a.depth.size(); ++i) covered += a.depth[i] > 0.0f;
  ASSERT_GT(covered, std::size_t(kW * kH / 10));
  for (const double scale : {std::ldexp(1.0, -34), std::ldexp(1.0, 40), 1e-10, 1e12}) {
    SCOPED_TRACE(scale);
    std::vector<Splat> scaled = unit;
    for (Splat& s : scaled) {
      s.center *= scale;
      s.axis_u = glm::vec3(glm::dvec3(s.axis_u) * scale);
      s.axis_v = glm::vec3(glm::dvec3(s.axis_v) * scale);
    }
    render::Camera c = cam;
    c.eye *= scale;
    c.target *= scale;
    const Frame b = draw(scaled, c, render::ShadingMode::phong);
    std::size_t same_coverage = 0, depth_off = 0;
    double worst_rel = 0.0;
    for (std::size_t i = 0; i < a.depth.size(); ++i) {
      same_coverage += (a.depth[i] > 0.0f) == (b.depth[i] > 0.0f);
      const float da = a.surface[4 * i + 3], db = b.surface[4 * i + 3];
      if (da > 0.0f && db > 0.0f) {
        const double rel = std::abs(double(db) / scale - double(da)) / double(da);
        worst_rel = std::max(worst_rel, rel);
        depth_off += rel > 1e-5;
      }
    }
    const double p = render::psnr(a.color, b.color);
    std::cout << "scale " << scale << ": PSNR " << p << " dB, coverage differs on " << a.depth.size() - same_coverage
              << " pixels, worst eye depth " << worst_rel << " relative, " << depth_off << " pixels over 1e-5\n";
    if (scale == std::ldexp(1.0, std::ilogb(scale))) {
      // A power of two scales every float operation exactly: the same picture, depths scaled exactly.
      EXPECT_TRUE(a.color.rgba == b.color.rgba);
      EXPECT_EQ(worst_rel, 0.0);
    } else {
      EXPECT_GT(p, 50.0);
      EXPECT_LT(a.depth.size() - same_coverage, std::size_t(20));
      // The blended depth of the few pixels where overlapping splats' weights round differently.
      EXPECT_LT(depth_off, covered / 1000);
      EXPECT_LT(worst_rel, 1e-2);
    }
  }
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(SplatPass, StatsCountCulledSplats) {
  const render::Camera cam = front_camera(5.0);
  const Splat visible = make_splat({0, 0, 0}, {0.3, 0, 0}, {0, 0.3, 0});
  const Splat behind = make_splat({0, 0, 8}, {0.3, 0, 0}, {0, 0.3, 0});        // behind the eye
  const Splat aside = make_splat({40, 0, 0}, {0.3, 0, 0}, {0, 0.3, 0});        // far outside the frustum
  Splat back = make_splat({0.5, 0.5, 0}, {0, 0.3, 0}, {0.3, 0, 0});            // normal facing away
  const Frame f = draw({visible, behind, aside, back}, cam, render::ShadingMode::phong);
  EXPECT_EQ(f.stats.submitted, 4u);
  EXPECT_EQ(f.stats.drawn, 2u);  // culling is off: the back-facing splat is drawn
  gl();
  render::SplatRenderer renderer;
  render::RenderTarget target(64, 64);
  const std::vector<Splat> all = {visible, behind, aside, back};
  const render::SplatBatch batch(all);
  const render::SplatBatch* batches[] = {&batch};
  render::RenderSettings settings;
  settings.cull_backfaces = true;
  EXPECT_EQ(renderer.render(cam, batches, target, settings).drawn, 1u);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(SplatPass, TinySplatsKeepEveryPixelCentreTheyCover) {
  // Radii of 0.7 to 3 pixels at odd sub-pixel offsets: the bounding quad (with its half-pixel pad) must
  // still contain every pixel centre inside the ellipse.
  const render::Camera cam = front_camera(5.0);
  const double px = 5.0 * std::tan(20.0 * std::numbers::pi / 180.0) / (kH / 2.0);  // object units per pixel
  for (const double r : {0.7, 1.3, 3.0}) {
    const Splat s = make_splat({0.37 * px, -0.21 * px, 0.0}, {r * px, 0, 0}, {0, 0.8 * r * px, 0});
    const MaskComparison m = compare(s, cam, draw({s}, cam, render::ShadingMode::flat));
    EXPECT_EQ(m.mismatched_far_from_edge, 0u) << "radius " << r << " px";
    EXPECT_EQ(m.rendered, m.analytic) << "radius " << r << " px";
  }
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

// Splats tangent to a sphere at Fibonacci points, each with a linear normal field that bends it towards
// the sphere's normals, large enough to overlap their neighbours several times.
std::vector<Splat> sphere_splats(double radius, std::size_t n, glm::vec3 color) {
  std::vector<Splat> out;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double r_splat = radius * 3.0 / std::sqrt(double(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n), rho = std::sqrt(1.0 - z * z);
    const glm::dvec3 nrm(rho * std::cos(golden * double(i)), rho * std::sin(golden * double(i)), z);
    const glm::dvec3 t = glm::normalize(glm::cross(nrm, std::abs(nrm.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0)));
    const glm::dvec3 b = glm::cross(nrm, t);
    Splat s = make_splat(radius * nrm, r_splat * t, 0.7 * r_splat * b);
    s.alpha = float(r_splat / radius);
    s.beta = float(0.7 * r_splat / radius);
    s.color = glm::u8vec3(glm::vec3(255.0f) * color);
    out.push_back(s);
  }
  return out;
}

TEST(SplatPass, RasterizedDepthAgreesWithTheFragmentStagesDepth) {
  // Depth complexity: an inner sphere wholly hidden behind an outer one (the early test drops its
  // fragments) and the outer one's back half, from outside, at a grazing angle and from inside the outer
  // sphere, where splats cross the near plane. The reference computes each pixel's depth in the fragment
  // stage and writes gl_FragDepth (tested after shading); the default takes it from the rasterizer,
  // interpolated from the corners of the quad on the splat's plane. Both are the ray-plane depth in
  // float, so the pictures agree to rounding: the same pixels covered but a few at coverage edges, eye
  // depths within 1e-5 and colours within one level but for a few pixels where a tie falls the other way:
  // a splat just at the visibility offset (0.1 radius behind the front, measured along the pixel's ray by
  // the reference, along the splat centre's by the default) blended into the average or not, or two
  // coincident splats in flat mode. Such a flip moves the blended eye depth by under one offset.
  gl();
  static render::SplatRenderer* renderer = new render::SplatRenderer();
  std::vector<Splat> splats = sphere_splats(1.0, 1500, {0.9f, 0.5f, 0.2f});
  const std::vector<Splat> inner = sphere_splats(0.6, 800, {0.2f, 0.4f, 0.9f});
  splats.insert(splats.end(), inner.begin(), inner.end());
  const render::SplatBatch batch(splats);
  const render::SplatBatch* batches[] = {&batch};
  render::Camera outside = front_camera(3.2), grazing = front_camera(3.2), inside = front_camera(0.8);
  grazing.eye = {2.9, 0.3, 1.2};
  inside.eye = {0.1, 0.75, 0.2};
  inside.near = 0.01;
  constexpr int w = 200, h = 160;
  for (const render::Camera& cam : {outside, grazing, inside})
    for (const render::ShadingMode mode : {render::ShadingMode::flat, render::ShadingMode::gouraud,
                                           render::ShadingMode::phong}) {
      std::vector<std::uint8_t> color[2];
      std::vector<float> surface[2];
      for (int early = 0; early < 2; ++early) {
        render::RenderTarget target(w, h);
        render::RenderSettings settings;
        settings.mode = mode;
        settings.early_depth_test = early == 1;
        renderer->render(cam, batches, target, settings);
        color[early] = target.read_color();
        surface[early] = target.read_surface();
      }
      std::size_t covered = 0, cover_differs = 0, color_differs = 0, depth_differs = 0;
      int worst_color = 0;
      double worst_depth = 0.0;
      for (std::size_t p = 0; p < std::size_t(w * h); ++p) {
        const float d0 = surface[0][4 * p + 3], d1 = surface[1][4 * p + 3];
        covered += d0 > 0.0f;
        if ((d0 > 0.0f) != (d1 > 0.0f)) {
          ++cover_differs;
          continue;
        }
        const double rel = d0 > 0.0f ? std::abs(double(d1) - double(d0)) / double(d0) : 0.0;
        worst_depth = std::max(worst_depth, rel);
        depth_differs += rel > 1e-5;
        int diff = 0;
        for (int k = 0; k < 3; ++k) diff = std::max(diff, std::abs(int(color[0][4 * p + k]) - int(color[1][4 * p + k])));
        color_differs += diff > 1;
        worst_color = std::max(worst_color, diff);
      }
      std::cout << render::to_string(mode) << ", eye " << cam.eye.x << "," << cam.eye.y << "," << cam.eye.z << ": "
                << covered << " px covered, " << cover_differs << " covered by one only, " << color_differs
                << " differ by more than one level (worst " << worst_color << "), " << depth_differs
                << " in eye depth by more than 1e-5 (worst " << worst_depth << ")\n";
      EXPECT_GT(covered, std::size_t(w * h) / 4) << "the scene must fill the view";
      EXPECT_LE(cover_differs, covered / 1000);
      EXPECT_LE(color_differs, covered / 500);
      EXPECT_LE(depth_differs, covered / 200);
      const double offset = 0.1 * 3.0 / std::sqrt(1500.0);  // 0.1 splat radius of the outer sphere
      EXPECT_LT(worst_depth, offset / 0.5) << "nearer than 0.5 the splats cross the near plane";
    }
}

}  // namespace
}  // namespace ps
