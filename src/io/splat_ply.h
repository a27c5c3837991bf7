// The splat PLY: Phong splats as a binary little-endian PLY (element `splat`), readable without our code.
#pragma once

#include "splat/splat.h"

#include <string>
#include <vector>

namespace ps {

/// Writes `splats` to `path` (docs/FORMAT.md, "Splat PLY"). The file is written to `path + ".partial"`
/// and renamed into place only when complete, so a failed or interrupted write never leaves a truncated
/// file under `path`. Throws std::runtime_error (with the path and errno text) on I/O failure.
void write_splat_ply(const std::string& path, const std::vector<Splat>& splats);

/// Reads a splat PLY (ours or anyone's with the documented properties, in any order, as float or double).
/// Missing optional properties take their defaults (colour 200, no clip lines, no centre residual).
/// Throws InputError for anything that is not such a file.
std::vector<Splat> read_splat_ply(const std::string& path);

/// True when `path` is a PLY whose header declares an element `splat` (false for anything else,
/// including unreadable files: the caller's reader then reports the problem).
bool is_splat_ply(const std::string& path);

}  // namespace ps
