#include "stream/selection.h"

#include <algorithm>
#include <limits>

namespace ps::stream {
namespace {

/// Heap order (std::push_heap keeps the largest first): higher priority first, ties by lower node index.
bool lower_priority(const std::pair<double, std::int32_t>& a, const std::pair<double, std::int32_t>& b) {
  if (a.first != b.first) return a.first < b.first;
  return a.second > b.second;
}

/// Splats the parent stops drawing when `child` is drawn instead.
std::uint32_t parent_share(const Hierarchy& h, std::int32_t child) {
  const StreamNode& c = h[child];
  return h[c.parent].octant_count[std::size_t(c.key.octant_in_parent())];
}

}  // namespace

WantedCut select_wanted(const Hierarchy& h, const StreamView& view, const SelectionParams& params,
                        const std::vector<std::uint8_t>& unavailable, const std::vector<std::uint8_t>* prepaid) {
  WantedCut cut;
  SelectionScratch scratch;
  select_wanted(h, view, params, unavailable, prepaid, cut, scratch);
  return cut;
}

void select_wanted(const Hierarchy& h, const StreamView& view, const SelectionParams& params,
                   const std::vector<std::uint8_t>& unavailable, const std::vector<std::uint8_t>* prepaid,
                   WantedCut& cut, SelectionScratch& scratch) {
  auto paid = [&](std::int32_t n) { return prepaid && (*prepaid)[std::size_t(n)]; };
  cut.order.clear();
  cut.priority.clear();
  cut.splats = cut.bytes = 0;
  cut.empty_view = false;
  cut.skipped = 0;
  const Frustum frustum = frustum_of(view);
  const std::int32_t root = h.root();
  if (!intersects(frustum, h[root].bounds)) {
    cut.empty_view = true;
    return;
  }
  cut.order.push_back(root);
  cut.priority.push_back(std::numeric_limits<double>::infinity());
  cut.splats = h[root].splats;
  cut.bytes = paid(root) ? 0 : h[root].bytes();

  std::vector<std::pair<double, std::int32_t>>& heap = scratch.heap;
  heap.clear();
  auto push_children = [&](std::int32_t n) {
    const StreamNode& node = h[n];
    for (std::int32_t c : node.child) {
      if (c < 0 || !intersects(frustum, h[c].bounds)) continue;
      const double priority = projected_error_px(view, node.error, h[c].bounds);
      if (!unavailable[std::size_t(c)]) {
        heap.push_back({priority, c});
        std::push_heap(heap.begin(), heap.end(), lower_priority);
      }
      else if (priority > params.sse_px)
        ++cut.skipped;
    }
  };
  push_children(root);
  while (!heap.empty()) {
    const auto [priority, node] = heap.front();
    if (!(priority > params.sse_px)) break;
    const StreamNode& c = h[node];
    const std::uint64_t splats = cut.splats - parent_share(h, node) + c.splats;
    const std::uint64_t bytes = cut.bytes + (paid(node) ? 0 : c.bytes());
    if (splats > params.budget_splats || bytes > params.budget_gpu_bytes) break;
    std::pop_heap(heap.begin(), heap.end(), lower_priority);
    heap.pop_back();
    cut.splats = splats;
    cut.bytes = bytes;
    cut.order.push_back(node);
    cut.priority.push_back(priority);
    push_children(node);
  }
}

DrawnCut drawn_cut(const Hierarchy& h, const WantedCut& wanted, const std::vector<std::uint8_t>& resident,
                   const StreamView& view, std::uint64_t budget_splats) {
  DrawnCut out;
  SelectionScratch scratch;
  drawn_cut(h, wanted, resident, view, budget_splats, out, scratch);
  return out;
}

void drawn_cut(const Hierarchy& h, const WantedCut& wanted, const std::vector<std::uint8_t>& resident,
               const StreamView& view, std::uint64_t budget_splats, DrawnCut& out, SelectionScratch& scratch) {
  out.ranges.clear();
  out.nodes.clear();
  out.active.clear();
  out.splats = 0;
  out.max_sse_px = 0.0;
  out.nodes_missing = 0;
  out.complete = false;
  const Frustum frustum = frustum_of(view);
  const std::size_t n = wanted.order.size();
  std::vector<std::uint8_t>& active = scratch.active;
  if (active.size() != h.size()) active.assign(h.size(), 0);
  std::uint64_t splats = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = wanted.order[k];
    const StreamNode& node = h[i];
    if (!resident[std::size_t(i)] || (node.parent >= 0 && !active[std::size_t(node.parent)])) continue;
    active[std::size_t(i)] = 1;
    splats += node.splats;
    if (node.parent >= 0) splats -= parent_share(h, i);
  }
  // Over budget (only possible when a parent's octant outweighs its child): undo the latest refinements.
  for (std::size_t k = n; k-- > 1 && splats > budget_splats;) {
    const std::int32_t i = wanted.order[k];
    if (!active[std::size_t(i)]) continue;
    bool has_active_child = false;
    for (std::int32_t c : h[i].child) has_active_child |= c >= 0 && active[std::size_t(c)];
    if (has_active_child) continue;  // its descendants come later in the order: already undone or kept
    active[std::size_t(i)] = 0;
    splats -= h[i].splats;
    splats += parent_share(h, i);
  }
  out.complete = true;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = wanted.order[k];
    if (!active[std::size_t(i)]) {
      ++out.nodes_missing;
      out.complete = false;
      continue;
    }
    out.active.push_back(i);
    const StreamNode& node = h[i];
    bool any = false;
    if (node.leaf) {
      if (node.splats) out.ranges.push_back({i, 0, node.splats}), any = true;
      if (intersects(frustum, node.bounds))
        out.max_sse_px = std::max(out.max_sse_px, projected_error_px(view, node.error, node.bounds));
    } else {
      std::uint32_t begin = 0;
      for (int o = 0; o < 8; ++o) {
        const std::uint32_t count = node.octant_count[std::size_t(o)];
        const std::int32_t c = node.child[std::size_t(o)];
        if ((c < 0 || !active[std::size_t(c)]) && count) {
          if (any && out.ranges.back().first + out.ranges.back().count == begin)
            out.ranges.back().count += count;
          else
            out.ranges.push_back({i, begin, count});
          any = true;
          const Bounds& region = c >= 0 ? h[c].bounds : node.bounds;
          if (intersects(frustum, region))
            out.max_sse_px = std::max(out.max_sse_px, projected_error_px(view, node.error, region));
        }
        begin += count;
      }
    }
    if (any) out.nodes.push_back(i);
  }
  for (const DrawRange& r : out.ranges) out.splats += r.count;
  for (std::int32_t i : wanted.order) active[std::size_t(i)] = 0;  // all 0 again for the next call
}

}  // namespace ps::stream
