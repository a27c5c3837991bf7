// The preprocessor's view of its inputs: many files of mixed formats (or folders of them) streamed as one
// sequence of samples, always in the same order.
#pragma once

#include "io/point_source.h"

#include <functional>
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
};

/// Expands folders into the readable files they hold (sorted by name, not recursive), keeps files as
/// given. Throws InputError for a path that does not exist or a folder with no readable file.
InputSet expand_inputs(const std::vector<std::string>& paths, const MeshSampling& sampling);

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
