// Internal to src/io: whitespace-separated text point clouds (.xyz, .pwn, .xyzn) as a PointSource.
// One point per line, `x y z` or `x y z nx ny nz`; blank lines and lines whose first non-blank
// character is '#' are skipped. The first data line decides the layout: 6 or more numbers mean
// positions and normals (columns after the sixth are ignored), 3 to 5 numbers mean positions only
// (columns after the third are ignored), fewer is an error. A later line with fewer numbers than the
// layout needs is an InputError naming the line; a token that is not a number is one as well.
#pragma once

#include "io/point_source.h"

#include <memory>
#include <string>

namespace ps::detail {

std::unique_ptr<PointSource> open_xyz(const std::string& path);

}  // namespace ps::detail
