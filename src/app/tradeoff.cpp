#include "app/tradeoff.h"

#include "app/fit_pipeline.h"
#include "geom/surface_scale.h"
#include "io/mesh.h"
#include "render/mesh_renderer.h"
#include "render/splat_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace ps::app {

namespace tradeoff_detail {

std::vector<render::Camera> views_around(const Bounds& bounds, const TradeoffOptions& o) {
  std::vector<render::Camera> cameras;
  const double aspect = double(o.render.width) / double(o.render.height);
  for (int v = 0; v < std::max(o.views, 1); ++v)
    cameras.push_back(render::orbit_camera(bounds, o.render.azimuth + 360.0 * v / std::max(o.views, 1),
                                           o.render.elevation, o.render.up, aspect, o.render.fov));
  return cameras;
}

double timed_median_ms(int repeat, const std::function<void()>& draw) {
  std::vector<double> ms;
  for (int i = 0; i < std::max(repeat, 1); ++i) {
    glFinish();
    const auto t0 = std::chrono::steady_clock::now();
    draw();
    glFinish();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

void record(TradeoffResult& result, TradeoffRow row, const render::RenderTarget& target,
            const RenderedView& reference, int inset) {
  const RenderedView view = read_view(target);
  row.errors = compare_views(reference, view, inset);
  if (row.view == 0) {
    result.images.push_back(view.color);
    result.heat_maps.push_back(error_heat_map(reference, view, inset));
  }
  result.rows.push_back(row);
}

ReferencePictures render_reference(const std::string& file, const PointSet* samples, double epsilon,
                                   const TradeoffOptions& o, const std::vector<render::Camera>& cameras,
                                   render::RenderTarget& target) {
  ReferencePictures out;
  render::RenderSettings settings = o.render.settings;
  const bool is_mesh = open_point_source(file, o.render.sampling)->info().format.rfind("mesh", 0) == 0;
  if (is_mesh && o.mesh_reference) {
    Mesh mesh = read_mesh(file);
    compute_corner_normals(mesh, o.render.sampling.crease_angle_deg);
    render::MeshRenderer mesh_renderer;
    const render::MeshBatch batch(mesh);
    for (const render::Camera& cam : cameras) {
      mesh_renderer.render(cam, batch, target, settings);
      out.views.push_back(read_view(target));
    }
    out.mesh = true;
    out.primitives = batch.triangles();
    out.bounds = bounds_of(mesh.vertices);
    return out;
  }
  const LoadedSamples loaded = samples ? LoadedSamples{} : load_samples(file, o.render.sampling, 0, true);
  const PointSet& points = samples ? *samples : loaded.points;
  CoverParams params;
  const Cover cover = fit_samples(points, params, epsilon, true);
  const render::SplatBatch batch(cover.splats);
  const render::SplatBatch* batches[] = {&batch};
  render::SplatRenderer splat_renderer;
  settings.mode = render::ShadingMode::phong;
  for (const render::Camera& cam : cameras) {
    splat_renderer.render(cam, batches, target, settings);
    out.views.push_back(read_view(target));
  }
  out.primitives = cover.splats.size();
  out.bounds = bounds_of(points.positions);
  return out;
}

std::string number(double v, int digits) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "nan";
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

}  // namespace tradeoff_detail

using namespace tradeoff_detail;

TradeoffResult run_tradeoff(const std::string& input, const TradeoffOptions& o,
                            const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  TradeoffResult result;
  const std::string ref_input = o.reference_input.empty() ? input : o.reference_input;
  const LoadedSamples in = load_samples(input, o.render.sampling, 0, o.quiet);
  const PointSet& points = in.points;
  result.samples = points.size();
  const Bounds bounds = bounds_of(points.positions);
  result.diagonal = glm::length(bounds.extent());
  const SurfaceScale scale = measure_surface_scale(points);
  result.auto_epsilon = auto_epsilon(scale), result.noise = scale.noise, result.spacing = scale.spacing;
  result.neighbor_angle_deg = scale.neighbor_angle_deg;
  // Every setting as a fraction of the diagonal, smallest first.
  std::vector<double> settings_rel = o.epsilons;
  for (const double f : o.auto_factors) settings_rel.push_back(f * result.auto_epsilon / result.diagonal);
  std::sort(settings_rel.begin(), settings_rel.end());
  const std::vector<render::Camera> cameras = views_around(bounds, o);
  render::RenderTarget target(o.render.width, o.render.height);
  render::SplatRenderer splat_renderer;
  render::RenderSettings settings = o.render.settings;

  // The reference: the mesh itself, or the samples fitted finer than any setting of the sweep.
  const double finest = settings_rel.front() * o.reference_factor;
  const ReferencePictures ref = render_reference(ref_input, o.reference_input.empty() ? &points : nullptr,
                                                 finest * result.diagonal, o, cameras, target);
  const std::vector<RenderedView>& reference = ref.views;
  result.reference = ref.mesh ? "mesh (" + std::to_string(ref.primitives) + " triangles)"
                              : "finest fit (epsilon " + number(finest, 3) + " x diagonal, " +
                                    std::to_string(ref.primitives) + " Phong splats" +
                                    (o.reference_input.empty() ? "" : " of " + o.reference_input) + ")";
  result.reference_image = reference.front().color;
  say("reference: " + result.reference);

  for (const double eps : settings_rel) {
    CoverParams params;
    const Cover cover = fit_samples(points, params, eps * result.diagonal, true, o.crease_angle_deg);
    result.crease_angle_deg = params.crease_angle_deg;
    const render::SplatBatch batch(cover.splats);
    const render::SplatBatch* batches[] = {&batch};
    say("epsilon " + number(eps, 3) + " x diagonal: " + std::to_string(cover.splats.size()) + " splats");
    ++result.settings;
    for (const render::ShadingMode mode : o.modes) {
      settings.mode = mode;
      for (std::size_t v = 0; v < cameras.size(); ++v) {
        TradeoffRow row;
        row.mode = mode;
        row.epsilon = eps * result.diagonal;
        row.epsilon_relative = eps;
        row.splats = cover.splats.size();
        row.clipped_splats = cover.stats.clipped_splats;
        row.bytes = 32 * cover.splats.size();
        row.view = int(v);
        row.ms_frame = timed_median_ms(o.repeat, [&] { splat_renderer.render(cameras[v], batches, target, settings); });
        record(result, row, target, reference[v], o.inset);
      }
    }
  }
  return result;
}

std::optional<Reach> splats_to_reach(std::vector<std::pair<double, double>> points, double level,
                                     bool higher_is_better) {
  std::sort(points.begin(), points.end());
  auto good = [&](double value) { return higher_is_better ? value >= level : value <= level; };
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!good(points[i].second)) continue;
    if (i == 0) return Reach{points[0].first, true};  // reached at the coarsest measured setting already
    const auto [s0, v0] = points[i - 1];
    const auto [s1, v1] = points[i];
    const double t = v1 != v0 ? std::clamp((level - v0) / (v1 - v0), 0.0, 1.0) : 1.0;
    return Reach{std::exp(std::log(s0) + t * (std::log(s1) - std::log(s0))), false};
  }
  return std::nullopt;
}

}  // namespace ps::app
