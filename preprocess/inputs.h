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
};

/// Streams every sample of every input in order, in batches; `visit` sees each batch once, its positions
/// minus `frame_origin` (the builder's phases after the scan work in the root cube's own frame). Returns
/// the totals, bounds as read (before the subtraction). `progress(points so far)` is called after each batch.
InputScan stream_inputs(const InputSet& inputs, const std::function<void(const PointSet&)>& visit,
                        const std::function<void(std::uint64_t)>& progress = {},
                        const glm::dvec3& frame_origin = glm::dvec3(0.0));

}  // namespace ps
