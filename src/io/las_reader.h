// Internal to src/io: ASPRS LAS 1.0-1.4 point clouds, uncompressed or LAZ, as a PointSource.
// Point data record formats 0-10 are accepted (the 3-D position, and RGB for formats 2, 3, 5, 7, 8, 10);
// the record length from the header is respected, so extra bytes per record are fine. Positions are
// X * scale + offset in double precision. The point count is the 64-bit count of LAS 1.4 headers
// (falling back to the legacy 32-bit count when that is 0) and the legacy count before 1.4.
// LAZ (compressed; bit 6 or 7 set in the format byte; point formats 0-3 and 6-8) is read through the
// laz-perf helper (laz_process.h), which turns its chunks into the records an uncompressed file holds;
// everything else (header checks, scale and offset, the colour probe's records) is as for LAS.
// Colours: LAS stores 16-bit channels, but many writers put 8-bit values in them. When opening, up to
// 4096 records spread evenly over the file are probed: if none of their channels exceeds 255 the values
// are taken as 8-bit (and clamped to 255), otherwise each channel is scaled by value >> 8. When every
// channel of every probed record is 0 the format's RGB fields were never filled (many writers leave
// them so): the file is read without colours (has_colors false), as a format without RGB would be,
// rather than as a black scan.
// LAS carries no normals (has_normals is false).
#pragma once

#include "io/point_source.h"

#include <memory>
#include <string>

namespace ps::detail {

std::unique_ptr<PointSource> open_las(const std::string& path);

}  // namespace ps::detail
