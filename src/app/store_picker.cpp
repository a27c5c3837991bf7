#include "app/store_picker.h"

#include "io/input_error.h"

#include <cmath>
#include <limits>

namespace ps::app {
namespace {

constexpr std::size_t kCachedLeaves = 16;
/// Occupied voxels examined past the first one before giving up on meeting a splat.
constexpr int kVoxelsAfterFirst = 64;

/// Where the ray meets the leaf splats: a pinhole between neighbouring ellipses (the cover guarantees the
/// samples, not every point between them) must not let a pick fall through the surface, so a ray that meets
/// no ellipse takes the plane of the one it passes nearest, up to kNearMiss outside it (in units of its radii).
constexpr double kNearMiss = 0.25;

struct SplatHit {
  double t = std::numeric_limits<double>::quiet_NaN();
  double outside = 0.0;  ///< 0 inside the ellipse and its clip lines; else how far outside, in radii
};

/// Ray parameter where origin + t * dir meets the splat's plane (Eq. 1), and how far outside the ellipse
/// and its clip lines that point lies (NaN t: parallel, behind, or more than kNearMiss outside).
SplatHit hit_splat(const Splat& s, const glm::dvec3& origin, const glm::dvec3& dir) {
  SplatHit h;
  const glm::dvec3 n = s.plane_normal();
  const double denom = glm::dot(dir, n);
  if (std::abs(denom) < 1e-12 || !(s.radius_u() > 0.0 && s.radius_v() > 0.0)) return h;
  const double t = glm::dot(s.center - origin, n) / denom;
  if (!(t > 0.0)) return h;
  const glm::dvec2 uv = s.params(origin + t * dir);
  double outside = std::max(0.0, glm::length(uv) - 1.0);
  for (const ClipLine& c : s.clip)
    if (c.active()) outside = std::max(outside, -(c.a * uv.x + c.b * uv.y + c.c) / std::hypot(c.a, c.b));
  if (outside > kNearMiss) return h;
  h.t = t, h.outside = outside;
  return h;
}

}  // namespace

StorePicker::StorePicker(const Store& store)
    : store_(store), grid_(SparseIntGrid::read(store.dir() + "/occupancy.vdb", "occupancy", store.occupancy_digest())) {}

const std::vector<Splat>* StorePicker::leaf_splats(std::int32_t leaf) const {
  if (leaf < 0 || std::size_t(leaf) >= store_.nodes().size() || !store_.damage(std::size_t(leaf)).empty())
    return nullptr;
  if (auto it = cache_.find(leaf); it != cache_.end()) return &it->second;
  if (cache_.size() >= kCachedLeaves) cache_.clear();
  try {
    return &cache_.emplace(leaf, store_.read_splats(store_.nodes()[std::size_t(leaf)])).first->second;
  } catch (const InputError&) {
    return nullptr;  // a payload that fails its checksum: the voxel answer stands
  }
}

std::optional<PickHit> StorePicker::pick_voxel(const glm::dvec3& origin, const glm::dvec3& dir) const {
  std::optional<PickHit> hit;
  grid_.trace(origin, dir, 0.0, std::numeric_limits<double>::max(),
              [&](const glm::ivec3&, std::int32_t leaf, double t_enter, double t_exit) {
                const double t = 0.5 * (t_enter + t_exit);
                hit = PickHit{origin + t * dir, t, leaf, false};
                return true;
              });
  return hit;
}

std::optional<PickHit> StorePicker::pick(const glm::dvec3& origin, const glm::dvec3& dir) const {
  std::optional<PickHit> first_voxel;
  std::optional<PickHit> best, nearest_miss;
  double miss_outside = kNearMiss;
  int after_first = 0;
  const double slack = 2.0 * grid_.voxel_size();  // splats reach past their samples' voxels
  grid_.trace(origin, dir, 0.0, std::numeric_limits<double>::max(),
              [&](const glm::ivec3&, std::int32_t leaf, double t_enter, double t_exit) {
                if (!first_voxel) {
                  const double t = 0.5 * (t_enter + t_exit);
                  first_voxel = PickHit{origin + t * dir, t, leaf, false};
                }
                if (best && t_enter > best->t + slack) return true;  // nothing nearer can come
                if (const std::vector<Splat>* splats = leaf_splats(leaf)) {
                  for (const Splat& s : *splats) {
                    const SplatHit h = hit_splat(s, origin, dir);
                    if (!(h.t >= t_enter - slack && h.t <= t_exit + slack)) continue;
                    if (h.outside == 0.0) {
                      if (!best || h.t < best->t) best = PickHit{origin + h.t * dir, h.t, leaf, true};
                    } else if (!nearest_miss || h.outside < miss_outside) {
                      nearest_miss = PickHit{origin + h.t * dir, h.t, leaf, true}, miss_outside = h.outside;
                    }
                  }
                }
                // A near miss ends the walk too: the surface is here, through a pinhole.
                return (!best && !nearest_miss && ++after_first > kVoxelsAfterFirst) ||
                       (nearest_miss && !best && t_enter > nearest_miss->t + slack);
              });
  return best ? best : nearest_miss ? nearest_miss : first_voxel;
}

}  // namespace ps::app
