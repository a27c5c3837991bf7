// Choosing the cut through the octree that a view needs (no I/O, no GL): which nodes the runtime wants,
// in which order, and which of them a frame can draw with what is resident.
//
// The wanted cut grows from the root by greedy refinement, after Potree's and Cesium's traversals: a
// max-heap of candidate nodes, each keyed by the screen-space error of the region it would replace (its
// parent's geometric error projected at the nearest point of the candidate's bounds). The largest error is
// refined first; refinement stops at the first candidate whose error is at most `sse_px`, or at the first
// one that would overflow the splat or GPU byte budget (stopping, not skipping ahead, keeps small camera
// moves from flipping levels). Ties are broken by node index (level, then Morton order), so the cut is a
// pure function of the hierarchy, the view and the parameters. Because neither the order nor the keys
// depend on the thresholds, the cut for a looser budget or SSE is a superset of the cut for a tighter one.
#pragma once

#include "stream/hierarchy.h"
#include "stream/stream_view.h"

#include <cstdint>
#include <vector>

namespace ps::stream {

struct SelectionParams {
  double sse_px = 1.0;                     ///< refine while the projected error exceeds this many pixels
  std::uint64_t budget_splats = ~0ull;     ///< splats the cut may draw
  std::uint64_t budget_gpu_bytes = ~0ull;  ///< payload bytes the cut may hold resident (every node of it)
};

/// The nodes a view wants: ancestor-closed, in refinement order (root first, then by falling priority).
struct WantedCut {
  std::vector<std::int32_t> order;
  std::vector<double> priority;  ///< per entry of `order`: the projected error that made it wanted (root: inf)
  std::uint64_t splats = 0;      ///< splats drawn when every wanted node is drawn
  std::uint64_t bytes = 0;       ///< payload bytes of all wanted nodes
  bool empty_view = false;       ///< the root's bounds miss the frustum: nothing to draw
  std::uint32_t skipped = 0;     ///< unavailable nodes the view would have refined into (their parents stand in)
};

/// `unavailable[i]` != 0 marks nodes that can never be drawn (damaged, failed to load): they are not
/// refined into, and their parent keeps drawing their octant. `prepaid[i]` != 0 (optional) marks nodes
/// whose bytes are held anyway (the pinned top of the tree): they do not count against budget_gpu_bytes.
WantedCut select_wanted(const Hierarchy& h, const StreamView& view, const SelectionParams& params,
                        const std::vector<std::uint8_t>& unavailable,
                        const std::vector<std::uint8_t>* prepaid = nullptr);

/// Storage that select_wanted and drawn_cut reuse from call to call, so that a frame loop allocates
/// nothing once its vectors have grown (the runtime's steady state).
struct SelectionScratch {
  std::vector<std::pair<double, std::int32_t>> heap;  ///< candidates (priority, node)
  std::vector<std::uint8_t> active;                   ///< per node, all 0 between calls
};
/// select_wanted into `out` (its vectors cleared and refilled).
void select_wanted(const Hierarchy& h, const StreamView& view, const SelectionParams& params,
                   const std::vector<std::uint8_t>& unavailable, const std::vector<std::uint8_t>* prepaid,
                   WantedCut& out, SelectionScratch& scratch);

/// A contiguous range of one node's payload to draw: splats [first, first + count) of the node, with a
/// blending weight (fades, stream/fade.h). A blend-only range is left out of the visibility pass, so it
/// never hides another surface; it only adds its weighted colour where its splats pass the depth test.
struct DrawRange {
  std::int32_t node = -1;
  std::uint32_t first = 0, count = 0;
  float weight = 1.0f;
  bool blend_only = false;
};

/// What a frame draws: each region once, by the deepest drawable node.
struct DrawnCut {
  std::vector<DrawRange> ranges;     ///< in the wanted cut's order
  std::vector<std::int32_t> nodes;   ///< nodes with at least one range
  std::vector<std::int32_t> active;  ///< every active node (one whose octants may all be empty or refined)
  std::uint64_t splats = 0;          ///< sum of the ranges' counts (<= budget_splats)
  double max_sse_px = 0.0;           ///< largest projected error over the drawn regions
  std::uint32_t nodes_missing = 0;   ///< wanted nodes not drawn this frame
  bool complete = false;             ///< every wanted node is drawn (active)
};

/// A wanted node is active when it is resident and its parent is active (the root: when resident). An
/// active node draws the octants whose child is not active (a leaf draws everything), so a parent covers
/// exactly what its missing children would. If that drew more than `budget_splats` (a parent's octant
/// can hold more splats than its child), the most recent refinements are undone until it fits.
DrawnCut drawn_cut(const Hierarchy& h, const WantedCut& wanted, const std::vector<std::uint8_t>& resident,
                   const StreamView& view, std::uint64_t budget_splats);
/// drawn_cut into `out` (its vectors cleared and refilled). `resident` is read for wanted nodes only.
void drawn_cut(const Hierarchy& h, const WantedCut& wanted, const std::vector<std::uint8_t>& resident,
               const StreamView& view, std::uint64_t budget_splats, DrawnCut& out, SelectionScratch& scratch);

}  // namespace ps::stream
