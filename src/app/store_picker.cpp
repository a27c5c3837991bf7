#include "app/store_picker.h"

#include "io/input_error.h"

#include <cmath>
#include <limits>

namespace ps::app {
namespace {

constexpr std::size_t kCachedLeaves = 16;
/// Occupied voxels examined past the first one before giving up on meeting a splat.
constexpr int kVoxelsAfterFirst = 64;

/// Ray parameter where origin + t * dir meets the splat's ellipse (Eq. 1's plane, inside the ellipse and
/// kept by the clip lines), or NaN.
double hit_splat(const Splat& s, const glm::dvec3& origin, const glm::dvec3& dir) {
  const glm::dvec3 n = s.plane_normal();
  const double denom = glm::dot(dir, n);
  if (std::abs(denom) < 1e-12) return std::numeric_limits<double>::quiet_NaN();
  const double t = glm::dot(s.center - origin, n) / denom;
  if (!(t > 0.0) || !s.covers(origin + t * dir)) return std::numeric_limits<double>::quiet_NaN();
  return t;
}

}  // namespace

StorePicker::StorePicker(const Store& store)
    : store_(store), grid_(SparseIntGrid::read(store.dir() + "/occupancy.vdb", "occupancy")) {}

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
  std::optional<PickHit> best;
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
                    const double t = hit_splat(s, origin, dir);
                    if (!(t >= t_enter - slack && t <= t_exit + slack)) continue;
                    if (!best || t < best->t) best = PickHit{origin + t * dir, t, leaf, true};
                  }
                }
                return !best && ++after_first > kVoxelsAfterFirst;
              });
  return best ? best : first_voxel;
}

}  // namespace ps::app
