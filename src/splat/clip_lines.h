// Clip lines for splats at sharp features (Botsch et al. 2004, Sec. 4, after Pauly et al. 2003).
#pragma once

#include "splat/splat.h"

#include <glm/glm.hpp>

#include <optional>
#include <span>

namespace ps {

/// The crease between a splat fitted to one side of a sharp feature and the plane of the other side.
/// `other_point` and `other_normal` describe that plane (a point on it and its normal, any orientation);
/// `own_samples` are the samples the splat was fitted to, which must all stay on the kept side.
/// Returns the clip line (a, b, c), normalized so that |(a, b)| = 1, with the splat's own side kept
/// (a*u + b*v + c >= 0 there), or nothing when the line misses the ellipse (|c| >= 1) or the planes are
/// (nearly) parallel. The line is moved outwards just far enough to keep every own sample.
std::optional<ClipLine> crease_clip_line(const Splat& splat, const glm::dvec3& other_point,
                                         const glm::dvec3& other_normal, std::span<const glm::dvec3> own_samples);

/// Adds `line` to the first free clip slot of `splat`; when both are taken, keeps the two lines that
/// cut deepest (smallest c). A line within 5 degrees of one held (the same side cut again, as two
/// witness groups of one face give) replaces it when it cuts deeper and is otherwise dropped, using
/// no slot. Returns false when a line (this one or an older one) had to be dropped for want of a slot.
bool add_clip_line(Splat& splat, const ClipLine& line);

}  // namespace ps
