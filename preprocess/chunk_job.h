// The per-chunk step of `phongsplat build`: a pure function from (chunk samples, chunk key, parameters) to
// node payloads, callable on its own (`phongsplat build --chunk`) so that a distributed driver can farm
// chunks out to other machines.
#pragma once

#include "preprocess/exterior_grid.h"
#include "preprocess/lod_builder.h"

#include <string>
#include <vector>

namespace ps {

struct ChunkResult {
  std::vector<NodeRecord> nodes;      ///< sorted by key; `file` and `offset` refer to this chunk's payload file
  std::vector<std::uint8_t> payload;  ///< the nodes' compact splats (32 bytes each), in node order
  SubtreeRoot root;                   ///< the chunk root's representatives and tolerance, for the levels above
  std::uint64_t normals_estimated = 0;
  StoreCube cube;  ///< the root cube the nodes' boxes (and record bounds) refer to
};

/// Estimates missing normals (in core, over the chunk's samples plus `halo`, the samples of neighbouring
/// chunks near its border; oriented to the outside that `exterior` knows, if it knows one), builds the
/// chunk's subtree from its own samples (lod_builder.h) and encodes every node's splats relative to its
/// box. `file_index` goes into the records. `speculative_refits`: build_subtree's (the same result).
ChunkResult build_chunk(PointSet samples, PointSet halo, const NodeKey& key, const StoreCube& cube,
                        const LodParams& params, std::uint32_t file_index, const ExteriorGrid& exterior = {},
                        bool speculative_refits = false);

/// Encodes finished nodes into records + payload (shared by chunks and the levels above them). Each
/// record gets its octant counts and the bounds of its splats as decoded from the payload
/// (NodeRecord::bounds), so that they bound what a renderer draws.
void encode_nodes(const std::vector<NodeOutput>& nodes, const StoreCube& cube, std::uint32_t file_index,
                  std::vector<NodeRecord>& records, std::vector<std::uint8_t>& payload);

/// Writes `<dir>/<name>.bin` (payload), `<dir>/<name>.reps` (raw records) and, last, as the commit mark,
/// `<dir>/<name>.nodes` (records, bounds relative to `result.cube`). Each file is atomic.
void write_chunk_result(const std::string& dir, const std::string& name, const ChunkResult& result);
/// True when the commit mark of a chunk exists.
bool chunk_result_complete(const std::string& dir, const std::string& name);
/// Reads back a finished chunk's node records (`cube`: the build's root cube). Throws InputError.
std::vector<NodeRecord> read_chunk_nodes(const std::string& dir, const std::string& name, const StoreCube& cube);
/// Reads back a finished chunk's root representatives, tolerance, splat count and natural tolerance (of
/// `params`). Throws InputError.
SubtreeRoot read_chunk_root(const std::string& dir, const std::string& name, const StoreCube& cube,
                            const LodParams& params);

}  // namespace ps
