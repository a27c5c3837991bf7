#include "app/fit_pipeline.h"

#include "app/progress.h"

#include "io/input_error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ps::app {

LoadedSamples load_samples(const std::string& path, const MeshSampling& sampling, int k, bool quiet) {
  LoadedSamples out;
  auto source = open_point_source(path, sampling);
  {
    Progress progress("reading", quiet);
    PointSet batch;
    const std::size_t total = source->info().declared_count;
    while (source->read(batch, 1 << 16)) {
      out.points.append(batch);
      progress.update(out.points.size(), std::max<std::size_t>(total, out.points.size()));
    }
  }
  out.read = source->stats();
  if (out.points.empty()) throw std::runtime_error(path + ": holds no usable samples (no points, or none with finite coordinates)");
  // Splat files hold centres as floats (with a float residual) and the fit squares lengths: coordinates
  // past 1e30 would become infinities in the file (the store's own bound, 1e18 of cube, is in build).
  out.bounds = bounds_of(out.points.positions);
  const glm::dvec3 far = glm::max(glm::abs(out.bounds.min), glm::abs(out.bounds.max));
  const double largest = std::max({far.x, far.y, far.z});
  constexpr double kMaxCoordinate = 1e30;
  if (largest > kMaxCoordinate) {
    char what[160];
    std::snprintf(what, sizeof what, "coordinates within 1e30 of the origin (one is %.3g; a splat file holds "
                  "floats): scale or shift the input", largest);
    throw InputError(path, 0, 0, what);
  }
  out.duplicates = drop_duplicate_positions(out.points);
  // Formats with mandatory colour fields (LAS 2/3/7/8) hold zeros when nothing was recorded: all-black
  // colour is "no colour", which gets the neutral material instead.
  if (out.points.has_colors() &&
      std::all_of(out.points.colors.begin(), out.points.colors.end(), [](const glm::u8vec3& c) { return c == glm::u8vec3(0); })) {
    out.points.colors.clear();
    out.colors_ignored = true;
  }
  NormalEstimation ne;
  if (k > 0) ne.k = k;
  out.normals = estimate_normals(out.points, ne);
  return out;
}

Cover fit_samples(const PointSet& points, CoverParams& params, std::optional<double> epsilon, bool quiet,
                  std::optional<double> crease_angle_deg, const SurfaceScale* measured) {
  SurfaceScale scale;
  if (measured) scale = *measured;
  else if (!epsilon || !crease_angle_deg) scale = measure_surface_scale(points);
  params.epsilon = epsilon ? *epsilon : auto_epsilon(scale);
  params.crease_angle_deg = crease_angle_deg ? *crease_angle_deg : auto_crease_angle(scale, CoverParams{}.crease_angle_deg);
  if (!(params.epsilon > 0.0))
    throw std::runtime_error("automatic epsilon: the samples have no spacing (all coincide?); pass --epsilon E");
  Progress progress("fitting", quiet);
  return cover_point_set(points, params, [&](std::size_t d, std::size_t t) { progress.update(d, t); });
}

}  // namespace ps::app
