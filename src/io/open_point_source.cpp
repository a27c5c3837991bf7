// Input dispatch: the reader is chosen by the file name's extension, and each reader checks the
// file's magic/header itself (PLY "ply", LAS "LASF", OFF "[C][N]OFF"; XYZ and OBJ have none).
// PLY files whose header has a non-empty face element with a vertex index list are meshes; an OFF or
// OBJ file without a single face is a point set (its vertices).
#include "io/byte_stream.h"
#include "io/las_reader.h"
#include "io/mesh.h"
#include "io/ply_format.h"
#include "io/ply_reader.h"
#include "io/point_source.h"
#include "io/xyz_reader.h"

#include <algorithm>

namespace ps {

std::unique_ptr<PointSource> open_point_source(const std::string& path, const MeshSampling& mesh) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".ply") {
    detail::ByteStream in(path);
    detail::PlyHeader header = detail::read_ply_header(in);
    if (detail::ply_is_mesh(header)) return sample_mesh(read_mesh(path), mesh, path);
    return detail::open_ply_points(std::move(in), std::move(header));
  }
  if (ext == ".xyz" || ext == ".csv") return detail::open_xyz(path, detail::XyzFlavour::text);
  if (ext == ".pwn" || ext == ".xyzn") return detail::open_xyz(path, detail::XyzFlavour::normals);
  if (ext == ".pts") return detail::open_xyz(path, detail::XyzFlavour::pts);
  if (ext == ".las" || ext == ".laz") return detail::open_las(path);  // LAZ (and COPC): the header says
  if (ext == ".off" || ext == ".obj") {
    Mesh m = read_mesh(path);
    // Not one face: a point set in a mesh format (CGAL writes point sets as OFF, "nv 0 0").
    if (m.triangles.empty() && !m.vertices.empty()) return mesh_vertices(std::move(m), path);
    return sample_mesh(std::move(m), mesh, path);
  }
  throw InputError(path, 0, 0,
                   "unknown input format '" + ext + "' (expected .ply, .xyz, .pwn, .xyzn, .csv, .pts, .las, .laz, .off or .obj)");
}

PointSet read_all(PointSource& source) {
  constexpr std::size_t kBatch = std::size_t(1) << 16;
  PointSet all, batch;
  const auto expect = std::size_t(source.info().plausible_count);  // never the header's word alone
  all.positions.reserve(expect);
  if (source.info().has_normals) all.normals.reserve(expect);
  if (source.info().has_colors) all.colors.reserve(expect);
  while (source.read(batch, kBatch) > 0) all.append(batch);
  return all;
}

}  // namespace ps
