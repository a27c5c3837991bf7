// Picking in a store before its detail has loaded: the ray walks the store's OpenVDB occupancy grid
// (occupancy.vdb: active voxels where samples are, each naming its leaf node) to the first occupied
// voxels, then meets the splats of the leaves those voxels name, read straight from the store. The answer
// is therefore the finest surface whatever the streaming runtime has resident.
#pragma once

#include "io/store_reader.h"
#include "preprocess/vdb_grids.h"
#include "splat/splat.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

namespace ps::app {

struct PickHit {
  glm::dvec3 point{0.0};  ///< object (store) coordinates
  double t = 0.0;         ///< distance from the ray's origin, in units of its (unit) direction
  std::int32_t leaf = -1; ///< the leaf node (index into Store::nodes()) whose splat was hit
  bool on_splat = false;  ///< false: no leaf splat met the ray near its first occupied voxels; `point` is the
                          ///< middle of the first occupied voxel's stretch of the ray (within a voxel of the data)
};

class StorePicker {
 public:
  /// Reads `store`'s occupancy.vdb (InputError when it is missing or not an occupancy grid). `store`
  /// must outlive the picker.
  explicit StorePicker(const Store& store);

  /// The first surface point along origin + t * dir (t > 0; dir unit length), or nothing when the ray
  /// meets no occupied voxel. Leaves are read on demand (a few at most, kept in a small cache) and a
  /// damaged leaf is passed over.
  std::optional<PickHit> pick(const glm::dvec3& origin, const glm::dvec3& dir) const;

  /// The first occupied voxel along the ray only (the middle of its stretch), from memory: no file is read.
  std::optional<PickHit> pick_voxel(const glm::dvec3& origin, const glm::dvec3& dir) const;

  double voxel_size() const { return grid_.voxel_size(); }

 private:
  const std::vector<Splat>* leaf_splats(std::int32_t leaf) const;
  const Store& store_;
  SparseIntGrid grid_;
  mutable std::map<std::int32_t, std::vector<Splat>> cache_;
};

}  // namespace ps::app
