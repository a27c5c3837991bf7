// Image quality of the three shading modes against ground truth (the paper's Fig. 4 comparison, measured):
// a sphere of splats against an analytically ray-traced sphere under the same lights, and hole-free
// coverage of closed models against the mesh renderer.
#include "render/mesh_renderer.h"
#include "render/splat_renderer.h"
#include "render_test_util.h"

#include "geom/analytic_surfaces.h"
#include "io/mesh.h"
#include "io/point_source.h"
#include "render/image_io.h"
#include "splat/cover.h"

#include <cmath>
#include <filesystem>
#include <iostream>

namespace ps {
namespace {

using test::gl;
constexpr int kW = 400, kH = 400;

render::SplatRenderer& splat_renderer() {
  gl();
  static render::SplatRenderer* r = new render::SplatRenderer();
  return *r;
}

struct Rendered {
  render::Image color;
  std::vector<float> surface;  // bottom-up: normal xyz, eye depth
};

Rendered render_splats(const std::vector<Splat>& splats, const render::Camera& cam, render::ShadingMode mode) {
  render::SplatRenderer& renderer = splat_renderer();
  render::RenderTarget target(kW, kH);
  const render::SplatBatch batch(splats);
  const render::SplatBatch* batches[] = {&batch};
  render::RenderSettings s;
  s.mode = mode;
  renderer.render(cam, batches, target, s);
  return {render::image_from_gl(target.read_color(), kW, kH), target.read_surface()};
}

// The CPU twin of shaders/frame.glsl's shade() for the default settings (headlight only), in eye space.
double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double linear_to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? c * 12.92 : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}
double shade(const glm::dvec3& n, const glm::dvec3& v, double albedo) {
  const render::RenderSettings s;
  const glm::dvec3 l(0, 0, 1), h = glm::normalize(l + v);
  const double nl = std::max(glm::dot(n, l), 0.0), nh = std::max(glm::dot(n, h), 0.0);
  const double spec = nl > 0.0 ? std::pow(nh, double(s.shininess)) : 0.0;
  return s.ambient * albedo + s.headlight * (s.diffuse * nl * albedo + s.specular * spec);
}

struct Errors {
  double psnr = 0.0, mean_normal_deg = 0.0;
  std::size_t pixels = 0;
};

// Ray-traces the unit sphere per pixel and compares colour (PSNR over pixels both cover) and normals.
Errors against_ray_traced_sphere(const Rendered& r, const render::Camera& cam) {
  const glm::dmat3 rot = cam.rotation();
  const double albedo = srgb_to_linear(200.0 / 255.0);
  double se = 0.0, angle = 0.0;
  std::size_t n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const test::Ray ray = test::pixel_ray(cam, kW, kH, x, y);
      const glm::dvec3 d = glm::normalize(ray.dir);
      const double b = glm::dot(ray.origin, d), c = glm::dot(ray.origin, ray.origin) - 1.0;
      const double disc = b * b - c;
      const std::size_t gl_i = std::size_t(y) * kW + std::size_t(x);
      if (disc <= 0.0 || r.surface[4 * gl_i + 3] <= 0.0f) continue;
      const glm::dvec3 p = ray.origin + (-b - std::sqrt(disc)) * d;
      const glm::dvec3 normal_eye = rot * p, view_eye = -(rot * d);
      if (glm::dot(normal_eye, view_eye) < 0.2) continue;  // leave the silhouette band out
      const double value = 255.0 * linear_to_srgb(shade(normal_eye, view_eye, albedo));
      const std::size_t img_i = 4 * (std::size_t(kH - 1 - y) * kW + std::size_t(x));
      for (int ch = 0; ch < 3; ++ch) {
        const double e = double(r.color.rgba[img_i + std::size_t(ch)]) - value;
        se += e * e;
      }
      const glm::dvec3 rn(r.surface[4 * gl_i], r.surface[4 * gl_i + 1], r.surface[4 * gl_i + 2]);
      angle += std::acos(std::clamp(glm::dot(glm::normalize(rn), normal_eye), -1.0, 1.0));
      ++n;
    }
  Errors e;
  e.pixels = n;
  e.psnr = 10.0 * std::log10(255.0 * 255.0 / (se / double(3 * n)));
  e.mean_normal_deg = angle / double(n) * 180.0 / std::numbers::pi;
  return e;
}

TEST(ShadingModes, PhongBeatsGouraudBeatsFlatOnARayTracedSphere) {
  const PointSet pts = sample_analytic(AnalyticSurface::sphere, 6000, 17);
  CoverParams params;
  params.epsilon = 4e-3;  // coarse: a few hundred splats, as in the paper's Fig. 4 (3k splats on a torso)
  const std::vector<Splat> splats = cover_point_set(pts, params).splats;
  render::Camera cam;
  cam.eye = {1.2, 1.5, 2.6};
  cam.fov_y_deg = 40.0;
  Errors e[3];
  const render::ShadingMode modes[3] = {render::ShadingMode::flat, render::ShadingMode::gouraud,
                                        render::ShadingMode::phong};
  for (int m = 0; m < 3; ++m) {
    e[m] = against_ray_traced_sphere(render_splats(splats, cam, modes[m]), cam);
    std::cout << render::to_string(modes[m]) << ": PSNR " << e[m].psnr << " dB, mean normal error "
              << e[m].mean_normal_deg << " deg over " << e[m].pixels << " pixels (" << splats.size() << " splats)\n";
  }
  EXPECT_GT(e[0].pixels, 50000u);
  EXPECT_GT(e[1].psnr, e[0].psnr + 1.0);
  EXPECT_GT(e[2].psnr, e[1].psnr + 3.0);
  EXPECT_LT(e[1].mean_normal_deg, 0.9 * e[0].mean_normal_deg);
  EXPECT_LT(e[2].mean_normal_deg, 0.5 * e[1].mean_normal_deg);
}

// Pixels the reference covers, at least `band` pixels away from its silhouette, that the splats miss.
std::size_t holes(const std::vector<float>& reference, const std::vector<float>& splats, int band) {
  std::size_t missing = 0;
  auto covered = [&](const std::vector<float>& s, int x, int y) {
    return x >= 0 && y >= 0 && x < kW && y < kH && s[4 * (std::size_t(y) * kW + std::size_t(x)) + 3] > 0.0f;
  };
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      if (covered(splats, x, y)) continue;
      bool interior = true;
      for (int dy = -band; dy <= band && interior; ++dy)
        for (int dx = -band; dx <= band && interior; ++dx) interior = covered(reference, x + dx, y + dy);
      missing += interior;
    }
  return missing;
}

TEST(Coverage, NoHolesOnAClosedModelAgainstTheMeshReference) {
  const std::string path = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off";
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing: run tools/fetch-data.sh";
  Mesh mesh = read_mesh(path);
  compute_corner_normals(mesh, 45.0);
  MeshSampling sampling;
  sampling.samples = 100000;
  auto source = sample_mesh(mesh, sampling, path);
  const PointSet pts = read_all(*source);
  CoverParams params;
  params.epsilon = 1e-3 * glm::length(bounds_of(pts.positions).extent());
  const std::vector<Splat> splats = cover_point_set(pts, params).splats;
  gl();
  render::MeshRenderer mesh_renderer;
  const render::MeshBatch mesh_batch(mesh);
  std::vector<Splat> shrunk = splats;  // negative control: the test must see holes when splats are too small
  for (Splat& s : shrunk) s.axis_u *= 0.6f, s.axis_v *= 0.6f;
  std::size_t total = 0, control = 0;
  // Whole views, and close-ups (5 degree field of view) where the sample spacing spans several pixels and
  // any gap between splats would show.
  for (const auto& [az, el, fov] : {std::tuple{30.0, 20.0, 40.0}, {150.0, -30.0, 40.0}, {260.0, 60.0, 40.0},
                                    {30.0, 20.0, 5.0}, {200.0, 10.0, 5.0}}) {
    const render::Camera cam = render::orbit_camera(bounds_of(mesh.vertices), az, el, {0, 1, 0}, 1.0, fov);
    render::RenderTarget target(kW, kH);
    mesh_renderer.render(cam, mesh_batch, target, render::RenderSettings{});
    const std::vector<float> reference = target.read_surface();
    for (const auto mode : {render::ShadingMode::flat, render::ShadingMode::phong}) {
      const std::size_t h = holes(reference, render_splats(splats, cam, mode).surface, 2);
      std::cout << "view " << az << "," << el << " fov " << fov << " " << render::to_string(mode) << ": " << h << " hole pixels\n";
      total += h;
    }
    control += holes(reference, render_splats(shrunk, cam, render::ShadingMode::flat).surface, 2);
  }
  std::cout << "splats shrunk to 60%: " << control << " hole pixels\n";
  EXPECT_EQ(total, 0u);
  EXPECT_GT(control, 1000u);
}

}  // namespace
}  // namespace ps
