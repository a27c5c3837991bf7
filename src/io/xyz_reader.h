// Internal to src/io: text point clouds (.xyz, .pwn, .xyzn, .csv, .pts) as a PointSource.
// One point per line; lines end in '\n' or "\r\n" (a lone '\r' anywhere is an error). Blank lines and
// lines whose first non-blank character is '#' are skipped (but see the header), and so is a UTF-8
// byte-order mark at the start of the file.
// - A header line: the first line whose first field starts with a letter, '/', a quote or '_' (CloudCompare
//   writes "//X,Y,Z,R,G,B,Nx,Ny,Nz"), or a '#' comment before any data that names x, y and z. Its
//   fields (split at ';' when it holds one, else ',', else blanks) name the columns, ignoring case,
//   quotes, blanks, '_' and a unit in parentheses or brackets ("X (m)"): x y z (required; or easting,
//   northing and elevation, height or altitude), nx ny nz (or normal x ..., nrm_x ...; all three or
//   none), r g b or red green blue (0-255; 0-1 when every value on the first 1000 data lines lies in
//   [0, 1] and some are not whole) or rf gf bf (0-1; all three or none). Other columns are
//   skipped whatever they hold (names, codes); a record must have every column up to the last one read.
// - The separator of the data: the header's, else the first data line's: ',' or ';' when its first
//   number ends at one (blanks around it are allowed), else blanks. Numbers take a decimal point; decimal
//   commas ("1,5;2,5" or "1,5<tab>2,5") are an error that says so.
// - A lone whole number before any data (a point count) is skipped; in .pts files, before every scan.
// - Without a header, the first data line's count of numbers: in .pts files (Leica PTS) 3 = x y z,
//   4 = x y z intensity, 6 = x y z r g b, 7 or more = x y z intensity r g b. Elsewhere 3 to 5 = x y z,
//   6 or more = x y z nx ny nz, except in .xyz and .csv files whose columns 4-6 hold whole numbers from 0
//   to 255, some above 1, on each of the first 1000 data lines: those are colours (CloudCompare's
//   x y z r g b), followed by nx ny nz when there are 9 or more numbers. Columns past the layout's are
//   ignored.
// A later line with fewer columns than the layout needs is an InputError naming the line; a token that
// is not a number where one is read is one as well.
#pragma once

#include "io/point_source.h"

#include <memory>
#include <string>

namespace ps::detail {

/// text: .xyz .csv; normals: .pwn .xyzn (6 or more numbers are always a position and a normal); pts:
/// Leica .pts.
enum class XyzFlavour { text, normals, pts };
std::unique_ptr<PointSource> open_xyz(const std::string& path, XyzFlavour flavour);

}  // namespace ps::detail
