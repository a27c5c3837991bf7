// The splat PLY: Phong splats as a binary little-endian PLY (element `splat`), readable without our code.
#pragma once

#include "geom/point_set.h"
#include "splat/splat.h"

#include <string>
#include <vector>

namespace ps {

/// Writes `splats` to `path` (docs/FORMAT.md, "Splat PLY"). The file is written to `path + ".partial"`
/// and renamed into place only when complete, so a failed or interrupted write never leaves a truncated
/// file under `path`. Throws std::runtime_error (with the path and errno text) on I/O failure.
/// `bounds`, when given and not empty, is written as a header comment "bounds xmin ymin zmin xmax ymax zmax"
/// (the samples the splats were fitted to: what a renderer frames, as it frames the input itself).
void write_splat_ply(const std::string& path, const std::vector<Splat>& splats, const Bounds* bounds = nullptr);

/// Reads a splat PLY (ours or anyone's with the documented properties, in any order, as float or double).
/// Missing optional properties take their defaults (colour 200, no clip lines, no centre residual).
/// Throws InputError for anything that is not such a file. `bounds`, when given, receives the header's
/// "bounds" comment, or stays empty when the file has none (or a malformed one).
std::vector<Splat> read_splat_ply(const std::string& path, Bounds* bounds = nullptr);

/// True when `path` is a PLY whose header declares an element `splat` (false for anything else,
/// including unreadable files: the caller's reader then reports the problem).
bool is_splat_ply(const std::string& path);

}  // namespace ps
