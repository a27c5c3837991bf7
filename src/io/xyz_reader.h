// Internal to src/io: text point clouds (.xyz, .pwn, .xyzn, .csv, .pts) as a PointSource.
// One point per line. Blank lines and lines whose first non-blank character is '#' are skipped, and so
// is a UTF-8 byte-order mark at the start of the file. The first line that is neither decides the rest:
// - its separator: ',' or ';' when its first number ends at one (blanks around it are allowed), else
//   blanks (spaces, tabs); for a header line, ';' when it holds one, else ',' when it holds one. Numbers take a decimal point (a decimal comma is an error
//   that says so).
// - a header line, when its first field is not a number (an optional leading "//", as CloudCompare
//   writes): it names the columns, case-insensitively: x y z (required; or easting, northing and
//   elevation, height or altitude), nx ny nz (or normal_x ...;
//   all three or none), r g b (or red green blue; all three or none, 0-255); other names are skipped.
// - a lone whole number before any data (a PTS point count) is skipped.
// - without a header, the first data line's count of numbers: in .pts files (Leica PTS) 3 = x y z,
//   4 = x y z intensity, 6 = x y z r g b, 7 or more = x y z intensity r g b; elsewhere 6 or more =
//   x y z nx ny nz, 3 to 5 = x y z; fewer than 3 is an error. Columns past the layout's are ignored.
// A later line with fewer numbers than the layout needs is an InputError naming the line; a token that
// is not a number is one as well.
#pragma once

#include "io/point_source.h"

#include <memory>
#include <string>

namespace ps::detail {

/// `pts`: read the first data line's columns by the Leica PTS rule above.
std::unique_ptr<PointSource> open_xyz(const std::string& path, bool pts = false);

}  // namespace ps::detail
