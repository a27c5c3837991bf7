// Crease-aware corner normals and surface area of a Mesh (see mesh.h). Each corner's normal is the
// average of the unit normals of the faces around its vertex, weighted by the face's angle at that
// vertex (Thürmer & Wüthrich 1998), taking only the faces whose normal is less than the crease angle
// away from the corner's own face. Zero-area and non-finite faces have a zero normal and contribute
// nothing; their own corners get the zero normal (= unknown).
// Vertices with a very high valence (more than kExactValence faces) would cost valence^2; there the
// faces are first pooled by normal direction into cells of about 6 degrees and the test is made
// between pooled normals, which keeps the cost linear in the valence.
#include "io/mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ps {
namespace {

constexpr std::size_t kExactValence = 256;
constexpr int kCells = 32;  // per side of the octahedral map used for pooling

struct FaceGeometry {
  glm::dvec3 normal{0.0};                  // unit, or zero when degenerate
  std::array<double, 3> angle{0, 0, 0};    // interior angle at each corner
};

FaceGeometry face_geometry(const Mesh& mesh, const std::array<std::uint32_t, 3>& t) {
  FaceGeometry g;
  const glm::dvec3 p[3] = {mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]};
  const glm::dvec3 cross = glm::cross(p[1] - p[0], p[2] - p[0]);
  const double len = glm::length(cross);
  if (!(len > 0.0) || !std::isfinite(len)) return g;
  g.normal = cross / len;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
    g.angle[std::size_t(k)] = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
  }
  return g;
}

int octahedral_cell(const glm::dvec3& n) {
  const double s = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  double u = n.x / s, v = n.y / s;
  if (n.z < 0.0) {
    const double fu = (1.0 - std::abs(v)) * (u >= 0.0 ? 1.0 : -1.0);
    const double fv = (1.0 - std::abs(u)) * (v >= 0.0 ? 1.0 : -1.0);
    u = fu;
    v = fv;
  }
  const auto cell = [](double x) { return std::clamp(int((x + 1.0) * 0.5 * kCells), 0, kCells - 1); };
  return cell(u) * kCells + cell(v);
}

glm::vec3 unit_or(const glm::dvec3& sum, const glm::dvec3& fallback) {
  const double len = glm::length(sum);
  if (len > 1e-12 && std::isfinite(len)) return glm::vec3(sum / len);
  return glm::vec3(fallback);
}

}  // namespace

void compute_corner_normals(Mesh& mesh, double crease_angle_deg) {
  const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
  for (const auto& t : mesh.triangles)
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv)
      throw std::invalid_argument("compute_corner_normals: triangle vertex index out of range");
  const double crease = std::clamp(crease_angle_deg, 0.0, 180.0) * std::numbers::pi / 180.0;
  const double cos_crease = std::cos(crease);

  std::vector<FaceGeometry> faces(nt);
  for (std::size_t i = 0; i < nt; ++i) faces[i] = face_geometry(mesh, mesh.triangles[i]);

  // Corners grouped by vertex (CSR): corner id = 3 * triangle + k.
  std::vector<std::uint64_t> start(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (auto v : t) ++start[v + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::uint64_t> corners(3 * nt);
  {
    std::vector<std::uint64_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < nt; ++i)
      for (std::size_t k = 0; k < 3; ++k) corners[fill[mesh.triangles[i][k]]++] = 3 * i + k;
  }

  mesh.corner_normals.assign(3 * nt, glm::vec3(0.0f));
  const auto normal_of = [&](std::uint64_t c) -> const glm::dvec3& { return faces[c / 3].normal; };
  const auto weighted = [&](std::uint64_t c) { return faces[c / 3].angle[c % 3] * faces[c / 3].normal; };

  struct Pool {
    int cell;
    glm::dvec3 sum;
  };
  std::vector<Pool> pools;
  std::vector<int> cell_of;
  std::vector<int> pool_of_cell(std::size_t(kCells * kCells), -1);
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint64_t* begin = corners.data() + start[v];
    const std::uint64_t* end = corners.data() + start[v + 1];
    if (std::size_t(end - begin) <= kExactValence) {
      for (const std::uint64_t* c = begin; c != end; ++c) {
        const glm::dvec3& own = normal_of(*c);
        if (own == glm::dvec3(0.0)) continue;
        glm::dvec3 sum(0.0);
        for (const std::uint64_t* o = begin; o != end; ++o)
          if (o == c || glm::dot(normal_of(*o), own) > cos_crease) sum += weighted(*o);
        mesh.corner_normals[*c] = unit_or(sum, own);
      }
      continue;
    }
    // High valence: pool by direction, compare pooled directions.
    pools.clear();
    cell_of.assign(std::size_t(end - begin), -1);
    for (const std::uint64_t* c = begin; c != end; ++c) {
      const glm::dvec3& n = normal_of(*c);
      if (n == glm::dvec3(0.0)) continue;
      const int cell = octahedral_cell(n);
      int& pool = pool_of_cell[std::size_t(cell)];
      if (pool < 0) {
        pool = int(pools.size());
        pools.push_back({cell, glm::dvec3(0.0)});
      }
      pools[std::size_t(pool)].sum += weighted(*c);
      cell_of[std::size_t(c - begin)] = pool;
    }
    for (const Pool& p : pools) pool_of_cell[std::size_t(p.cell)] = -1;
    std::vector<glm::dvec3> dirs(pools.size()), pooled(pools.size(), glm::dvec3(0.0));
    for (std::size_t a = 0; a < pools.size(); ++a) dirs[a] = glm::dvec3(unit_or(pools[a].sum, glm::dvec3(0.0)));
    for (std::size_t a = 0; a < pools.size(); ++a)
      for (std::size_t b = 0; b < pools.size(); ++b)
        if (a == b || glm::dot(dirs[b], dirs[a]) > cos_crease) pooled[a] += pools[b].sum;
    for (const std::uint64_t* c = begin; c != end; ++c) {
      const int p = cell_of[std::size_t(c - begin)];
      if (p >= 0) mesh.corner_normals[*c] = unit_or(pooled[std::size_t(p)], normal_of(*c));
    }
  }
}

double mesh_area(const Mesh& mesh) {
  double area = 0.0;
  const std::size_t nv = mesh.vertices.size();
  for (const auto& t : mesh.triangles) {
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv) throw std::invalid_argument("mesh_area: vertex index out of range");
    const double a = 0.5 * glm::length(glm::cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                                  mesh.vertices[t[2]] - mesh.vertices[t[0]]));
    if (std::isfinite(a)) area += a;
  }
  return area;
}

}  // namespace ps
