// Streaming point input: every reader (PLY, XYZ/PWN, LAS, sampled meshes) is a PointSource that hands out
// batches, so no caller ever needs a whole file in memory.
#pragma once

#include "geom/point_set.h"

#include <cstdint>
#include <memory>
#include <string>

namespace ps {

/// What a source knows about itself before reading.
struct SourceInfo {
  std::string path;
  std::string format;               ///< "ply-ascii", "ply-binary-le", "ply-binary-be", "xyz", "las", "mesh-off", ...
  std::uint64_t declared_count = 0;  ///< points the header promises (0 = unknown, e.g. text files)
  /// declared_count capped at what the file's size can hold (the smallest record of its format): what
  /// callers may reserve memory for, since a header can promise anything.
  std::uint64_t plausible_count = 0;
  bool has_normals = false;
  bool has_colors = false;
};

/// Running tally of what a source did with its records. Reported in every summary.
struct ReadStats {
  std::uint64_t records = 0;            ///< records seen
  std::uint64_t accepted = 0;           ///< records handed out
  std::uint64_t skipped_nonfinite = 0;  ///< dropped: NaN/Inf coordinates
  std::uint64_t normals_invalid = 0;    ///< kept, but normal zero-length or non-finite (stored as zero = unknown)
};

/// A forward-only stream of samples.
class PointSource {
 public:
  virtual ~PointSource() = default;
  virtual const SourceInfo& info() const = 0;
  /// Clears `batch`, then fills it with up to `max_points` (> 0) samples (attributes as in info()).
  /// Returns the number of samples written; 0 means the end of the input.
  /// Throws InputError on malformed input (truncation, bad tokens, counts that lie).
  virtual std::size_t read(PointSet& batch, std::size_t max_points) = 0;
  virtual const ReadStats& stats() const = 0;
};

/// How to turn meshes (OFF, OBJ, PLY with faces) into samples.
struct MeshSampling {
  std::uint64_t samples = 0;  ///< exact number of samples to draw; 0 = use `density`
  double density = 0.0;       ///< samples per unit area when `samples` is 0; 0 and 0 = 100000 samples
  std::uint64_t seed = 1;     ///< the sampler is deterministic for a given seed
  double crease_angle_deg = 45.0;  ///< faces meeting at a sharper angle keep separate vertex normals
};

/// Opens `path`, choosing the reader by extension (.ply .xyz .pwn .xyzn .csv .pts .las .laz .off
/// .obj; case-insensitive)
/// and checking the file's magic. A PLY whose face element holds at least one face (with a vertex index
/// list) is treated as a mesh and sampled; so is an OFF or OBJ file, unless it has no face at all: then
/// its vertices are the points (with NOFF normals and vertex colours where given).
/// Throws InputError when the file cannot be opened or is not what its name says.
std::unique_ptr<PointSource> open_point_source(const std::string& path, const MeshSampling& mesh = {});

/// Reads a whole source into memory (for in-core stages and tests).
PointSet read_all(PointSource& source);

}  // namespace ps
