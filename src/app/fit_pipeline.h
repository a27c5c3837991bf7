// The steps `fit` and `render` share: read samples (meshes sampled), estimate missing normals, cover.
#pragma once

#include "geom/normal_estimation.h"
#include "geom/surface_scale.h"
#include "io/point_source.h"
#include "splat/cover.h"

#include <optional>
#include <string>

namespace ps::app {

struct LoadedSamples {
  PointSet points;
  ReadStats read;
  NormalEstimationStats normals;
  bool colors_ignored = false;  ///< every colour was (0,0,0): treated as absent
  std::size_t duplicates = 0;   ///< samples dropped for repeating an earlier one's position
  Bounds bounds;                ///< of the samples (what renders frame and splat files record)
};

/// Reads every sample of `path` (progress on a terminal unless quiet), then estimates the normals that
/// are missing (k neighbours; 0 = default). All-black colours count as none. Throws InputError, or
/// runtime_error when nothing is usable.
LoadedSamples load_samples(const std::string& path, const MeshSampling& sampling, int k, bool quiet);

/// Covers the samples within `epsilon` with creases at `crease_angle_deg`; none: geom/surface_scale.h's
/// auto_epsilon and auto_crease_angle, from the samples' noise, spacing and neighbouring normals (`measured`
/// when the caller has it, else measured here once, only when one is missing). The values used are written
/// back into params. Throws runtime_error when the automatic tolerance comes out 0 (all samples coincide).
Cover fit_samples(const PointSet& points, CoverParams& params, std::optional<double> epsilon, bool quiet,
                  std::optional<double> crease_angle_deg = std::nullopt, const SurfaceScale* measured = nullptr);

}  // namespace ps::app
