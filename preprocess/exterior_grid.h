// Which empty space lies outside the data: a coarse grid over the store's cube, flooded from its border
// through the cells that hold no sample. A chunk sees only its part of a closed surface, so its own
// guess of the outside (the sample farthest from its centroid) can differ from its neighbour's; this
// grid sees the whole input and lets every chunk orient estimated normals the same way (normal
// estimation's NormalEstimation::side).
#pragma once

#include "io/store_format.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ps {

/// Occupied cells at the candidate levels (kMinLevel..kMaxLevel, one bit per cell: 128^3 bits = 256 KiB
/// at the finest), filled while the counting pass streams the samples.
class OccupancyPyramid {
 public:
  static constexpr int kMinLevel = 3, kMaxLevel = 7;
  explicit OccupancyPyramid(const StoreCube& cube);
  void add(const glm::dvec3& p);
  /// The finest level whose occupied cells hold at least `per_cell` samples on average (a surface
  /// sampled that densely has no gap as wide as a cell, so the flood cannot leak through it); -1 if none.
  int choose_level(std::uint64_t points, double per_cell) const;
  bool occupied(int level, const glm::uvec3& cell) const;
  std::uint64_t occupied_count(int level) const;
  const StoreCube& cube() const { return cube_; }
  /// Every level's bits, as 64-bit words in level order (what ranks of an MPI build exchange), and the
  /// union with another pyramid's words over the same cube.
  std::vector<std::uint64_t> words() const;
  void add_words(const std::vector<std::uint64_t>& words);

 private:
  StoreCube cube_;
  std::vector<std::vector<std::uint64_t>> bits_;  // per level - kMinLevel
};

class ExteriorGrid {
 public:
  ExteriorGrid() = default;  ///< knows nothing: side() is 0 everywhere
  /// The empty cells of `occupancy` at `level` that are 6-connected to the cube's border (breadth-first,
  /// at most 2^21 cells: memory bounded whatever the input). An open surface (a terrain, a scan with
  /// holes) encloses nothing: every empty cell is outside, and side() never decides.
  static ExteriorGrid flood(const OccupancyPyramid& occupancy, int level);

  bool known() const { return level_ >= 0; }
  int level() const { return level_; }
  std::uint64_t enclosed_cells() const { return enclosed_; }  ///< empty cells the flood did not reach
  /// True where p lies in an empty cell reached from the border, or outside the cube.
  bool outside(const glm::dvec3& p) const;
  /// +1 when n at sample p points out (1.5 cells along n is outside, 1.5 cells against it is not), -1 when
  /// it points in, 0 when the grid cannot tell (both or neither outside, or no grid).
  int side(const glm::dvec3& p, const glm::dvec3& n) const;

  /// Binary form (an intermediate of the build, points/exterior.bin; docs/FORMAT.md).
  std::vector<std::uint8_t> encode() const;
  static ExteriorGrid decode(const std::vector<std::uint8_t>& bytes, const std::string& path);

 private:
  StoreCube cube_;
  int level_ = -1;
  std::uint64_t enclosed_ = 0;
  std::vector<std::uint64_t> outside_;  // one bit per cell, x fastest
};

}  // namespace ps
