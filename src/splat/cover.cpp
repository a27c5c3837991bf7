// Covering a point set with Phong splats. Botsch, Spernat, Kobbelt 2004 Sec. 3 start from "an optimized
// set of elliptical surface splats that approximates the input data within a prescribed error tolerance"
// (Wu & Kobbelt 2004). We build that set greedily: region growing from uncovered seeds, each region the
// largest disk (in graph order) whose least-squares plane stays within epsilon of its samples, then the
// Sec. 3 fit (splat_fit.h) and, at sharp features, clip lines (clip_lines.h).
#include "splat/cover.h"

#include "geom/convex_hull.h"

#include "geom/kdtree.h"
#include "geom/morton.h"
#include "geom/neighbor_graph.h"
#include "geom/sym_eigen3.h"
#include "splat/clip_lines.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <stdexcept>
#include <utility>

namespace ps {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The support function max_i d_k . p_i of a planar point set in each of `dirs` (-1e300 where it is
// empty). A large set goes through its convex hull (Andrew's monotone chain): n log n + |dirs| x hull
// instead of |dirs| x n, and `pts` is reordered; a small one (a few dozen samples: most splats' rims) is
// cheaper to scan whole, and its maxima are the hull's (a support is attained at a hull vertex).
template <std::size_t K>
void support_along(std::vector<glm::dvec2>& pts, const std::array<glm::dvec2, K>& dirs, double* out) {
  constexpr std::size_t kScanWhole = 64;
  // Directions as separate x and y arrays, the point loop outside: the inner loop is K independent
  // multiply-adds and maxima, which the compiler vectorizes (the same values as dot(dirs[k], h)).
  double dx[K], dy[K], best[K];
  for (std::size_t k = 0; k < K; ++k) dx[k] = dirs[k].x, dy[k] = dirs[k].y, best[k] = -1e300;
  auto scan = [&](const std::vector<glm::dvec2>& points) {
    for (const glm::dvec2& h : points)
      for (std::size_t k = 0; k < K; ++k) {
        const double v = dx[k] * h.x + dy[k] * h.y;
        best[k] = best[k] < v ? v : best[k];
      }
  };
  if (pts.size() <= kScanWhole) scan(pts);
  else scan(convex_hull_2d(pts));
  std::copy(best, best + K, out);
}

class CoverBuilder {
 public:
  CoverBuilder(const PointSet& points, const CoverParams& params, const CoverContext& context, const CoverIndex& index)
      : pts_(points), params_(params), context_(context), index_(index), graph_(index.graph()),
        cos_crease_(std::cos(params.crease_angle_deg * std::numbers::pi / 180.0)),
        covered_(points.size(), 0), stamp_(points.size(), 0), rank_(points.size(), kNone) {
    if (points.has_normals()) unit_ = feature_normals();
    else unit_.assign(points.size(), glm::dvec3(0.0));
    set_bounds_ = bounds_of(points.positions);
    // Where the context's crease witnesses come from: its sparse sample when given, else the context.
    if (context.witness_positions && context.witness_tree && context.witness_normals &&
        context.witness_normals->size() == context.witness_positions->size()) {
      wpos_ = context.witness_positions, wtree_ = context.witness_tree, wnormals_ = context.witness_normals;
    } else if (context.normals && context.tree && context.positions &&
               context.normals->size() == context.positions->size()) {
      wpos_ = context.positions, wtree_ = context.tree, wnormals_ = context.normals, wlists_ = context.lists;
      wlist_k_ = context.lists ? std::size_t(std::max(context.list_k, 0)) : 0;
    }
    context_witnesses_ = points.has_normals() && params.crease_angle_deg < 180.0 && wtree_;
    // A sample can witness another side of a crease only if its normal agrees with at least a quarter of
    // its neighbours (a sample at a cube corner agrees with about a third): in noisy scans the odd normal
    // out is noise, not a sharp feature.
    witness_.assign(points.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (unit_[i] == glm::dvec3(0.0)) continue;
      int agree = 0;
      for (const std::uint32_t j : graph_.row(i)) agree += j != i && compatible(std::uint32_t(i), j);
      witness_[i] = 4 * agree >= graph_.k;
    }
  }

  Cover run(const std::function<void(std::size_t, std::size_t)>& progress) {
    Cover out;
    const std::size_t n = pts_.size();
    std::size_t done = 0, reported = 0, cluster_total = 0;
    for (const std::uint32_t seed : morton_order(pts_.positions)) {
      if (covered_[seed]) continue;
      // A splat holds two clip lines: where its footprint meets more creases (a corner, a whole face),
      // the cluster shrinks until two suffice.
      std::size_t m = grow(seed);
      Splat s;
      while (!fit_cluster(m, s) && m > 1) m = std::max<std::size_t>(1, m * 3 / 4);
      // Only for the fit that stays (found_ still holds its neighbourhood): a cluster that needed fewer
      // samples to fit two crease lines would waste the search.
      const int boundary_clips = add_boundary_clips(s, last_margin_);
      cluster_total += m;
      done += mark_covered(s);
      if (!covered_[seed]) {  // cannot happen for a sound fit; a cover must never leave its seed behind
        s = single_sample_splat(seed);
        covered_[seed] = 1;
        ++done;
      } else {
        out.stats.boundary_clip_lines += std::size_t(boundary_clips);
      }
      if (m == 1) ++out.stats.single_sample_splats;
      out.splats.push_back(s);
      if (params_.max_splats && out.splats.size() >= params_.max_splats && done < n) {
        out.stats.stopped = true;  // the caller discards covers this large: the rest would be wasted
        break;
      }
      if (progress && done - reported >= 65536) {
        progress(done, n);
        reported = done;
      }
    }
    out.stats.samples = n;
    out.stats.splats = out.splats.size();
    out.stats.mean_cluster_size = out.splats.empty() ? 0.0 : double(cluster_total) / double(out.splats.size());
    for (const Splat& s : out.splats) {
      out.stats.clip_lines += std::size_t(s.clip_count());
      out.stats.clipped_splats += s.clip_count() > 0;
    }
    if (progress) progress(n, n);
    return out;
  }

 private:
  // The normals that decide where the sharp features are: each sample's normal averaged (sign-aligned)
  // with those of its graph neighbours that lie within the crease angle of it. One-sided, like a
  // bilateral filter: noise between neighbours averages out, while a sample next to a crease averages
  // only its own side, so the crease stays sharp. (The normal field itself is fitted to the raw normals.)
  std::vector<glm::dvec3> feature_normals() const {
    const std::size_t n = pts_.size();
    std::vector<glm::dvec3> raw(n, glm::dvec3(0.0)), out(n, glm::dvec3(0.0));
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 m(pts_.normals[i]);
      const double l = glm::length(m);
      if (l > 0.0 && std::isfinite(l)) raw[i] = m / l;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        if (raw[i] == glm::dvec3(0.0)) continue;
        glm::dvec3 sum = raw[i];
        for (const std::uint32_t j : graph_.row(i)) {
          const double c = glm::dot(raw[i], raw[j]);
          if (j != i && std::abs(c) >= cos_crease_) sum += c >= 0.0 ? raw[j] : -raw[j];
        }
        out[i] = glm::normalize(sum);
      }
    });
    return out;
  }

  bool compatible(std::uint32_t i, std::uint32_t j) const {
    const glm::dvec3 &a = unit_[i], &b = unit_[j];
    if (a == glm::dvec3(0.0) || b == glm::dvec3(0.0)) return true;
    return std::abs(glm::dot(a, b)) >= cos_crease_;
  }

  // Visits samples from `seed` over crease-free graph edges, nearest to the seed first, and returns the
  // length of the longest visited prefix that passes prefix_ok(). visit_ holds the visit order.
  std::size_t grow(std::uint32_t seed) {
    ++cur_;
    visit_.clear();
    sums_.clear();
    const glm::dvec3 s = pts_.positions[seed];
    // A min-heap on (squared distance, index), kept between calls (std::priority_queue's operations on
    // a vector that keeps its capacity).
    constexpr std::greater<HeapItem> later;
    heap_.clear();
    heap_.push_back({0.0, seed});
    stamp_[seed] = cur_;
    std::size_t accepted = 1, next_check = 4;
    bool failed = false;
    while (!heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end(), later);
      const auto [d2, i] = heap_.back();
      heap_.pop_back();
      if (params_.max_radius > 0.0 && d2 > params_.max_radius * params_.max_radius) break;
      rank_[i] = std::uint32_t(visit_.size());
      visit_.push_back(i);
      push_sums(i);
      for (const std::uint32_t j : graph_.row(i)) {
        if (j == i) continue;
        if (!compatible(i, j) || stamp_[j] == cur_) continue;
        stamp_[j] = cur_;
        rank_[j] = kNone;
        const glm::dvec3 d = pts_.positions[j] - s;
        heap_.push_back({glm::dot(d, d), j});
        std::push_heap(heap_.begin(), heap_.end(), later);
      }
      if (visit_.size() >= next_check) {
        if (!prefix_ok(visit_.size())) {
          failed = true;
          break;
        }
        accepted = visit_.size();
        next_check = accepted + std::max<std::size_t>(2, accepted / 4);
      }
    }
    if (!failed && visit_.size() > accepted) {
      if (prefix_ok(visit_.size())) return visit_.size();
      failed = true;
    }
    if (!failed) return accepted;
    std::size_t lo = accepted, hi = visit_.size();  // prefix_ok(lo) holds, prefix_ok(hi) does not
    while (hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      (prefix_ok(mid) ? lo : hi) = mid;
    }
    return lo;
  }

  // Running sums over visit_ (positions relative to the seed, their outer products, the normals with signs
  // aligned to the seed's): any prefix's mean, scatter and facing normal in O(1) instead of two passes
  // over it for every checkpoint and bisection step.
  struct PrefixSums {
    glm::dvec3 position{0.0}, normal{0.0};
    glm::dmat3 outer{0.0};
  };
  void push_sums(std::uint32_t i) {
    PrefixSums next = sums_.empty() ? PrefixSums{} : sums_.back();
    const glm::dvec3 d = pts_.positions[i] - pts_.positions[visit_[0]];
    next.position += d;
    next.outer += glm::outerProduct(d, d);
    const glm::dvec3& n = unit_[i];
    next.normal += glm::dot(n, unit_[visit_[0]]) >= 0.0 ? n : -n;
    sums_.push_back(next);
  }

  // The plane and balance tests of a candidate cluster visit_[0..m).
  bool prefix_ok(std::size_t m) const {
    if (m <= 2) return true;  // the splat plane contains both points; the normals choose its roll
    const glm::dvec3 s = pts_.positions[visit_[0]];
    const PrefixSums& sum = sums_[m - 1];
    const glm::dvec3 mean = sum.position / double(m);
    // The scatter about the mean: sum of d d^T minus m mean mean^T (relative to the seed, so the
    // cancellation is over the cluster's own extent).
    const glm::dmat3 cov = sum.outer - double(m) * glm::outerProduct(mean, mean);
    const SymEigen3 e = sym_eigen3_closed_form(cov);
    if (e.values[1] <= 1e-10 * e.values[0]) return true;  // collinear: the splat plane contains them all
    const glm::dvec3 np = e.vectors[2];
    const double eps = params_.epsilon * (1.0 - 1e-6);
    for (std::size_t r = 0; r < m; ++r) {
      const std::uint32_t i = visit_[r];
      if (std::abs(glm::dot(np, pts_.positions[i] - s - mean)) > eps) return false;
    }
    // The plane must face the way its samples face: their mean normal (signs aligned with the seed's) within
    // the crease angle of the plane's. A strip of samples fits planes of any roll; this keeps the tangent one.
    // The samples' own normals may turn farther (the paper bounds only the distance, Sec. 3; sharp features
    // are the crease edges growth never crosses and the clip lines of witnesses beyond the crease angle). A
    // bound on each sample's normal made smooth curvature act as a crease: on a smoothed bunny the splat
    // count stopped falling at 1,292 as epsilon doubled past 0.008 of the diagonal and gouraud/phong at equal
    // shading was 1.86; with the mean the counts fall to 310 and the ratio is 2.50 (README,
    // docs/results/tradeoff). fandisk's creases are unchanged (856 -> 857 splats at 0.004).
    const glm::dvec3 facing = sum.normal;
    if (glm::length(facing) > 0.0 && std::abs(glm::dot(np, glm::normalize(facing))) < cos_crease_) return false;
    if (m >= 16) {
      const glm::dvec3 off = -mean - glm::dot(-mean, np) * np;  // seed minus centroid, in the plane
      const double radius = glm::length(pts_.positions[visit_[m - 1]] - s);
      if (glm::length(off) > params_.balance * radius) return false;
    }
    return true;
  }

  // Fits visit_[0..m) into `s`; false when it needs more clip lines than a splat holds.
  bool fit_cluster(std::size_t m, Splat& s) {
    pos_.clear();
    nrm_.clear();
    double spacing = 0.0;
    glm::dvec3 color(0.0);
    for (std::size_t r = 0; r < m; ++r) {
      const std::uint32_t i = visit_[r];
      pos_.push_back(pts_.positions[i]);
      if (pts_.has_normals()) nrm_.push_back(pts_.normals[i]);
      if (pts_.has_colors()) color += glm::dvec3(pts_.colors[i]);
      spacing += graph_.kth_distance[i];
    }
    FitOptions fo = params_.fit;
    fo.margin = params_.margin_factor * spacing / double(m);
    fo.min_radius = 0.0;
    s = fit_splat(pos_, nrm_, fo).splat;
    if (pts_.has_colors()) s.color = glm::u8vec3(glm::round(color / double(m)));
    const bool held = add_crease_clips(s, m);
    last_margin_ = fo.margin;
    return held;
  }

  // Where the ellipse reaches over a boundary of the data (the edge of a scan or a hole, a roof's edge
  // once its creases were given up) it would stand for surface that is not there. A free clip slot takes
  // the line that cuts off the largest empty part of the footprint, kept when it removes at least kMinCut
  // of what the ellipse keeps. The line is the support line of the samples under the footprint (the
  // cluster's and every other one mark_covered may count, within a radius of the plane), moved out by
  // the margin, so coverage and the gap-closing overlap are unchanged; and past every sample around it in
  // the slab out to 1.5 radii too (where they reach the rim, the surface goes on and the gap is only
  // between samples: no line).
  int add_boundary_clips(Splat& s, double margin) {
    constexpr int kDirections = 64;  // 5.6 degrees apart: a straight edge is cut within 2.8 degrees
    constexpr double kMinCut = 0.05;
    int added = 0;
    if (s.clip_count() >= 2 || !(s.radius_u() > 0.0) || !(s.radius_v() > 0.0)) return added;
    static const auto dirs = [] {
      std::array<glm::dvec2, kDirections> d;
      for (int k = 0; k < kDirections; ++k)
        d[std::size_t(k)] = {std::cos(2.0 * std::numbers::pi * k / kDirections),
                             std::sin(2.0 * std::numbers::pi * k / kDirections)};
      return d;
    }();
    const glm::dvec3 np = s.plane_normal();
    const double slab = std::max(params_.epsilon, std::max(s.radius_u(), s.radius_v()));
    // inside[k]: how far the samples under the footprint reach along direction k (the line goes a margin
    // beyond); around[k]: the same out to kAround times the larger radius, all round. Only where nothing
    // lies beyond the line out there is the footprint at an edge of the data; on a surface that goes on,
    // samples beyond the rim keep even the parts of an ellipse between its cluster and its rim.
    constexpr double kAround = 1.5;
    auto margin_in_uv = [&](const glm::dvec2& d) {  // the margin, an object-space distance, in (u, v) units
      return margin * glm::length(glm::dvec2(d.x / s.radius_u(), d.y / s.radius_v()));
    };
    // What the ellipse keeps, on a fixed pattern of points spread evenly by area.
    static const std::vector<glm::dvec2> pattern = unit_disc_points(12, 32);
    probe_.clear();
    for (const glm::dvec2& uv : pattern)
      if (s.kept_by_clips(uv.x, uv.y)) probe_.push_back(uv);
    // Most splats have no cut to make: bound `inside` from below with the samples of found_ (a subset of
    // those counted below) and stop when even that leaves every line so near the rim that its cap of the
    // whole disc, acos c - c sqrt(1 - c^2) over pi, is under half of kMinCut of what the ellipse keeps
    // (the other half covers the probe pattern's rounding). Saves the wider search for most splats, same result.
    // Any subset of found_ gives such a bound (a smaller one stops less often, never wrongly), so the hull
    // takes only the samples that could hold a line out where no cap is worth the cut: beyond c0 (the
    // line whose cap is half of kMinCut of the whole disc; the ellipse keeps at most all of it) less the
    // widest margin. Inside that radius a sample is the support of no line the test could stop at.
    static const double c0 = [] {
      double lo = -1.0, hi = 1.0;  // cap(lo) >= kMinCut / 2 > cap(hi); the cap falls as c grows
      for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
        const double c = 0.5 * (lo + hi);
        ((std::acos(c) - c * std::sqrt(1.0 - c * c)) / std::numbers::pi >= 0.5 * kMinCut ? lo : hi) = c;
      }
      return lo;
    }();
    const double rim = c0 - margin / std::min(s.radius_u(), s.radius_v()) - 1e-9;
    const double rim2 = rim > 0.0 ? rim * rim : 0.0;
    const SplatParams frame(s);
    {
      double low[kDirections];
      uv_in_.clear();
      for (const Neighbor& nb : found_) {
        const glm::dvec3& p = pts_.positions[nb.index];
        if (std::abs(glm::dot(np, p - s.center)) > slab) continue;
        const glm::dvec2 uv = frame(p);
        if (glm::dot(uv, uv) > rim2 && frame.covers(uv)) uv_in_.push_back(uv);
      }
      support_along(uv_in_, dirs, low);
      const double kept = double(probe_.size()) / double(pattern.size());
      // The cap falls as its line moves out (c grows), so the line nearest the centre has the largest:
      // one cap to evaluate, not one per direction.
      double nearest = 1.0;
      for (int k = 0; k < kDirections; ++k) nearest = std::min(nearest, low[k] + margin_in_uv(dirs[std::size_t(k)]));
      const double c = std::clamp(nearest, -1.0, 1.0);
      if ((std::acos(c) - c * std::sqrt(1.0 - c * c)) / std::numbers::pi < 0.5 * kMinCut * kept) return added;
    }
    double inside[kDirections], around[kDirections];
    // (and at least twice the 8th-neighbour distance, 4 margins: a splat of a few samples is no wider)
    const double reach = std::max(kAround * std::max(s.radius_u(), s.radius_v()), 4.0 * margin);
    uv_in_.clear();
    uv_around_.clear();
    // The samples in the slab around the plane out to `reach`: all count for `around`, the set's own ones
    // under the footprint for `inside`; the context's (surface beyond the set) only for `around`.
    const glm::dvec2 radii(s.radius_u(), s.radius_v());
    // A set that borrows the context's tree (a store chunk's leaf) gets both from one search of it: the
    // context holds the set's samples, which are its range `first`.
    const bool one_search = context_.tree && index_.borrows(context_.tree);
    auto gather = [&](bool own) {
      const double r = std::sqrt(reach * reach + slab * slab);  // support lines: any order
      if (own && !one_search) index_.radius(s.center, r, near_);
      else context_.tree->radius(s.center, r, near_, false);
      const std::vector<glm::dvec3>& positions = own && !one_search ? pts_.positions : *context_.positions;
      const std::size_t first = one_search ? index_.first() : 0;
      for (const Neighbor& nb : near_) {
        const glm::dvec3& p = positions[nb.index];
        if (std::abs(glm::dot(np, p - s.center)) > slab) continue;
        const glm::dvec2 uv = frame(p);
        const glm::dvec2 xy = uv * radii;  // in the plane, object units
        if (glm::dot(xy, xy) > reach * reach) continue;
        uv_around_.push_back(uv);
        const bool in_set = !one_search || (nb.index >= first && nb.index - first < pts_.size());
        if (own && in_set && frame.covers(uv)) uv_in_.push_back(uv);
      }
    };
    // The deepest cut among the directions whose line has nothing beyond it out to `reach` (-1: none).
    auto best_cut_line = [&](std::size_t& best_cut, ClipLine& best_line) {
      int best = -1;
      best_cut = 0;
      for (int k = 0; k < kDirections; ++k) {
        if (inside[k] < -1.0) continue;  // nothing under the footprint (cannot happen for a fitted cluster)
        const glm::dvec2 d = dirs[std::size_t(k)];
        // A margin past everything under the footprint, and past everything around it in the slab (the
        // context's too): where the surface goes on, that is beyond the rim (no line). Where the samples
        // end inside the ellipse, the line stands past them, even when they are the context's beyond the
        // set's own: a splat stands only for surface its builder has seen. Samples it need not cover get
        // a quarter margin (their own splats close the gaps there; with a whole one the 2M terrain's level
        // 1 kept 0.275% of its area beyond error + gap, with a quarter 0.197%, before 0.214%).
        // (A line with anything beyond it used to be dropped instead: a side face's splats in a cell that
        // ends just below a crease poked over it by most of a radius, and a chunk's coarse splats reached
        // far past its halo, where its builder cannot know whether the surface goes on; the neighbour's
        // own splats cover what lies there.)
        const double m = margin_in_uv(d);
        const double c = std::max(inside[k] + m, around[k] + 0.25 * m);
        if (c >= 1.0) continue;
        const ClipLine line{float(-d.x), float(-d.y), float(c)};
        std::size_t cut = 0;
        for (const glm::dvec2& uv : probe_) cut += !line.keeps(uv.x, uv.y);
        if (cut > best_cut) best = k, best_cut = cut, best_line = line;
      }
      return best;
    };
    gather(true);
    support_along(uv_in_, dirs, inside);
    support_along(uv_around_, dirs, around);
    std::size_t best_cut = 0;
    ClipLine best_line;
    // The context's samples only move candidate lines out (more samples: `around` can only grow, each line
    // cuts less), so where the set's own leave no line that cuts enough, none is added and the (wide)
    // context search is skipped:
    // 80% of these splats on the generated city and terrain, the same clip lines. (With one search,
    // `around` holds the context's already: the same lines.)
    if (best_cut_line(best_cut, best_line) < 0 || double(best_cut) < kMinCut * double(probe_.size())) return added;
    if (context_.tree && !one_search) {
      gather(false);
      support_along(uv_around_, dirs, around);
    }
    while (s.clip_count() < 2 && !probe_.empty()) {
      const int best = best_cut_line(best_cut, best_line);
      if (best < 0 || double(best_cut) < kMinCut * double(probe_.size())) return added;
      add_clip_line(s, best_line);
      ++added;
      std::erase_if(probe_, [&](const glm::dvec2& uv) { return !best_line.keeps(uv.x, uv.y); });
      inside[best] = -1e300;
    }
    return added;
  }

  // Samples of other sides of a sharp feature under the splat's footprint (inside the ellipse, normal
  // beyond the crease angle from the plane's) are grouped by side; each group gives a plane (centroid,
  // principal normal axis) and so a clip line. The set's own samples witness, and where the footprint
  // reaches past the set's bounding box, the context's beyond it (CoverContext::normals). Returns false
  // when more lines cut the ellipse than the splat can hold.
  bool add_crease_clips(Splat& s, std::size_t m) {
    const glm::dvec3 np = s.plane_normal();
    // Unsorted (mark_covered and the boundary clips' bound do not care); only the few witnesses below
    // are put in nearest-first order, which the grouping depends on.
    // A set that borrows the context's tree has the context's hits from the same search (the witnesses'
    // below, when they come from the context itself).
    const bool one_search = context_witnesses_ && wtree_ == context_.tree && index_.borrows(context_.tree);
    index_.radius(s.center, std::max(s.radius_u(), s.radius_v()), found_, one_search ? &near_ : nullptr);
    if (!pts_.has_normals()) return true;
    const SplatParams frame(s);
    witnesses_.clear();
    for (const Neighbor& nb : found_) {
      const std::uint32_t j = nb.index;
      if (stamp_[j] == cur_ && rank_[j] != kNone && rank_[j] < m) continue;  // in the cluster
      if (!witness_[j] || std::abs(glm::dot(unit_[j], np)) >= cos_crease_) continue;
      const glm::dvec2 uv = frame(pts_.positions[j]);
      if (glm::dot(uv, uv) <= 1.0) witnesses_.push_back(nb);
    }
    auto nearest_first = [](const Neighbor& a, const Neighbor& b) {
      return a.distance_sq < b.distance_sq || (a.distance_sq == b.distance_sq && a.index < b.index);
    };
    std::sort(witnesses_.begin(), witnesses_.end(), nearest_first);
    sides_.clear();
    for (const Neighbor& nb : witnesses_) sides_.push_back({pts_.positions[nb.index], unit_[nb.index]});
    // Then the context's, after the set's own (so that where it has none, the lines are what they were).
    const double reach = std::max(s.radius_u(), s.radius_v());
    const glm::dvec3 r(reach);
    if (context_witnesses_ && !(set_bounds_.contains(s.center - r) && set_bounds_.contains(s.center + r))) {
      if (!one_search) wtree_->radius(s.center, reach, near_, false);
      witnesses_.clear();
      for (const Neighbor& nb : near_) {
        const glm::dvec3& p = (*wpos_)[nb.index];
        if (set_bounds_.contains(p)) continue;  // the set's own, or what its representatives stand for
        const glm::dvec3 n = context_unit(nb.index);
        if (n == glm::dvec3(0.0) || std::abs(glm::dot(n, np)) >= cos_crease_) continue;
        const glm::dvec2 uv = frame(p);
        if (glm::dot(uv, uv) <= 1.0) witnesses_.push_back(nb);
      }
      // At most kContextWitnesses of them, spread evenly over those found (so that each side under the
      // footprint keeps its share), then those that are witnesses by the set's rule, nearest first: plenty for
      // the planes of the sides (a coarse splat's footprint holds thousands of the context's samples;
      // judging and grouping them all cost 13% of a city build).
      constexpr std::size_t kContextWitnesses = 64;
      const std::size_t found = witnesses_.size();
      if (found > kContextWitnesses) {
        for (std::size_t t = 0; t < kContextWitnesses; ++t) witnesses_[t] = witnesses_[t * found / kContextWitnesses];
        witnesses_.resize(kContextWitnesses);
      }
      std::sort(witnesses_.begin(), witnesses_.end(), nearest_first);
      for (const Neighbor& nb : witnesses_) {
        const ContextWitness& w = context_witness(nb.index);
        if (w.agrees && std::abs(glm::dot(w.normal, np)) < cos_crease_) sides_.push_back({(*wpos_)[nb.index], w.normal});
      }
    }
    bool all_held = true;
    std::size_t left = sides_.size();
    while (left > 0) {
      // One side = similar normal (up to sign) and near the same plane: opposite faces of a thin part
      // share the normal axis but not the plane.
      const glm::dvec3 axis = sides_[0].normal, origin = sides_[0].position;
      const double slab = params_.epsilon + 0.1 * std::max(s.radius_u(), s.radius_v());
      glm::dvec3 centroid(0.0);
      glm::dmat3 ncov(0.0);
      std::size_t count = 0;
      // The side's members leave sides_ in their order (a stable partition without its buffer).
      std::size_t kept = 0;
      for (std::size_t w = 0; w < left; ++w) {
        const Witness& x = sides_[w];
        // The first is always of its own side, so that every pass takes one at least: at a crease angle
        // of 0, |n . n| rounds below cos 0 = 1 and the loop never ended.
        if (w > 0 && (std::abs(glm::dot(x.normal, axis)) < cos_crease_ ||
                      std::abs(glm::dot(axis, x.position - origin)) > slab)) {
          sides_[kept++] = x;
          continue;
        }
        centroid += x.position - s.center;
        ncov += glm::outerProduct(x.normal, x.normal);
        ++count;
      }
      left = kept;
      const glm::dvec3 plane_point = s.center + centroid / double(count);
      const glm::dvec3 plane_normal = sym_eigen3(ncov).vectors[0];
      if (auto line = crease_clip_line(s, plane_point, plane_normal, pos_)) all_held &= add_clip_line(s, *line);
    }
    return all_held;
  }

  // Witness candidate i's unit normal (of the context or its sparse sample), (0, 0, 0) where unknown.
  glm::dvec3 context_unit(std::uint32_t i) const { return unpack_normal((*wnormals_)[i]); }

  // A context sample as a witness, as the set's own are judged: its feature normal (its normal averaged
  // with its neighbours' that lie within the crease angle, as feature_normals() makes the set's; raw
  // normals witnessed noise: 10% more clip-lined leaf splats on a noisy sphere) and whether that agrees
  // with at least a quarter of its neighbours (witness_). Neighbours: the first params.neighbors others
  // of its row in context.lists where known, else its nearest ones. Computed once a sample, kept.
  struct ContextWitness {
    glm::dvec3 normal{0.0};
    bool agrees = false;
  };
  const ContextWitness& context_witness(std::uint32_t i) {
    const auto known = context_witness_.find(i);
    if (known != context_witness_.end()) return known->second;
    const std::size_t k = std::size_t(std::max(params_.neighbors, 1));
    neighbours_.clear();
    const bool has_row = wlist_k_ > 0 && wlists_->size() >= (std::size_t(i) + 1) * wlist_k_ &&
                         (*wlists_)[std::size_t(i) * wlist_k_] != kNone;
    if (has_row) {
      const std::uint32_t* row = &(*wlists_)[std::size_t(i) * wlist_k_];
      for (std::size_t t = 0; t < wlist_k_ && neighbours_.size() < k; ++t)
        if (row[t] != i && row[t] != kNone) neighbours_.push_back(row[t]);
    } else {
      wtree_->knn((*wpos_)[i], k + 1, knn_);  // itself among them
      for (const Neighbor& nb : knn_)
        if (nb.index != i && neighbours_.size() < k) neighbours_.push_back(nb.index);
    }
    ContextWitness w;
    const glm::dvec3 raw = context_unit(i);
    if (raw != glm::dvec3(0.0) && !neighbours_.empty()) {
      glm::dvec3 sum = raw;
      for (const std::uint32_t j : neighbours_) {
        const glm::dvec3 rj = context_unit(j);
        const double c = glm::dot(raw, rj);
        if (rj != glm::dvec3(0.0) && std::abs(c) >= cos_crease_) sum += c >= 0.0 ? rj : -rj;
      }
      w.normal = glm::normalize(sum);
      int agree = 0;
      for (const std::uint32_t j : neighbours_) {
        const glm::dvec3 rj = context_unit(j);
        agree += rj == glm::dvec3(0.0) || std::abs(glm::dot(w.normal, rj)) >= cos_crease_;
      }
      w.agrees = 4 * agree >= int(neighbours_.size());
    }
    return context_witness_.emplace(i, w).first->second;
  }

  // Marks every sample within the splat's reach that it covers within epsilon. Returns how many were new.
  std::size_t mark_covered(const Splat& s) {
    std::size_t added = 0;
    const glm::dvec3 np = s.plane_normal();
    const SplatParams frame(s);
    auto take = [&](std::uint32_t i) {
      if (covered_[i]) return;
      const glm::dvec3& p = pts_.positions[i];
      if (std::abs(glm::dot(np, p - s.center)) <= params_.epsilon && frame.covers(frame(p))) {
        covered_[i] = 1;
        ++added;
      }
    };
    for (const Neighbor& nb : found_) take(nb.index);
    return added;
  }

  Splat single_sample_splat(std::uint32_t i) const {
    FitOptions fo = params_.fit;
    fo.margin = std::max(params_.margin_factor * double(graph_.kth_distance[i]), 1e-9);
    const glm::vec3 nrm[1] = {pts_.has_normals() ? pts_.normals[i] : glm::vec3(0.0f)};
    Splat s = fit_splat({&pts_.positions[i], 1}, {nrm, pts_.has_normals() ? 1u : 0u}, fo).splat;
    if (pts_.has_colors()) s.color = pts_.colors[i];
    return s;
  }

  const PointSet& pts_;
  const CoverParams& params_;
  CoverContext context_;
  const CoverIndex& index_;
  const NeighborGraph& graph_;
  double cos_crease_;
  std::vector<glm::dvec3> unit_;
  std::vector<std::uint8_t> covered_, witness_;
  Bounds set_bounds_;               // of the set's positions
  bool context_witnesses_ = false;  // the context lends crease witnesses (normals given)
  const std::vector<glm::dvec3>* wpos_ = nullptr;  // where they are looked up: the context or its sparse sample
  const KdTree* wtree_ = nullptr;
  const std::vector<std::uint32_t>* wnormals_ = nullptr;
  const std::vector<std::uint32_t>* wlists_ = nullptr;  // the context's lists (not the sparse sample's)
  std::size_t wlist_k_ = 0;
  struct Witness {
    glm::dvec3 position, normal;  // the normal unit
  };
  std::vector<Witness> sides_;      // add_crease_clips' witnesses, the set's then the context's
  std::unordered_map<std::uint32_t, ContextWitness> context_witness_;  // context_witness's, kept
  std::vector<Neighbor> knn_;
  std::vector<std::uint32_t> neighbours_;
  std::vector<std::uint32_t> stamp_, rank_;
  std::uint32_t cur_ = 0;
  using HeapItem = std::pair<double, std::uint32_t>;
  std::vector<HeapItem> heap_;  // grow()'s frontier
  std::vector<std::uint32_t> visit_;
  std::vector<Neighbor> found_, near_, witnesses_;
  std::vector<PrefixSums> sums_;  // sums_[r]: over visit_[0..r]
  std::vector<glm::dvec3> pos_;
  std::vector<glm::vec3> nrm_;
  std::vector<glm::dvec2> probe_, uv_in_, uv_around_;
  double last_margin_ = 0.0;      // the gap-closing margin of the latest fit_cluster
};

}  // namespace

CoverIndex::CoverIndex(const std::vector<glm::dvec3>& positions, int neighbors)
    : positions_(&positions), own_(std::in_place, positions), tree_(&*own_),
      graph_(build_neighbor_graph(positions, *own_, neighbors)) {}

CoverIndex::CoverIndex(const std::vector<glm::dvec3>& positions, int neighbors, const CoverContext& context,
                       std::size_t first)
    : positions_(&positions), tree_(context.tree), first_(first) {
  const std::size_t n = positions.size(), k = std::size_t(neighbors);
  if (!context.tree || !context.positions || first + n > context.positions->size())
    throw std::invalid_argument("CoverIndex: the range lies outside the context");
  const std::vector<glm::dvec3>& all = *context.positions;
  const std::size_t list_k = context.lists && !context.lists->empty() ? std::size_t(context.list_k) : 0;
  graph_.k = neighbors;
  graph_.neighbors.resize(n * k);
  graph_.kth_distance.assign(n, 0.0f);
  const std::size_t wanted = std::min(k, n > 0 ? n - 1 : 0);  // others in the range
  // Candidates nearest first; the range's members among them, nearest first, are its nearest in the
  // range as long as `wanted` of them turn up (anything nearer in the range would be a candidate). First
  // the lists, then one wider search of the context's tree; the few samples still short (at a thin part
  // of the range, whose nearest others mostly lie outside it) search a tree of the range's own.
  auto fill = [&](std::size_t i, std::uint32_t offset, auto&& candidates) {
    std::uint32_t* row = &graph_.neighbors[i * k];
    std::size_t taken = 0;
    double last = 0.0;
    candidates([&](std::uint32_t j, double d2) {
      if (j < offset || j >= offset + n || j == offset + i || taken == wanted) return;
      row[taken++] = std::uint32_t(j - offset);
      last = d2;
    });
    for (std::size_t w = taken; w < k; ++w) row[w] = std::uint32_t(i);
    graph_.kth_distance[i] = float(std::sqrt(last));
    return taken == wanted;
  };
  std::vector<std::uint8_t> short_(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Neighbor> found;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const glm::dvec3& p = positions[i];
      const std::uint32_t* list = list_k ? &(*context.lists)[(first + i) * list_k] : nullptr;
      if (list && list[0] != 0xffffffffu && fill(i, std::uint32_t(first), [&](auto&& take) {
            for (std::size_t j = 0; j < list_k; ++j) {
              const glm::dvec3 d = all[list[j]] - p;
              take(list[j], glm::dot(d, d));
            }
          }))
        continue;
      tree_->knn(p, std::max<std::size_t>(k + 1, 4 * list_k), found);
      short_[i] = !fill(i, std::uint32_t(first), [&](auto&& take) {
        for (const Neighbor& nb : found) take(nb.index, nb.distance_sq);
      });
    }
  });
  if (std::find(short_.begin(), short_.end(), 1) == short_.end()) return;
  const KdTree own(positions);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Neighbor> found;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (!short_[i]) continue;
      own.knn(positions[i], k + 1, found);
      fill(i, 0, [&](auto&& take) {
        for (const Neighbor& nb : found) take(nb.index, nb.distance_sq);
      });
    }
  });
}

// The octahedral map's fold of the lower half over the diagonals (its own inverse).
static glm::dvec2 octahedral_fold(double x, double y) {
  return {(1.0 - std::abs(y)) * (x >= 0.0 ? 1.0 : -1.0), (1.0 - std::abs(x)) * (y >= 0.0 ? 1.0 : -1.0)};
}

std::uint32_t pack_normal(const glm::vec3& n) {
  const double l1 = std::abs(double(n.x)) + std::abs(double(n.y)) + std::abs(double(n.z));
  if (!(l1 > 0.0) || !std::isfinite(l1)) return kUnknownNormal;
  glm::dvec2 xy(n.x / l1, n.y / l1);
  if (n.z < 0.0f) xy = octahedral_fold(xy.x, xy.y);
  auto q = [](double v) { return std::uint32_t(std::lround((std::clamp(v, -1.0, 1.0) * 0.5 + 0.5) * 65534.0)); };
  return q(xy.x) | q(xy.y) << 16;  // at most 65534 << 16 | 65534: never kUnknownNormal
}

glm::dvec3 unpack_normal(std::uint32_t packed) {
  if (packed == kUnknownNormal) return glm::dvec3(0.0);
  const double x = double(packed & 0xffffu) / 65534.0 * 2.0 - 1.0, y = double(packed >> 16) / 65534.0 * 2.0 - 1.0;
  glm::dvec3 v(x, y, 1.0 - std::abs(x) - std::abs(y));
  if (v.z < 0.0) {
    const glm::dvec2 f = octahedral_fold(x, y);
    v.x = f.x, v.y = f.y;
  }
  return glm::normalize(v);
}

void CoverIndex::radius(const glm::dvec3& query, double radius, std::vector<Neighbor>& out,
                        std::vector<Neighbor>* all) const {
  tree_->radius(query, radius, out, false);
  if (own_) return;
  if (all) *all = out;
  const std::size_t n = positions_->size();
  std::size_t w = 0;
  for (const Neighbor& nb : out)
    if (nb.index >= first_ && nb.index - first_ < n) out[w++] = {std::uint32_t(nb.index - first_), nb.distance_sq};
  out.resize(w);
}

Cover cover_point_set(const PointSet& points, const CoverParams& params,
                      const std::function<void(std::size_t, std::size_t)>& progress, const CoverContext& context,
                      const CoverIndex* index) {
  if (points.empty()) return {};
  std::optional<CoverIndex> own;
  if (!index) index = &own.emplace(points.positions, params.neighbors);
  if (index->positions() != &points.positions || index->graph().k != params.neighbors)
    throw std::invalid_argument("cover_point_set: the index was built for other points or another neighbour count");
  CoverBuilder builder(points, params, context, *index);
  return builder.run(progress);
}

}  // namespace ps
