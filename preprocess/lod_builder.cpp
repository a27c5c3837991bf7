// Level-of-detail refitting: leaves are covered by Phong splats exactly as `phongsplat fit` does
// (Botsch et al. 2004 Sec. 3 per cluster, cover_point_set for the set); a coarser node is covered over
// one representative sample per cell of its own spacing with a tolerance four times its children's, so
// every level is a complete surface approximation at its resolution with about a quarter of the splats
// on curved surfaces. Where sharp features bound the splats (flat faces between creases) the count does
// not fall with the tolerance: such a node is refitted coarser until it earns its place (LodParams).
#include "preprocess/lod_builder.h"

#include "preprocess/refit_schedule.h"

#include "geom/kdtree.h"
#include "splat/splat.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace ps {
namespace {

// Grows a splat's radii by factors ku, kv >= 1 about its centre, keeping its normal field and clip lines
// where they were in object space (u and v shrink by the factors, so alpha, beta and the clip lines'
// a, b grow by them).
void grow_radii(Splat& s, double ku, double kv) {
  s.axis_u = glm::vec3(glm::dvec3(s.axis_u) * ku);
  s.axis_v = glm::vec3(glm::dvec3(s.axis_v) * kv);
  s.alpha = float(s.alpha * ku);
  s.beta = float(s.beta * kv);
  for (ClipLine& l : s.clip)
    if (l.active()) l.a = float(l.a * ku), l.b = float(l.b * kv);
}

// The compact encoding rounds radii to nearest (relative 2^-12), moves the centre by up to
// extent / 131070 per axis and turns the frame by up to 1.7e-4 rad (compact_splat.h): a sample on the
// rim of the fitted ellipse could fall just outside the decoded one. Growing the radii by more than those
// errors before encoding keeps every covered sample covered.
void reserve_for_quantization(Splat& s, double node_extent) {
  const double ru = s.radius_u(), rv = s.radius_v();
  if (!(ru > 0.0) || !(rv > 0.0)) return;
  const double shift = std::sqrt(3.0) * node_extent / 131070.0 + 2e-4 * std::max(ru, rv);
  grow_radii(s, 1.0 + 1e-3 + shift / ru, 1.0 + 1e-3 + shift / rv);
  // Clip line ends may also move inwards by up to 1e-4 (u, v) units: move the lines out by more.
  for (ClipLine& l : s.clip)
    if (l.active()) l.c = float(l.c + 3e-4 * std::hypot(double(l.a), double(l.b)));
}

constexpr std::size_t kNoRange = std::numeric_limits<std::size_t>::max();
constexpr std::size_t kBorrowMin = 512;  // leaves of fewer samples build their own k-d tree and graph

struct Builder {
  const StoreCube& cube;
  const LodParams& params;
  const Terminals* terminals;
  CoverContext context;
  std::vector<NodeOutput> out;
  bool speculate = false;  // build_subtree's speculative_refits, for the subtree's root alone (below it,
                           // siblings refit beside each other and the extra fits would take their cores)

  bool has_terminal_below(const NodeKey& k) const {
    if (!terminals) return false;
    for (const auto& [t, reps] : *terminals)
      if (t.level > k.level && t.ancestor(k.level) == k) return true;
    return false;
  }

  // Fits with 90% of the tolerance: the rest is reserved for the store's quantization (compact_splat.h:
  // centre <= extent / 131070, plane normal <= 6.5e-5 rad, which the radius cap of 1000 tolerances keeps
  // below 7% of it), and grows the radii past the encoding's rounding, so decoded splats still cover
  // their samples within `epsilon`.
  // `max_splats` (0: none): a cover that reaches it stops there (its NodeOutput then holds max_splats
  // splats and is only good for comparing counts).
  NodeOutput fit(const NodeKey& key, const PointSet& samples, double epsilon, double spacing, bool inner,
                 bool creases = true, const CoverIndex* index = nullptr, std::size_t max_splats = 0) {
    NodeOutput node;
    node.key = key;
    CoverParams cp = params.cover;
    cp.max_splats = max_splats;
    if (!creases) cp.crease_angle_deg = 180.0;  // |cos| >= -1 always: no crease edges, no clip lines
    cp.epsilon = 0.9 * epsilon;
    cp.max_radius = cp.max_radius > 0.0 ? std::min(cp.max_radius, 1000.0 * epsilon) : 1000.0 * epsilon;
    // Leaves look for crease witnesses among the context's samples themselves, the nodes above them
    // (splats over many samples) in its sparse sample.
    CoverContext around = context;
    if (!inner) around.witness_positions = nullptr, around.witness_tree = nullptr, around.witness_normals = nullptr;
    node.splats = cover_point_set(samples, cp, {}, around, index).splats;
    const double extent = cube.size / double(1ull << key.level);
    for (Splat& s : node.splats) reserve_for_quantization(s, extent);
    node.geometric_error = float(epsilon);
    node.spacing = float(spacing);
    return node;
  }

  // The child octant of `key` that holds `p` (StoreCube::key_at's cell rule; beyond the node's cell, the
  // nearer half on that axis).
  int octant_of(const NodeKey& key, const glm::dvec3& p) const {
    const glm::uvec3 first(2 * key.x, 2 * key.y, 2 * key.z);
    const NodeKey cell = cube.key_at(p, key.level + 1);
    const glm::uvec3 index(cell.x, cell.y, cell.z);
    int octant = 0;
    for (int a = 0; a < 3; ++a) octant |= int(std::clamp(index[a], first[a], first[a] + 1) - first[a]) << a;
    return octant;
  }

  // The store's octant rule (NodeRecord::octant_count): a splat belongs to the child octant its centre
  // lies in (StoreCube::key_at's cell rule, the one the samples were split by; a centre beyond the
  // node's cell counts in the nearer half on that axis). In an inner node, a splat whose octant has no
  // child goes to the existing child whose cell is nearest to its centre (ties: the lowest octant), so
  // that a node whose children are all drawn draws nothing. Then a stable sort by octant.
  // The runtime draws an inner node one octant at a time (the octants whose child is not drawn), so each
  // octant's splats must cover, on their own, the node's samples in that child's cell: a splat centred
  // across the cell's face often covers samples beside it, which then showed as holes in a mixed cut
  // (patch-30.off's root: 21% of its samples covered only by another octant's splats). For an inner node
  // the samples it was fitted to are given, and a splat of another octant that covers some of an octant's
  // otherwise uncovered samples is added to that octant too (a copy in its range).
  void group_by_octant(NodeOutput& node, const PointSet* samples = nullptr) const {
    const NodeKey& key = node.key;
    node.octants.resize(node.splats.size());
    for (std::size_t i = 0; i < node.splats.size(); ++i) {
      const glm::dvec3& c = node.splats[i].center;
      int octant = octant_of(key, c);
      if (node.child_mask && !(node.child_mask >> octant & 1)) {
        double nearest = std::numeric_limits<double>::infinity();
        for (int o = 0; o < 8; ++o) {
          if (!(node.child_mask >> o & 1)) continue;
          const Bounds b = cube.box(key.child(o));
          const glm::dvec3 d = glm::max(glm::max(b.min - c, c - b.max), glm::dvec3(0.0));
          const double d2 = glm::dot(d, d);
          if (d2 < nearest) nearest = d2, octant = o;
        }
      }
      node.octants[i] = std::uint8_t(octant);
    }
    if (samples && node.child_mask) complete_octant_covers(node, *samples);
    std::vector<std::size_t> order(node.splats.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return node.octants[a] < node.octants[b]; });
    std::vector<Splat> splats(order.size());
    std::vector<std::uint8_t> octants(order.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      splats[i] = node.splats[order[i]], octants[i] = node.octants[order[i]];
    node.splats = std::move(splats);
    node.octants = std::move(octants);
  }

  // See group_by_octant: copies splats into the octants whose samples they alone cover. A sample counts
  // as covered as the cover counts it (within the node's tolerance of the plane, inside the clipped
  // ellipse); its octant is the child cell it lies in (the split's rule). Splats are tried in order, each
  // copied into every octant where it covers a sample no splat of that octant covers yet.
  void complete_octant_covers(NodeOutput& node, const PointSet& samples) const {
    const NodeKey& key = node.key;
    const double tol = double(node.geometric_error) * (1.0 + 1e-6);
    const std::size_t original = node.splats.size();
    std::vector<std::uint8_t> sample_octant(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) sample_octant[i] = std::uint8_t(octant_of(key, samples.positions[i]));
    // One search per splat: the samples it covers, splat k's at hits[first[k], first[k + 1]). covered[i]:
    // sample i is covered by a splat of its own octant.
    const KdTree tree(samples.positions);
    std::vector<Neighbor> near;
    std::vector<std::uint32_t> hits;
    std::vector<std::size_t> first(original + 1, 0);
    std::vector<std::uint8_t> covered(samples.size(), 0);
    for (std::size_t k = 0; k < original; ++k) {
      const Splat& sp = node.splats[k];
      const SplatParams frame(sp);
      const glm::dvec3 np = sp.plane_normal();
      tree.radius(sp.center, std::max(sp.radius_u(), sp.radius_v()) * (1.0 + 1e-9), near, false);
      for (const Neighbor& nb : near) {
        const glm::dvec3& p = samples.positions[nb.index];
        if (!(std::abs(glm::dot(np, p - sp.center)) <= tol && frame.covers(frame(p)))) continue;
        hits.push_back(nb.index);
        if (sample_octant[nb.index] == node.octants[k]) covered[nb.index] = 1;
      }
      first[k + 1] = hits.size();
    }
    for (std::size_t k = 0; k < original; ++k) {
      std::uint8_t needed = 0;
      for (std::size_t h = first[k]; h < first[k + 1]; ++h) {
        const int o = sample_octant[hits[h]];
        if (!covered[hits[h]] && o != node.octants[k] && (node.child_mask >> o & 1)) needed = std::uint8_t(needed | (1u << o));
      }
      if (!needed) continue;
      for (std::size_t h = first[k]; h < first[k + 1]; ++h)
        if (needed >> sample_octant[hits[h]] & 1) covered[hits[h]] = 1;
      const Splat copy = node.splats[k];  // the vector grows below
      for (int o = 0; o < 8; ++o)
        if (needed >> o & 1) {
          node.splats.push_back(copy);
          node.octants.push_back(std::uint8_t(o));
        }
    }
  }

  // Returns the representatives of the node and its tolerance (for its parent). `first`: where the
  // samples lie in context.positions, as a contiguous range in the same order (kNoRange: they do not).
  SubtreeRoot build(const NodeKey& key, PointSet samples, std::size_t first = kNoRange) {
    if (terminals) {
      const auto it = terminals->find(key);
      if (it != terminals->end()) return it->second();
    }
    const double size = cube.size / double(1ull << key.level);
    const double spacing = size / params.rep_grid;
    const bool crowded =
        samples.size() > params.leaf_max || (samples.size() > params.leaf_max / 16 && key.level < params.leaf_level);
    const bool split = (crowded && key.level < params.max_level) || has_terminal_below(key);
    if (!split) {
      if (samples.empty()) return {};
      // A leaf that is a range of the chunk borrows the chunk's k-d tree and neighbour lists instead of
      // building its own (small leaves build theirs: a borrowed graph would search far for their neighbours).
      std::optional<CoverIndex> borrowed;
      if (first != kNoRange && context.tree && samples.size() >= kBorrowMin)
        borrowed.emplace(samples.positions, params.cover.neighbors, context, first);
      NodeOutput leaf = fit(key, samples, params.epsilon, spacing, false, true, borrowed ? &*borrowed : nullptr);
      group_by_octant(leaf);
      const std::size_t count = leaf.splats.size();
      out.push_back(std::move(leaf));
      return {representatives(samples, cube, key, params.rep_grid), params.epsilon, count, params.epsilon};
    }
    // Partition into the eight children, keeping each child's samples in input order. Samples in octree
    // order (octants never decreasing) leave each child a contiguous range of the context too.
    // Each child's arrays sized exactly before they are filled (growing them by doubling left up to
    // twice their size in slack, while the parent's samples are still held).
    PointSet child_samples[8];
    std::size_t child_first[8];
    std::vector<std::uint8_t> octants(samples.size());
    std::size_t counts[8] = {};
    int last_octant = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      // The same cell rule as StoreCube::key_at, so lookups by position find the node that holds a sample.
      const int octant = cube.key_at(samples.positions[i], key.level + 1).octant_in_parent();
      if (octant < last_octant) first = kNoRange;
      last_octant = octant;
      octants[i] = std::uint8_t(octant);
      ++counts[octant];
    }
    for (int o = 0; o < 8; ++o) {
      child_samples[o].positions.reserve(counts[o]);
      if (samples.has_normals()) child_samples[o].normals.reserve(counts[o]);
      if (samples.has_colors()) child_samples[o].colors.reserve(counts[o]);
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
      PointSet& c = child_samples[octants[i]];
      c.positions.push_back(samples.positions[i]);
      if (samples.has_normals()) c.normals.push_back(samples.normals[i]);
      if (samples.has_colors()) c.colors.push_back(samples.colors[i]);
    }
    octants = {};
    for (std::size_t o = 0, at = first; o < 8; ++o) {
      child_first[o] = first == kNoRange ? kNoRange : at;
      if (first != kNoRange) at += child_samples[o].size();
    }
    samples = PointSet{};  // release before recursing
    // The children's subtrees are independent: built in parallel, each into its own output, appended in
    // octant order, so nothing depends on the threads.
    std::vector<int> present;
    for (int o = 0; o < 8; ++o) {
      const NodeKey child = key.child(o);
      if (!child_samples[o].empty() || has_terminal_below(child) || (terminals && terminals->count(child)))
        present.push_back(o);
    }
    SubtreeRoot subs[8];
    std::vector<NodeOutput> outs[8];
    tbb::parallel_for(std::size_t(0), present.size(), [&](std::size_t i) {
      const int o = present[i];
      Builder sub{cube, params, terminals, context, {}};
      subs[o] = sub.build(key.child(o), std::move(child_samples[o]), child_first[o]);
      outs[o] = std::move(sub.out);
    });
    PointSet gathered;
    double child_tolerance = params.epsilon, child_natural = params.epsilon;
    std::size_t child_splats = 0;
    std::uint8_t mask = 0;
    for (const int o : present) {
      for (NodeOutput& n : outs[o]) out.push_back(std::move(n));
      outs[o].clear();
      SubtreeRoot& sub = subs[o];
      if (sub.representatives.empty()) continue;
      mask = std::uint8_t(mask | (1u << o));
      gathered.append(sub.representatives);
      child_tolerance = std::max(child_tolerance, sub.tolerance);
      child_natural = std::max(child_natural, sub.natural);
      child_splats += sub.splats;
    }
    if (gathered.empty()) return {};
    PointSet reps = representatives(gathered, cube, key, params.rep_grid);
    const double natural = std::max(params.level_growth * child_natural, params.lod_tolerance * spacing);
    NodeOutput node = fit_inner(key, reps, std::max(natural, child_tolerance), spacing, size, child_splats);
    node.child_mask = mask;
    const std::size_t fitted = node.splats.size();  // the parent's budget counts splats, not their copies
    group_by_octant(node, &reps);
    SubtreeRoot root{std::move(reps), node.geometric_error, fitted, natural};
    out.push_back(std::move(node));
    return root;
  }

  // The refitting schedule of LodParams::reduction (refit_schedule.h), over one k-d tree and neighbour
  // graph of the representatives.
  NodeOutput fit_inner(const NodeKey& key, const PointSet& reps, double tolerance, double spacing, double size,
                       std::size_t child_splats) {
    const CoverIndex index(reps.positions, params.cover.neighbors);  // the same for every refit below
    return detail::refit_schedule<NodeOutput>(
        [&](double scale, bool creases, std::size_t cap) {
          return fit(key, reps, scale * tolerance, spacing, true, creases, &index, cap);
        },
        [](const NodeOutput& n) { return n.splats.size(); }, double(child_splats) / params.reduction,
        params.reduction > 0.0 && 2.0 * tolerance <= size, [&](double scale) { return !(scale * tolerance > size); },
        speculate);
  }
};

}  // namespace

PointSet representatives(const PointSet& samples, const StoreCube& cube, const NodeKey& node, int rep_grid) {
  const Bounds box = cube.box(node);
  const double cell = (box.max.x - box.min.x) / rep_grid;
  struct Cell {
    glm::dvec3 sum{0.0};
    glm::dvec3 normal{0.0};
    glm::dvec3 color{0.0};
    std::size_t count = 0;
    std::size_t best = 0;
    double best_d2 = 1e300;
  };
  auto cell_key = [&](const glm::dvec3& p) {
    const glm::dvec3 q = glm::clamp(glm::floor((p - box.min) / cell), glm::dvec3(0.0), glm::dvec3(rep_grid - 1));
    return (std::uint64_t(q.x) << 42) | (std::uint64_t(q.y) << 21) | std::uint64_t(q.z);
  };
  std::unordered_map<std::uint64_t, Cell> cells;
  cells.reserve(samples.size() / 2 + 1);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    Cell& c = cells[cell_key(samples.positions[i])];
    c.sum += samples.positions[i] - box.min;
    if (samples.has_normals()) {
      const glm::dvec3 n(samples.normals[i]);
      c.normal += glm::dot(n, c.normal) >= 0.0 ? n : -n;  // unoriented normals: align signs
    }
    if (samples.has_colors()) c.color += glm::dvec3(samples.colors[i]);
    ++c.count;
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    Cell& c = cells[cell_key(samples.positions[i])];
    const glm::dvec3 d = samples.positions[i] - box.min - c.sum / double(c.count);
    const double d2 = glm::dot(d, d);
    if (d2 < c.best_d2) c.best_d2 = d2, c.best = i;
  }
  std::vector<std::pair<std::uint64_t, const Cell*>> order;
  order.reserve(cells.size());
  for (const auto& [k, c] : cells) order.push_back({k, &c});
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PointSet out;
  for (const auto& [k, c] : order) {
    out.positions.push_back(samples.positions[c->best]);
    if (samples.has_normals()) {
      const double l = glm::length(c->normal);
      const glm::dvec3 own(samples.normals[c->best]);
      glm::dvec3 n = l > 0.0 ? c->normal / l : own;
      if (glm::dot(n, own) < 0.0) n = -n;  // keep the chosen sample's orientation
      out.normals.push_back(glm::vec3(n));
    }
    if (samples.has_colors()) out.colors.push_back(glm::u8vec3(glm::round(c->color / double(c->count))));
  }
  return out;
}

double natural_tolerance(const std::vector<NodeRecord>& records, const NodeKey& node, const StoreCube& cube,
                         const LodParams& params) {
  const auto it = std::lower_bound(records.begin(), records.end(), node,
                                   [](const NodeRecord& r, const NodeKey& k) { return r.key < k; });
  if (it == records.end() || !(it->key == node) || it->is_leaf()) return params.epsilon;
  double child = params.epsilon;
  for (int o = 0; o < 8; ++o)
    if (it->child_mask >> o & 1) child = std::max(child, natural_tolerance(records, node.child(o), cube, params));
  const double spacing = cube.size / double(1ull << node.level) / params.rep_grid;
  return std::max(params.level_growth * child, params.lod_tolerance * spacing);
}

SubtreeOutput build_subtree(const StoreCube& cube, const NodeKey& root, PointSet samples, const LodParams& params,
                            const Terminals* terminals, const CoverContext& context, bool samples_lead_context,
                            bool speculative_refits) {
  Builder b{cube, params, terminals, context, {}, speculative_refits};
  SubtreeOutput result;
  const bool leads = samples_lead_context && context.positions && samples.size() <= context.positions->size();
  result.root = b.build(root, std::move(samples), leads ? 0 : kNoRange);
  result.nodes = std::move(b.out);
  std::sort(result.nodes.begin(), result.nodes.end(), [](const NodeOutput& a, const NodeOutput& c) { return a.key < c.key; });
  return result;
}

}  // namespace ps
