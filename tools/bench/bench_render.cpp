// Rendering throughput: splats per second for each shading mode at 512x512 and 1920x1080, for 100k and
// 1M splats, next to one-pixel GL_POINTS of the same count in the same run. One JSON line per case.
// usage: bench_render [--frames N] [--counts 100000,1000000]
// Scene: splats tangent to a torus (one per uniform sample, radius 1.5x the sample spacing), seen whole,
// so every splat lands on screen; the camera orbits a little between frames. Modes "gouraud-late" and
// "phong-late" switch off the accumulation pass's early depth test (RenderSettings::early_depth_test), the
// A/B of that optimization in the same run: the torus hides about half of itself.
#include "app/cli.h"
#include "geom/analytic_surfaces.h"
#include "io/json_io.h"
#include "render/gl_context.h"
#include "render/splat_renderer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <epoxy/gl.h>
#include <numbers>
#include <string>
#include <vector>

namespace {

std::vector<ps::Splat> torus_splats(std::size_t n) {
  const ps::PointSet pts = ps::sample_analytic(ps::AnalyticSurface::torus, n, 5);
  const double area = 4.0 * std::numbers::pi * std::numbers::pi * 1.0 * 0.35;
  const double r = 1.5 * std::sqrt(area / double(n));
  std::vector<ps::Splat> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 nrm(pts.normals[i]);
    const glm::dvec3 a = std::abs(nrm.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(nrm, a)), v = glm::cross(nrm, u);
    ps::Splat s;
    s.center = pts.positions[i];
    s.axis_u = glm::vec3(u * r);
    s.axis_v = glm::vec3(v * r);
    s.normal = glm::vec3(nrm);
    s.alpha = 0.05f;
    s.beta = -0.02f;
    out.push_back(s);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 5;
  std::vector<std::size_t> counts = {100000, 1000000};
  CLI::App cli("bench_render", "bench_render");
  ps::app::setup_cli(cli, "usage: bench_render [--frames N] [--counts 100000,1000000]\n");
  cli.add_option("--frames", frames)->transform(ps::app::whole_in(1, 1000000));
  ps::app::add_parsed(cli, "--counts", counts, [](const std::string& t) {
    std::vector<std::size_t> out;
    for (std::size_t a = 0; a <= t.size();) {
      const std::size_t b = std::min(t.find(',', a), t.size());
      out.push_back(std::size_t(ps::app::parse_whole(t.substr(a, b - a), 1, 1ll << 32)));
      a = b + 1;
    }
    return out;
  }, "N,N,...");
  const int status = ps::app::tool_main("bench_render", [&] {
    return ps::app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc)) ? -1 : 0;
  });
  if (status >= 0) return status;
  auto context = ps::render::create_headless_context();
  const std::string gl = context->description();
  ps::render::SplatRenderer renderer;
  const std::pair<int, int> sizes[] = {{512, 512}, {1920, 1080}};
  for (const std::size_t n : counts) {
    const std::vector<ps::Splat> splats = torus_splats(n);
    const ps::render::SplatBatch batch(splats);
    const ps::render::SplatBatch* batches[] = {&batch};
    ps::Bounds box;
    for (const auto& s : splats) box.extend(s.center);
    for (const auto& [w, h] : sizes) {
      ps::render::RenderTarget target(w, h);
      for (const std::string mode : {"points", "flat", "gouraud", "phong", "gouraud-late", "phong-late"}) {
        ps::render::RenderSettings settings;
        const bool late = mode.ends_with("-late");
        if (mode != "points") settings.mode = ps::render::parse_shading_mode(mode.substr(0, mode.find('-')));
        settings.early_depth_test = !late;
        std::vector<double> wall, gpu, accumulate;
        for (int f = -1; f < frames; ++f) {  // frame -1 warms up (shader compilation, first upload)
          const ps::render::Camera cam = ps::render::orbit_camera(box, 30.0 + 5.0 * f, 25.0, {0, 0, 1}, double(w) / h);
          glFinish();
          const auto t0 = std::chrono::steady_clock::now();
          const ps::render::FrameStats st = mode != "points" ? renderer.render(cam, batches, target, settings)
                                                             : renderer.render_points(cam, batches, target, settings);
          glFinish();
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          if (f >= 0) wall.push_back(ms), gpu.push_back(st.ms_total()), accumulate.push_back(st.ms_accumulate);
        }
        std::sort(wall.begin(), wall.end());
        std::sort(gpu.begin(), gpu.end());
        std::sort(accumulate.begin(), accumulate.end());
        const double med = wall[wall.size() / 2], med_gpu = gpu[gpu.size() / 2];
        nlohmann::ordered_json line;
        line["bench"] = "render";
        line["mode"] = mode;
        line["splats"] = n;
        line["width"] = w;
        line["height"] = h;
        line["frames"] = frames;
        line["median_ms"] = ps::json_rounded(med, 2);
        line["median_gpu_ms"] = ps::json_rounded(med_gpu, 2);
        line["median_accumulate_ms"] = ps::json_rounded(accumulate[accumulate.size() / 2], 2);
        line["splats_per_second"] = ps::json_rounded(double(n) / (med * 1e-3), 0);
        line["gl"] = gl;
        std::puts(ps::json_text(line).c_str());
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
