// The speed/accuracy sweep behind `phongsplat tradeoff` (issue 11): fit the same samples at several
// tolerances, render every shading mode from the same views, and measure each picture against a
// reference (shading_metrics.h). GL-bound: needs a current context.
#pragma once

#include "app/render_options.h"
#include "app/shading_metrics.h"
#include "splat/cover.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ps::app {

struct TradeoffOptions {
  std::vector<render::ShadingMode> modes = {render::ShadingMode::flat, render::ShadingMode::gouraud,
                                            render::ShadingMode::phong};
  std::vector<double> epsilons = {0.001, 0.002, 0.004, 0.008, 0.016};  ///< fractions of the bbox diagonal
  /// Settings relative to the data-driven tolerance (auto_epsilon of the samples): 1 = auto, 0.25 = auto/4.
  std::vector<double> auto_factors;
  /// Another input whose mesh (or finest fit) is the reference, e.g. the same surface sampled without
  /// noise; empty: INPUT itself.
  std::string reference_input;
  bool mesh_reference = true;  ///< a mesh input is its own reference; otherwise (or false) the finest fit
  double reference_factor = 0.25;  ///< the finest fit's epsilon: this times the smallest of `epsilons`
  int views = 4;                   ///< around the model from options.azimuth, 360 / views apart
  int inset = 2;                   ///< shading compared this many pixels inside both silhouettes
  int repeat = 3;                  ///< frames timed per measurement (the median is kept)
  std::optional<double> crease_angle_deg;  ///< of the sweep's fits; none: auto, as for `fit` (the reference's too)
  RenderOptions render;            ///< size, base view, up axis, lighting, sampling of meshes
  bool quiet = false;
};

/// One picture: a mode at an epsilon from one view, against the reference.
struct TradeoffRow {
  render::ShadingMode mode = render::ShadingMode::phong;
  double epsilon = 0.0, epsilon_relative = 0.0;
  std::size_t splats = 0, clipped_splats = 0, bytes = 0;  ///< bytes: 32 per splat as a store holds them
  int view = 0;
  double sse_px = 0.0;              ///< stores: the setting (0 for fits)
  std::uint64_t budget_splats = 0;  ///< stores: the splat budget (0 for fits and for no budget)
  ShadingErrors errors;
  double ms_frame = 0.0;  ///< median wall time of `repeat` frames (glFinish on both sides)
};

struct TradeoffResult {
  std::string reference;  ///< "mesh" or "finest fit (epsilon E)"
  double diagonal = 0.0;
  double auto_epsilon = 0.0, noise = 0.0, spacing = 0.0;  ///< the samples' surface scale (surface_scale.h)
  double neighbor_angle_deg = 0.0;  ///< likewise: median angle between neighbouring normals
  double crease_angle_deg = 0.0;    ///< the sweep fits' crease angle (given, or auto from the above)
  std::size_t samples = 0;
  std::vector<TradeoffRow> rows;
  std::size_t settings = 0;  ///< epsilons (fits) or (sse, budget) pairs (stores), each drawn in every mode
  /// View 0: the reference image and, per (setting, mode) in row order, the image and its heat map.
  render::Image reference_image;
  std::vector<render::Image> images, heat_maps;
};

/// Runs the sweep. `progress` gets a line per finished fit and mode (may be empty).
TradeoffResult run_tradeoff(const std::string& input, const TradeoffOptions& options,
                            const std::function<void(const std::string&)>& progress);

/// The same for a store (`phongsplat build`): every mode at every --sse and splat budget (0 = none),
/// each picture the deterministic runtime's converged frame, timed over `repeat` frames once converged;
/// the reference is the converged frame at `reference_sse` with no budget, in Phong mode, or with
/// options.reference_input that file (a mesh: drawn as such unless !mesh_reference; a point set: fitted
/// at reference_factor times the store's epsilon), which must overlap the store's bounds (InputError).
TradeoffResult run_store_tradeoff(const std::string& store, const TradeoffOptions& options,
                                  const std::vector<double>& sse, const std::vector<std::uint64_t>& budgets,
                                  double reference_sse, const std::function<void(const std::string&)>& progress);

/// Pieces both sweeps share (tradeoff.cpp, tradeoff_store.cpp).
namespace tradeoff_detail {
/// `options.views` orbit cameras around `bounds`, 360 / views degrees apart from options' azimuth.
std::vector<render::Camera> views_around(const Bounds& bounds, const TradeoffOptions& options);
/// Draws `draw` `repeat` times (at least once), glFinish on both sides; the median wall time in ms.
double timed_median_ms(int repeat, const std::function<void()>& draw);
/// Reads the frame `target` holds, measures it against `reference` into `row`, keeps view 0's picture and
/// heat map, and appends the row.
void record(TradeoffResult& result, TradeoffRow row, const render::RenderTarget& target,
            const RenderedView& reference, int inset);
/// What render_reference drew.
struct ReferencePictures {
  std::vector<RenderedView> views;  ///< one per camera
  bool mesh = false;                ///< the mesh's triangles (else a fit's Phong splats)
  std::size_t primitives = 0;       ///< triangles or splats
  Bounds bounds;                    ///< of the mesh's vertices or the fitted samples
};
/// The reference pictures from `cameras`: `file`'s mesh drawn by the ground-truth renderer (per-pixel
/// Phong shading of its crease-aware corner normals) when `file` is a mesh and options.mesh_reference;
/// else `samples` (`file`'s, loaded here when null) fitted within `epsilon` and drawn with Phong splats.
ReferencePictures render_reference(const std::string& file, const PointSet* samples, double epsilon,
                                   const TradeoffOptions& options, const std::vector<render::Camera>& cameras,
                                   render::RenderTarget& target);
/// `v` with `digits` significant digits ("inf", "nan" where not finite).
std::string number(double v, int digits = 4);
}  // namespace tradeoff_detail

/// The splat count at which a mode's curve first reaches `level` of a metric, interpolated linearly in
/// the metric and logarithmically in splats between the two measured points that bracket it; nothing
/// when the curve never reaches it. `higher_is_better`: PSNR (true) or an angle (false). `points` are
/// (splats, value), any order.
struct Reach {
  double splats = 0.0;
  bool at_coarsest = false;  ///< the fewest-splat point measured reaches it already: an upper bound
};
std::optional<Reach> splats_to_reach(std::vector<std::pair<double, double>> points, double level,
                                     bool higher_is_better);

}  // namespace ps::app
