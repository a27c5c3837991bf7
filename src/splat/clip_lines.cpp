// Sharp features by clipped splats (Botsch, Spernat, Kobbelt 2004, Sec. 4; Pauly, Keiser, Kobbelt, Gross
// 2003): a line a*u + b*v + c = 0 in the splat's (u, v) parameters removes the part of the ellipse that
// lies beyond the crease. The crease is the intersection of the splat plane with the other side's plane:
// a point q = c + s*U*r_u + t*V*r_v of the splat has signed distance
//   g(s, t) = n_o.(c - p_o) + s * r_u * (n_o.U) + t * r_v * (n_o.V)
// from the other plane (p_o, n_o); g is linear in (s, t), so g = 0 is the clip line.
#include "splat/clip_lines.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ps {

std::optional<ClipLine> crease_clip_line(const Splat& splat, const glm::dvec3& other_point,
                                         const glm::dvec3& other_normal, std::span<const glm::dvec3> own_samples) {
  const double ru = splat.radius_u(), rv = splat.radius_v();
  const double nl = glm::length(other_normal);
  if (!(ru > 0.0 && rv > 0.0 && nl > 0.0)) return std::nullopt;
  const glm::dvec3 no = other_normal / nl;
  const glm::dvec3 U = glm::dvec3(splat.axis_u) / ru, V = glm::dvec3(splat.axis_v) / rv;
  double a = ru * glm::dot(no, U), b = rv * glm::dot(no, V);
  double c = glm::dot(no, splat.center - other_point);
  const double ab = std::sqrt(a * a + b * b);
  // Parallel planes have no crease line inside the splat (|(a,b)| relative to the radii ~ sin(angle)).
  if (ab < 1e-3 * std::max(ru, rv)) return std::nullopt;
  a /= ab, b /= ab, c /= ab;

  // Keep the side where the splat's own samples lie (their mean decides; the line is then moved so that
  // none of them is clipped).
  // One pass: w = a u + b v per sample. Negating a and b negates w exactly, so the second loop needs no
  // second projection.
  thread_local std::vector<double> w;
  w.resize(own_samples.size());
  const SplatParams frame(splat);
  double mean = 0.0;
  for (std::size_t i = 0; i < own_samples.size(); ++i) {
    const glm::dvec2 uv = frame(own_samples[i]);
    w[i] = a * uv.x + b * uv.y;
    mean += w[i] + c;
  }
  const double sign = mean < 0.0 ? -1.0 : 1.0;
  if (mean < 0.0) a = -a, b = -b, c = -c;
  for (const double wi : w) c = std::max(c, -(sign * wi));
  c += 1e-5;  // so that no own sample is clipped after the line is rounded to float
  if (c >= 1.0 || c <= -1.0) return std::nullopt;  // misses the ellipse, or would clip all of it
  return ClipLine{float(a), float(b), float(c)};
}

bool add_clip_line(Splat& splat, const ClipLine& line) {
  // (a, b) is a unit vector in the splat's (u, v) disc. A line within 5 degrees of a held one cuts the
  // same side (each keeps every own sample, so either may stand for both): the deeper one takes the
  // slot, and the other slot stays free for a second crease or a boundary.
  constexpr double kSameSide = 0.996;  // cos 5 degrees
  for (auto& slot : splat.clip)
    if (slot.active() && double(slot.a) * line.a + double(slot.b) * line.b > kSameSide) {
      if (line.c < slot.c) slot = line;
      return true;
    }
  for (auto& slot : splat.clip)
    if (!slot.active()) {
      slot = line;
      return true;
    }
  auto shallow = std::max_element(splat.clip.begin(), splat.clip.end(),
                                  [](const ClipLine& x, const ClipLine& y) { return x.c < y.c; });
  if (line.c < shallow->c) *shallow = line;
  return false;
}

}  // namespace ps
