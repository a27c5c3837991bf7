// The LOD store on disk (docs/FORMAT.md, "Store"): node keys, the hierarchy file, payload checksums, and
// the raw point records the preprocessor passes between its phases.
#pragma once

#include "geom/point_set.h"
#include "io/atomic_file.h"  // write_file_atomic, sync_path

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ps {

inline constexpr std::uint32_t kStoreFormatVersion = 3;

/// An octree cell: `level` 0 is the root cube, level l has 2^l cells per axis, (x, y, z) index them.
struct NodeKey {
  std::uint8_t level = 0;
  std::uint32_t x = 0, y = 0, z = 0;

  NodeKey child(int octant) const {  ///< octant bit 0 = +x, bit 1 = +y, bit 2 = +z
    return {std::uint8_t(level + 1), 2 * x + (octant & 1u), 2 * y + ((octant >> 1) & 1u), 2 * z + ((octant >> 2) & 1u)};
  }
  NodeKey parent() const { return {std::uint8_t(level - 1), x / 2, y / 2, z / 2}; }
  int octant_in_parent() const { return int((x & 1u) | ((y & 1u) << 1) | ((z & 1u) << 2)); }
  /// Key of the ancestor at `l` <= level.
  NodeKey ancestor(int l) const {
    const int shift = level - l;
    return {std::uint8_t(l), x >> shift, y >> shift, z >> shift};
  }
  /// Total order: by level, then Morton order within the level (deterministic file layouts).
  bool operator<(const NodeKey& o) const;
  bool operator==(const NodeKey& o) const = default;
  std::string name() const;  ///< "L3-5-2-7"
};

/// The root cube of a store: every node's box follows from it and the node's key.
struct StoreCube {
  glm::dvec3 origin{0.0};  ///< minimum corner
  double size = 1.0;       ///< edge length
  Bounds box(const NodeKey& k) const;
  /// Key of the cell at `level` containing p (clamped to the cube).
  NodeKey key_at(const glm::dvec3& p, int level) const;
};

/// One node of the hierarchy. Fixed 104-byte little-endian record in hierarchy.bin (docs/FORMAT.md).
struct NodeRecord {
  NodeKey key;
  std::uint8_t child_mask = 0;      ///< bit o set: child octant o exists
  std::uint32_t file = 0;           ///< payload file: 0 = chunks/top.bin, c + 1 = chunks/<c>.bin
  std::uint64_t offset = 0;         ///< byte offset of the payload in that file
  std::uint32_t splat_count = 0;    ///< payload = splat_count compact splats of 32 bytes
  std::uint32_t checksum = 0;       ///< CRC-32 of the payload bytes
  float geometric_error = 0.0f;     ///< bound on the splats' distance from the samples they cover (object units)
  float spacing = 0.0f;             ///< sample spacing the node was fitted at (object units)
  /// Splats of the payload in child octant o (the octant stored in each compact splat). The payload is
  /// sorted by octant: octant o's splats are [octant_begin(o), octant_begin(o) + octant_count[o]).
  /// The counts sum to splat_count. An inner node holds splats only in octants that have a child.
  std::array<std::uint32_t, 8> octant_count{};
  /// Object space box (double) holding every splat's whole ellipse as decoded from the payload: per axis
  /// centre +- sqrt(axis_u[i]^2 + axis_v[i]^2). Stored as floats relative to the cell minimum
  /// (StoreCube::box(key).min), rounded outwards, so the decoded box still contains every splat. A node
  /// without splats stores (and decodes to) min = max = the cell minimum.
  Bounds bounds;
  bool is_leaf() const { return child_mask == 0; }
  /// Index of the first splat of octant o (0..8; octant_begin(8) = the sum of all counts).
  std::uint32_t octant_begin(int o) const {
    std::uint32_t begin = 0;
    for (int k = 0; k < o; ++k) begin += octant_count[std::size_t(k)];
    return begin;
  }
};
inline constexpr std::size_t kNodeRecordBytes = 104;
/// Byte offset of the first node record in hierarchy.bin (after magic, version and count).
inline constexpr std::size_t kHierarchyHeaderBytes = 16;

/// CRC-32 (IEEE 802.3 polynomial): zlib's crc32, continuing from `crc`.
std::uint32_t crc32(const void* data, std::size_t bytes, std::uint32_t crc = 0);

/// Serializes records in the given order ("PSHIER01", version, count, records, CRC). Atomic (.partial +
/// rename). `cube` places each record's bounds relative to its cell.
void write_hierarchy(const std::string& path, const std::vector<NodeRecord>& nodes, const StoreCube& cube);
/// Reads a hierarchy file and checks its frame: magic, version, size, CRC-32 of the records, keys inside
/// their level's grid. Throws InputError. The hierarchy's structure (order, parents, masks, errors,
/// bounds, counts) is checked by Store (store_reader.h).
std::vector<NodeRecord> read_hierarchy(const std::string& path, const StoreCube& cube);
/// Node records as bytes (for per-chunk node lists), and back (InputError naming `source` for a size
/// that is not a whole number of records or a key outside its level's grid). Bounds are stored relative
/// to `cube.box(key).min`, rounded outwards; a record with splat_count 0 stores zeros there.
std::vector<std::uint8_t> encode_node_records(const std::vector<NodeRecord>& nodes, const StoreCube& cube);
std::vector<NodeRecord> decode_node_records(const std::vector<std::uint8_t>& bytes, const std::string& source,
                                            const StoreCube& cube);

/// Raw sample record of the preprocessor's intermediate files: double x y z, float nx ny nz, uchar r g b,
/// uchar flags (bit 0: has colour). 40 bytes, little-endian.
inline constexpr std::size_t kRawPointBytes = 40;
void append_raw_points(std::vector<std::uint8_t>& out, const PointSet& points, std::size_t begin, std::size_t end);
/// Decodes raw records; normals are kept (zero = unknown), colours only if any record has them.
PointSet decode_raw_points(const std::uint8_t* data, std::size_t bytes);
/// decode_raw_points of a whole file, read in blocks (never the whole file in memory besides the points).
/// Throws InputError with the path when it cannot be opened or read.
PointSet read_raw_points(const std::string& path);

/// Size and CRC-32 of a whole file, as meta.json records them for occupancy.vdb: a reader checks them
/// before handing the bytes to a parser it does not own (OpenVDB sizes buffers from the file).
struct FileDigest {
  std::uint64_t bytes = 0;
  std::uint32_t crc32 = 0;
};

/// Whole-file helpers (throw std::runtime_error / InputError with the path).
std::vector<std::uint8_t> read_file_bytes(const std::string& path);

}  // namespace ps
