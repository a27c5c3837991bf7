// Smooth refinement: when a child node starts being drawn in place of its parent's octant, the two
// cross-fade over a few frames instead of switching at once (popping).
//
// During the fade the child's ranges carry w = (age + 1) / (frames + 1), age being the frames since it
// became active, and the parent's octant that it replaced is drawn again with 1 - w as a blend-only
// range. The renderer draws blend-only ranges through passes of their own (the parent's picture before
// the fade, with its own visibility) and mixes that picture with the ordinary one by these weights in
// the normalization pass (render/frame.h, resolve); scaling the Gaussian weights alone would not
// cross-fade, since the normalization divides by their sum. After `frames` frames the child is drawn
// alone, exactly as without fades.
//
// The extra parent ranges count against the splat budget: a fade that would exceed it is skipped (that
// child switches at once). Everything is a function of the cuts and frame numbers, so deterministic mode
// stays reproducible.
#pragma once

#include "stream/hierarchy.h"
#include "stream/selection.h"

#include <cstdint>
#include <vector>

namespace ps::stream {

class FadeTracker {
 public:
  /// `frames` = 0: no fades (apply() only tracks).
  FadeTracker(std::size_t nodes, int frames);

  /// Records which nodes are active in frame `frame` (frames count up by one between calls) and
  /// applies the fades to `cut`: weights on fading children's ranges, blend-only parent ranges appended
  /// while cut.splats stays within `budget_splats` (cut.splats includes them). Returns the number of
  /// nodes fading.
  std::uint32_t apply(const Hierarchy& h, DrawnCut& cut, std::uint64_t frame, std::uint64_t budget_splats);

  int frames() const { return frames_; }

 private:
  int frames_;
  bool started_ = false;
  std::vector<std::uint64_t> since_;  ///< frame the node became active (valid while it stays active); 0: the
                                      ///< first frame, which has nothing on screen to fade from
  std::vector<std::uint64_t> stamp_;  ///< last frame the node was active (0: never)
  std::vector<float> weight_;         ///< this frame's weight of each fading node (scratch)
};

}  // namespace ps::stream
