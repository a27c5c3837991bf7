// Triangle meshes: reading (OFF, OBJ, PLY with faces), crease-aware vertex normals, area-weighted sampling.
#pragma once

#include "geom/point_set.h"
#include "io/point_source.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ps {

/// An indexed triangle mesh. Polygons are triangulated when read: convex ones as a fan from their first
/// vertex, concave ones cut into ears (in the plane of their Newell normal, the same orientation).
struct Mesh {
  std::vector<glm::dvec3> vertices;
  std::vector<glm::u8vec3> colors;  ///< empty or one per vertex
  /// Empty, or one per vertex where the file gives them (NOFF): read for files without faces, which
  /// are point sets written as meshes (CGAL writes point sets as OFF), and unused for sampling.
  std::vector<glm::vec3> vertex_normals;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  /// One normal per triangle corner (3 per triangle): the angle-weighted average of the normals of the
  /// faces around that vertex that meet this corner's face at less than the crease angle. On smooth
  /// regions this is the usual interpolated vertex normal; across a crease each side keeps its own.
  std::vector<glm::vec3> corner_normals;
};

/// Reads a mesh from .off, .obj or .ply (with a face element). Throws InputError.
Mesh read_mesh(const std::string& path);

/// Fills mesh.corner_normals (see Mesh). Degenerate (zero-area) faces contribute nothing.
void compute_corner_normals(Mesh& mesh, double crease_angle_deg);

/// Total surface area.
double mesh_area(const Mesh& mesh);

/// A file without a single face is a point set written in a mesh format: its vertices (with their
/// normals and colours where given) as a PointSource, so that every command reads it as points.
std::unique_ptr<PointSource> mesh_vertices(Mesh mesh, std::string path);

/// Streams area-weighted uniform samples of the surface, with normals interpolated from the corner
/// normals (barycentric) and colours interpolated from vertex colours when present.
std::unique_ptr<PointSource> sample_mesh(Mesh mesh, const MeshSampling& sampling, std::string path);

}  // namespace ps
