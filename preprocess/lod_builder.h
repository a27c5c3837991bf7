// One subtree of the LOD octree, in core: leaf splats fitted to the samples, every coarser node refitted
// (with linear normal fields) over representative samples of its children. A pure function of its
// inputs, so that chunks can be built in any order, in parallel, or on other machines.
#pragma once

#include "io/store_format.h"
#include "splat/cover.h"

#include <functional>
#include <map>
#include <vector>

namespace ps {

struct LodParams {
  double epsilon = 0.0;           ///< tolerance of the leaves, object units: every sample within it of a leaf splat
  /// Inner nodes: tolerance = max(level_growth * (largest child tolerance), lod_tolerance * spacing).
  /// Splats on curved surfaces grow like sqrt(tolerance), so a growth of 4 per level makes each level up
  /// hold about a quarter of the splats (2 would give a half).
  double level_growth = 4.0;
  double lod_tolerance = 0.5;
  std::size_t leaf_max = 32768;  ///< a node with at most this many samples is a leaf ...
  /// ... unless it is above `leaf_level` and holds more than leaf_max / 16 samples: then it splits too, so
  /// that leaves sit at one depth wherever the sampling density is alike (a node that a surface only
  /// grazes holds few samples, and a leaf left one level up would be shared, at full detail, by the cuts
  /// of two levels). build_store sets leaf_level from the counting grid (chunking.h); 0 = no such rule.
  int leaf_level = 0;
  /// An inner node must replace its children by at most 1/reduction of their splats, or it is refitted:
  /// first at twice its tolerance, then without sharp features (creases neither stop clusters nor clip
  /// them) at the smallest of 1, 2, 4, 8 times its tolerance that is within budget (found by bisection:
  /// without creases the count falls as the tolerance grows); when none is, the fit with the fewest
  /// splats is kept. Its tolerance is the node's geometric error. 0 = never refit. Such a node
  /// trades its sharp features and accuracy for its budget: the store's geometric errors say so, and
  /// the runtime descends to its children sooner.
  double reduction = 2.5;
  int max_level = 19;             ///< deepest level (leaves stop splitting there; keys and voxels fit 21 bits)
  int rep_grid = 128;             ///< a node's spacing is its size / rep_grid; one representative per cell
  CoverParams cover;              ///< crease angle, neighbours, margins (epsilon is set per node)
};

/// A finished node: its splats with the child octant of each, and what the hierarchy records.
struct NodeOutput {
  NodeKey key;
  /// Sorted by octant (stable: deterministic). A splat's octant is the child cell its centre lies in;
  /// in an inner node, a splat whose centre's octant has no child belongs to the existing child whose
  /// cell is nearest to the centre (ties: the lowest octant), so every octant that holds splats has a
  /// child and a node whose children are all drawn draws none of its own (docs/FORMAT.md, "Store").
  std::vector<Splat> splats;
  std::vector<std::uint8_t> octants;  ///< per splat, 0..7 (bit 0 = +x half, 1 = +y, 2 = +z)
  std::uint8_t child_mask = 0;
  float geometric_error = 0.0f;
  float spacing = 0.0f;
};

/// What the node above a subtree needs of it: representative samples and the tolerance it was fitted at.
struct SubtreeRoot {
  PointSet representatives;
  double tolerance = 0.0;
  std::size_t splats = 0;  ///< the root node's own splat count (the budget of the node above)
  /// The tolerance the root would have without refits (LodParams::reduction): epsilon at leaves, else
  /// max(level_growth * children's natural tolerance, lod_tolerance * spacing). A refit coarsens one
  /// node; the levels above start again from the natural chain (but never below a child's tolerance).
  double natural = 0.0;
};

/// The natural tolerance of `node` (SubtreeRoot::natural) from the records of its subtree (read back
/// from a finished chunk). `records` sorted by key.
double natural_tolerance(const std::vector<NodeRecord>& records, const NodeKey& node, const StoreCube& cube,
                         const LodParams& params);

struct SubtreeOutput {
  std::vector<NodeOutput> nodes;  ///< sorted by NodeKey
  SubtreeRoot root;
};

/// Representative samples of `samples` for a node of size `node_size`: per cell of node_size / rep_grid,
/// the sample nearest the cell's centroid, with the cell's sign-aligned mean normal and mean colour.
/// Deterministic; output sorted by cell.
PointSet representatives(const PointSet& samples, const StoreCube& cube, const NodeKey& node, int rep_grid);

/// Builds the subtree under `root` from `samples` (all inside root's box; normals should be known).
/// Nodes built elsewhere (chunk roots): the recursion stops at them and takes their representatives from
/// the loader, called once per terminal when reached (so that only the subtree in progress is in memory).
using Terminals = std::map<NodeKey, std::function<SubtreeRoot()>>;

/// `terminals` (may be null): see Terminals; they are not output again. Used for the levels above the chunks.
/// `context`: the samples around (a chunk's own and its halo), so that node borders get no boundary clip
/// lines where the surface goes on (splat/cover.h).
/// `samples_lead_context`: `samples` are context.positions' first entries, in the same order and in octree
/// order (sorted by the Morton code of StoreCube::key_at at the deepest level). Then every node's samples
/// are a range of the context, and leaves borrow its k-d tree and k-NN lists (CoverIndex's shared form)
/// instead of building their own: the same store up to neighbours at exactly equal distances.
/// `speculative_refits`: the root's refits (LodParams::reduction's schedule), which otherwise run one after
/// another as each one's count decides the next, run at once wherever their outcome may be needed: the
/// same store, more work, less time where cores would idle (the root of the levels above the chunks, which
/// nothing runs beside; the root of a chunk when there are fewer chunks than threads).
SubtreeOutput build_subtree(const StoreCube& cube, const NodeKey& root, PointSet samples, const LodParams& params,
                            const Terminals* terminals = nullptr, const CoverContext& context = {},
                            bool samples_lead_context = false, bool speculative_refits = false);

}  // namespace ps
