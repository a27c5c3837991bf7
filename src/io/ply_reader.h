// Internal to src/io: PLY point clouds as a PointSource (open_point_source picks it for .ply files
// without faces). What is read from the vertex element:
//   x, y, z                      required scalars of any type (double precision kept)
//   nx, ny, nz                   optional, all three or none (normal_x/normal_y/normal_z also accepted)
//   red, green, blue             optional, all three (diffuse_red/... and r/g/b also accepted); integer
//                                types are 8-bit values (16-bit types are scaled by 255/65535), float
//                                types are in [0, 1] and scaled to 255; alpha is ignored
// Every other property (e.g. `int label`, lists) and every other element is skipped.
#pragma once

#include "io/byte_stream.h"
#include "io/ply_format.h"
#include "io/point_source.h"

#include <memory>
#include <string>

namespace ps::detail {

/// Reads the PLY at `path` as points (its vertex element; faces, if any, are ignored).
std::unique_ptr<PointSource> open_ply_points(const std::string& path);

/// The same for a stream whose header was already read (the stream is positioned at the body).
std::unique_ptr<PointSource> open_ply_points(ByteStream in, PlyHeader header);

}  // namespace ps::detail
