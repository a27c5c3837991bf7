// Numerical stability at the extremes (issue 11), per shading mode: grazing views of a plane and of a
// sphere (80, 85, 89 degrees from the normal at the image centre), a camera close to a sphere (splats
// larger than the screen), the sphere at 1e7 m, a near/far ratio of 1e6 (near = 1e-6 of the distance; the
// far plane is at infinity), and sub-pixel splats (the sphere 20 pixels wide). Each picture against the
// mesh renderer's (or, for 1e7 m and the near plane, against the same splats and mode in the plain
// setting: there any difference is the extreme's): shading PSNR inside the silhouettes, the silhouette
// fraction, NaN pixels, and holes (pixels inside the reference's silhouette, 2 px in, that no splat
// covers). The last column draws the same scene as a store (`build_store` of the same samples at the same
// tolerance) through the streaming runtime's compact path (32-byte records decoded on the GPU,
// deterministic, converged at --sse 0.5), Phong mode; for 1e7 m and the near plane against the store at
// the origin in the plain setting. One JSON line per case and mode, then a Markdown table.
// usage: report_stability [--size WxH]
#include "app/cli.h"
#include "app/render_options.h"
#include "app/fit_pipeline.h"
#include "app/shading_metrics.h"
#include "io/json_io.h"
#include "io/mesh.h"
#include "io/store_reader.h"
#include "preprocess/build_store.h"
#include "render/gl_context.h"
#include "render/mesh_renderer.h"
#include "render/splat_renderer.h"
#include "render/stream_renderer.h"
#include "stream/streamer.h"
#include "xyz_fixture.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <unistd.h>
#include <memory>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace ps;

struct Scene {
  Mesh mesh;
  std::vector<Splat> splats;
  std::unique_ptr<Store> store;  ///< the same samples built as a store, at the fit's tolerance
};

// Samples `mesh` (100k) and fits them (auto tolerance), then moves mesh and splats by `offset`; the moved
// samples are also built into a store under `work`.
Scene make_scene(Mesh mesh, const glm::dvec3& offset, const std::string& work) {
  compute_corner_normals(mesh, 45.0);
  MeshSampling sampling;
  sampling.samples = 100000;
  auto source = sample_mesh(mesh, sampling, "scene");
  PointSet points = read_all(*source);
  CoverParams params;
  Scene s;
  s.splats = app::fit_samples(points, params, std::nullopt, true).splats;
  for (auto& v : mesh.vertices) v += offset;
  for (auto& sp : s.splats) sp.center += offset;
  for (auto& p : points.positions) p += offset;
  s.mesh = std::move(mesh);
  std::filesystem::create_directories(work);
  BuildOptions o;
  o.inputs = {work + "/samples.xyz"};
  test::write_xyz(o.inputs[0], points);
  o.output = work + "/scene.store";
  o.memory_bytes = 64ull << 20;
  o.epsilon = params.epsilon;
  o.crease_angle_deg = params.crease_angle_deg;
  o.force = true;
  build_store(o);
  s.store = std::make_unique<Store>(o.output);
  return s;
}

// The deterministic runtime at `camera`, streamed until its cut is complete and nothing more uploads, then
// drawn in Phong mode.
void render_store_converged(const Store& store, const render::Camera& camera, render::RenderTarget& target) {
  stream::StreamConfig config;
  config.deterministic = true;
  config.sse_px = 0.5;
  stream::Streamer streamer(store, config);
  render::StreamRenderer renderer(streamer);
  renderer.prime();
  for (int i = 0; i < 100000; ++i) {
    const render::StreamFrame f = renderer.stream(camera, target.width(), target.height());
    if (f.stream.complete && f.stream.upload_bytes == 0) break;
  }
  render::RenderSettings s;
  s.mode = render::ShadingMode::phong;
  renderer.render(camera, target, s);
}

Mesh plane_mesh() {
  Mesh m;
  m.vertices = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

struct Case {
  std::string name;
  const Scene* scene;
  render::Camera camera;
  const Scene* reference_scene = nullptr;  ///< splats in the plain setting; null: the mesh
  render::Camera reference_camera = {};
};

}  // namespace

int main(int argc, char** argv) {
  std::pair<int, int> size{320, 240};
  CLI::App cli("report_stability", "report_stability");
  app::setup_cli(cli, "usage: report_stability [--size WxH]\n");
  app::add_parsed(cli, "--size", size, app::parse_image_size, "WxH");
  const int status = app::tool_main("report_stability", [&] {
    return app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc)) ? -1 : 0;
  });
  if (status >= 0) return status;
  const auto [w, h] = size;
  auto context = render::create_headless_context();
  render::SplatRenderer splat_renderer;
  render::MeshRenderer mesh_renderer;
  render::RenderTarget target(w, h);
  const std::string sphere_path = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/sphere966.off";
  const std::string work = (std::filesystem::temp_directory_path() / ("report_stability." + std::to_string(getpid()))).string();
  const Scene plane = make_scene(plane_mesh(), glm::dvec3(0.0), work + "/plane");
  const Scene sphere = make_scene(read_mesh(sphere_path), glm::dvec3(0.0), work + "/sphere");
  const Scene far_sphere = make_scene(read_mesh(sphere_path), glm::dvec3(1e7, -3e6, 5e6), work + "/far");
  const Bounds sb = bounds_of(sphere.mesh.vertices);
  const double r = 0.5 * glm::length(sb.extent()) / std::sqrt(3.0);
  auto look = [](glm::dvec3 eye, glm::dvec3 at, glm::dvec3 up, double fov = 40.0) {
    render::Camera c;
    c.eye = eye, c.target = at, c.up = up, c.fov_y_deg = fov;
    return c;
  };
  std::vector<Case> cases;
  for (const double deg : {80.0, 85.0, 89.0}) {
    const double a = deg * 3.14159265358979 / 180.0;
    cases.push_back({"grazing " + std::to_string(int(deg)) + " deg", &plane,
                     look({0.0, -2.5 * std::sin(a), 2.5 * std::cos(a)}, {0, 0, 0}, {0, 0, 1})});
  }
  const glm::dvec3 c = sb.center();
  // The sphere seen at a grazing angle: the image centre is the surface point above the centre, the view
  // direction `deg` from its normal, the eye half a radius away.
  for (const double deg : {80.0, 85.0, 89.0}) {
    const double a = deg * 3.14159265358979 / 180.0;
    const glm::dvec3 p = c + glm::dvec3(0, 0, r);
    cases.push_back({"sphere grazing " + std::to_string(int(deg)) + " deg", &sphere,
                     look(p + 0.5 * r * glm::dvec3(0.0, -std::sin(a), std::cos(a)), p, {0, 0, 1})});
  }
  cases.push_back({"camera at 1.05 r", &sphere, look(c + glm::dvec3(0, 0, 1.05 * r), c + glm::dvec3(0.3 * r, 0, 0), {0, 1, 0}, 70.0)});
  const render::Camera plain = look(c + glm::dvec3(0.4, 0.3, 1.0) * (3.0 * r), c, {0, 1, 0});
  render::Camera far_cam = plain;
  far_cam.eye += glm::dvec3(1e7, -3e6, 5e6), far_cam.target += glm::dvec3(1e7, -3e6, 5e6);
  cases.push_back({"at 1e7 m", &far_sphere, far_cam, &sphere, plain});
  render::Camera tiny_near = plain;
  tiny_near.near = 1e-6 * glm::length(plain.eye - plain.target);
  cases.push_back({"near/far 1e6", &sphere, tiny_near, &sphere, plain});
  cases.push_back({"sub-pixel (sphere 20 px wide)", &sphere,
                   look(c + glm::dvec3(0, 0, r / std::tan(20.0 * 3.14159265358979 / 180.0) * double(h) / 20.0), c, {0, 1, 0})});

  std::vector<std::string> table;
  for (const Case& k : cases) {
    app::RenderedView reference;
    if (!k.reference_scene) {
      const render::MeshBatch mesh(k.scene->mesh);
      mesh_renderer.render(k.camera, mesh, target, render::RenderSettings{});
      reference = app::read_view(target);
    }
    const render::SplatBatch batch(k.scene->splats);
    const render::SplatBatch* batches[] = {&batch};
    std::string row = "| " + k.name + " |";
    const render::ShadingMode modes[] = {render::ShadingMode::flat, render::ShadingMode::gouraud,
                                         render::ShadingMode::phong, render::ShadingMode::phong};
    for (int column = 0; column < 4; ++column) {
      const render::ShadingMode mode = modes[column];
      const bool compact = column == 3;  // the store through the streaming runtime
      render::RenderSettings s;
      s.mode = mode;
      if (k.reference_scene) {  // the same splats (or store) and mode in the plain setting
        const render::SplatBatch plain_batch(k.reference_scene->splats);
        const render::SplatBatch* plain_batches[] = {&plain_batch};
        if (compact) render_store_converged(*k.reference_scene->store, k.reference_camera, target);
        else splat_renderer.render(k.reference_camera, plain_batches, target, s);
        reference = app::read_view(target);
      }
      if (compact) render_store_converged(*k.scene->store, k.camera, target);
      else splat_renderer.render(k.camera, batches, target, s);
      const app::RenderedView view = app::read_view(target);
      std::size_t nan = 0, holes = 0;
      for (const float v : view.surface) nan += std::isnan(v);
      const std::vector<std::uint8_t> inside = app::interior_mask(reference, reference, 2);
      for (std::size_t i = 0; i < inside.size(); ++i) holes += inside[i] && !view.covered(i);
      const app::ShadingErrors e = app::compare_views(reference, view, 2);
      nlohmann::ordered_json line;
      line["report"] = "stability";
      line["case"] = k.name;
      line["mode"] = compact ? "phong-store" : render::to_string(mode);
      line["psnr_db"] = json_rounded(e.psnr_db, 2);
      line["median_normal_deg"] = json_rounded(e.median_normal_deg, 3);
      line["silhouette_fraction"] = json_rounded(e.silhouette_fraction, 4);
      line["nan_values"] = nan;
      line["holes"] = holes;
      line["compared"] = e.compared;
      line["size"] = std::to_string(w) + "x" + std::to_string(h);
      std::puts(json_text(line).c_str());
      char cell[160];
      std::snprintf(cell, sizeof cell, " %.1f dB, %.2f deg, sil. %.2f%%, %zu holes, %zu NaN |", e.psnr_db,
                    e.median_normal_deg, 100.0 * e.silhouette_fraction, holes, nan);
      row += cell;
    }
    table.push_back(row);
  }
  std::printf("\n| case | flat | gouraud | phong | phong, store (compact, streamed) |\n|---|---|---|---|---|\n");
  for (const std::string& row : table) std::printf("%s\n", row.c_str());
  std::filesystem::remove_all(work);
  return 0;
}
