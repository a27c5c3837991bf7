// The OpenVDB grids of the preprocessor, behind a small interface so that only vdb_grids.cpp pays for
// OpenVDB's headers: sparse counting, the cell -> chunk lookup, and the store's occupancy grid.
#pragma once

#include "io/store_format.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace ps {

/// A sparse 3-d grid of int32 values over integer cells (openvdb::Int32Grid). Inactive cells read as the
/// background. Not thread-safe for writes.
class SparseIntGrid {
 public:
  explicit SparseIntGrid(std::int32_t background = 0);
  ~SparseIntGrid();
  SparseIntGrid(SparseIntGrid&&) noexcept;
  SparseIntGrid& operator=(SparseIntGrid&&) noexcept;

  /// Adds `delta` to the cell and activates it (counting).
  void add(const glm::ivec3& cell, std::int32_t delta);
  void set(const glm::ivec3& cell, std::int32_t value);
  std::int32_t get(const glm::ivec3& cell) const;
  bool is_active(const glm::ivec3& cell) const;
  std::uint64_t active_count() const;
  /// Visits the active cells in OpenVDB's (deterministic) tree order.
  void for_each_active(const std::function<void(const glm::ivec3&, std::int32_t)>& visit) const;

  /// Writes the grid as `name` in a .vdb file whose index space maps to world by `voxel_size` and
  /// `origin` (cell (i,j,k) covers origin + voxel_size * [i, i+1) etc.; OpenVDB's index-to-world
  /// transform maps i to the cell's centre, origin + voxel_size * (i + 1/2)). Byte-identical for identical
  /// grids: the file's random UUID is replaced by one derived from the content. Atomic (.partial + rename).
  /// The frame is also stored as grid metadata (phongsplat_voxel_size, phongsplat_origin), which read()
  /// trusts first: a voxel below 1e-4 cannot be held by an OpenVDB transform (ScaleMap refuses it), and
  /// such a grid's transform is left at index space. Returns the file's size and CRC-32 (meta.json
  /// records them for occupancy.vdb).
  FileDigest write(const std::string& path, const std::string& name, double voxel_size,
                   const glm::dvec3& origin) const;
  /// Reads grid `name` of a .vdb file. Throws InputError. With `expected`, the file's size and CRC-32 must
  /// match before OpenVDB parses a byte of it: OpenVDB's reader trusts the sizes it reads (a damaged
  /// compressed-block size makes it allocate terabytes), so a store hands it only the bytes it wrote. A
  /// grid holding active tiles is refused (write() never makes them; a tile of a top node stands for
  /// 4096^3 voxels that for_each_active would visit one by one).
  ///
  /// A grid read from a file keeps its transform; trace() works in its world coordinates.
  static SparseIntGrid read(const std::string& path, const std::string& name,
                            const std::optional<FileDigest>& expected = std::nullopt);

  /// The active voxels that the ray origin + t * dir (world coordinates through the grid's transform, as
  /// write() sets it; index space for a grid never written or read) crosses for t in [t0, t1], in order
  /// along the ray: visit(cell, value, t_enter, t_exit) for each until it returns true. Empty space is
  /// skipped a leaf node (8^3 voxels) at a time (OpenVDB's DDA, Amanatides-Woo). Returns whether a visit
  /// returned true. `dir` need not be unit length; t is in its units.
  /// Side of a voxel in world units (1 for a grid never written or read).
  double voxel_size() const;

  using RayVisit = std::function<bool(const glm::ivec3& cell, std::int32_t value, double t_enter, double t_exit)>;
  bool trace(const glm::dvec3& origin, const glm::dvec3& dir, double t0, double t1, const RayVisit& visit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ps
