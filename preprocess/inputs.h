// The preprocessor's view of its inputs: many files of mixed formats (or folders of them) streamed as one
// sequence of samples, always in the same order.
#pragma once

#include "io/point_source.h"

#include <cstdint>
#include <functional>
#include <utility>
#include <string>
#include <vector>

namespace ps {

struct InputSet {
  std::vector<std::string> files;  ///< in streaming order
  MeshSampling sampling;           ///< for mesh inputs
  /// What the first pass read, per file (empty before it): later passes must read the same. A file that
  /// changed, shrank or became unreadable between the builder's passes is an InputError, never a store
  /// of half the old contents or of samples outside the planned cube.
  std::vector<std::uint64_t> expected_counts;
  Bounds expected_bounds;
  /// Per file, what the passes read instead of it: the uncompressed twin of a LAZ input
  /// (decode_compressed_inputs), "" for the file itself. Empty: every file itself. Messages name `files`.
  std::vector<std::string> read_from;
};

/// Expands folders into the readable files they hold (sorted by name, not recursive), keeps files as
/// given. Throws InputError for a path that does not exist or a folder with no readable file.
InputSet expand_inputs(const std::vector<std::string>& paths, const MeshSampling& sampling);

/// Decodes every LAZ input once into its uncompressed LAS twin in `dir` (created; a twin there is
/// replaced), for the passes to read instead (`inputs.read_from`): each pass would otherwise decode it
/// again, and decoding costs more than the scan and distribute passes' own work. Up to `threads` helpers
/// decode at once, each a range of up to 1M points (ranges of one file and of different files alike).
/// Only files [first, last) are decoded (an MPI rank's share); read_from names the twins of all.
/// `progress(decoded, total)` is called between ranges from the decoding threads, one at a time; what it
/// throws stops the decoding and is rethrown here. Returns the points decoded: 0, and nothing written,
/// without LAZ inputs.
std::uint64_t decode_compressed_inputs(InputSet& inputs, const std::string& dir, int threads,
                                       const std::function<void(std::uint64_t, std::uint64_t)>& progress = {},
                                       std::size_t first = 0, std::size_t last = SIZE_MAX);

/// Files [first, last) of `inputs` with their read_from and expected counts (an MPI rank's share).
InputSet input_block(const InputSet& inputs, std::size_t first, std::size_t last);

/// Rank `rank` of `ranks`' block of files: contiguous, in order, the blocks balanced by file size.
std::pair<std::size_t, std::size_t> rank_block(const InputSet& inputs, int rank, int ranks);

struct InputScan {
  Bounds bounds;
  std::uint64_t points = 0;
  bool has_normals = false;  ///< some input has normals
  bool all_normals = true;   ///< every input has normals
  bool has_colors = false;
  ReadStats stats;           ///< summed over inputs
  std::vector<std::uint64_t> file_points;  ///< samples read from each file, in streaming order
};

/// Streams every sample of every input in order, in batches; `visit` sees each batch once, its positions
/// minus `frame_origin` (the builder's phases after the scan work in the root cube's own frame). Returns
/// the totals, bounds as read (before the subtraction). `progress(points so far)` is called after each batch.
/// With `inputs.expected_counts` set, throws InputError naming the file when a file yields another number
/// of samples than the first pass did, or a sample outside `expected_bounds`.
InputScan stream_inputs(const InputSet& inputs, const std::function<void(const PointSet&)>& visit,
                        const std::function<void(std::uint64_t)>& progress = {},
                        const glm::dvec3& frame_origin = glm::dvec3(0.0));

}  // namespace ps
