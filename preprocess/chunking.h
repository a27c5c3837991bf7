// Chunking (after PotreeConverter's counting/chunking phases): count samples per cell of a sparse grid,
// merge cells into chunks that fit the memory budget, then stream every sample into its chunk's file.
#pragma once

#include "io/store_format.h"
#include "preprocess/exterior_grid.h"
#include "preprocess/inputs.h"

#include <functional>
#include <string>
#include <vector>

namespace ps {

class SparseIntGrid;  // preprocess/vdb_grids.h

struct ChunkPlan {
  StoreCube cube;                      ///< in the inputs' coordinates; plan.exterior is in its local_frame
  int count_level = 0;                 ///< the counting grid has 2^count_level cells per axis
  std::vector<NodeKey> chunks;         ///< sorted; disjoint; together they hold every counted cell
  std::vector<std::uint64_t> counts;   ///< samples per chunk
  /// Estimated depth of the deepest leaves (LodParams::leaf_level): where a node first holds at most
  /// leaf_max samples, extrapolated below the counting level at a quarter of the samples per level (a
  /// surface). The maximum over the counting cells.
  int leaf_level = 0;
  /// The empty space outside the data, flooded on the occupancy the counting pass saw (exterior_grid.h):
  /// how chunks agree on the outside of estimated normals. Unknown when no level is dense enough.
  ExteriorGrid exterior;
};

/// The root cube around `bounds`: a cube a little larger than the box's longest side, about centred on it,
/// its origin a whole multiple of a power of two q <= 1 chosen from the side alone (about 2^-20 of it).
/// So the same points moved by whole units (any multiple of q) give the same cube moved by the same
/// amount, exactly, and since every phase after the scan works in the cube's own frame (`local_frame`:
/// positions minus the origin, an exact subtraction then), the same store, byte for byte.
StoreCube cube_around(const Bounds& bounds);

/// The cube's own frame: the same size with its origin at 0. Chunk files, the exterior grid, fitting and
/// the hierarchy's relative bounds all work in it; only meta.json and occupancy.vdb carry the origin.
inline StoreCube local_frame(const StoreCube& cube) { return {glm::dvec3(0.0), cube.size}; }

/// Counting pass (a sparse OpenVDB grid at a level chosen from the point count) and chunk selection: a
/// node becomes a chunk when it holds at most `chunk_max` samples (or is a counting cell). A counting
/// cell over the budget makes the pass repeat one level finer, up to level 12.
/// `combine(counts, occupancy)`, when given, is called after each counting pass with this process's
/// counts (and, on the first pass, occupancy; null after) and makes them everyone's: the ranks of an MPI
/// build each count their share of the inputs and add up the others' (scan: the whole input's).
using CountCombiner = std::function<void(SparseIntGrid& counts, OccupancyPyramid* occupancy)>;
ChunkPlan plan_chunks(const InputSet& inputs, const InputScan& scan, std::uint64_t chunk_max, std::uint64_t leaf_max,
                      const std::function<void(std::uint64_t)>& progress = {}, const CountCombiner& combine = {});

/// Distribution pass: streams the inputs once more and appends every sample, as a raw 40-byte record
/// in the cube's own frame (`local_frame`), to `dir`/<chunk index>.raw. `halo` is empty or one width per
/// chunk (each at most 1/8 counting cell): every sample of another chunk within `halo[c]` of chunk c's box
/// (per axis) also goes to `dir`/<c>.halo (neighbours across chunk borders, for normal estimation and the
/// covers' context).
/// Buffers hold at most `buffer_bytes` in all. Files are complete when it returns (the caller marks the
/// phase done).
void distribute(const InputSet& inputs, const ChunkPlan& plan, const std::string& dir, std::size_t buffer_bytes,
                const std::vector<double>& halo, const std::function<void(std::uint64_t)>& progress = {});

}  // namespace ps
