#include "stream/fade.h"

namespace ps::stream {

FadeTracker::FadeTracker(std::size_t nodes, int frames)
    : frames_(frames < 0 ? 0 : frames), since_(nodes, 0), stamp_(nodes, 0), weight_(nodes, 1.0f) {}

std::uint32_t FadeTracker::apply(const Hierarchy& h, DrawnCut& cut, std::uint64_t frame, std::uint64_t budget_splats) {
  const bool first = !started_;
  started_ = true;
  for (std::int32_t n : cut.active) {
    const std::size_t i = std::size_t(n);
    if (stamp_[i] == 0 || stamp_[i] + 1 != frame) since_[i] = first ? 0 : frame;  // newly active
    stamp_[i] = frame;
  }
  if (frames_ == 0) return 0;
  // Children whose fade is running, parents first (cut.active is in refinement order). A fade starts only
  // if the parent's octant fits the splat budget.
  std::uint32_t fading = 0;
  const std::size_t own_ranges = cut.ranges.size();
  for (std::int32_t n : cut.active) {
    const std::size_t i = std::size_t(n);
    weight_[i] = 1.0f;
    const std::int32_t p = h[n].parent;
    if (p < 0 || since_[i] == 0 || frame - since_[i] >= std::uint64_t(frames_)) continue;
    const std::uint64_t age = frame - since_[i];
    const int octant = h[n].key.octant_in_parent();
    const std::uint32_t count = h[p].octant_count[std::size_t(octant)];
    if (cut.splats + count > budget_splats) continue;
    const float w = float(double(age + 1) / double(frames_ + 1));
    weight_[i] = w;
    ++fading;
    if (count == 0) continue;
    cut.ranges.push_back({p, h[p].octant_begin(octant), count, 1.0f - w, true});
    cut.splats += count;
  }
  if (fading == 0) return 0;
  for (std::size_t k = 0; k < own_ranges; ++k) cut.ranges[k].weight = weight_[std::size_t(cut.ranges[k].node)];
  return fading;
}

}  // namespace ps::stream
