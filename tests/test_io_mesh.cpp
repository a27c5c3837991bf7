// Meshes: OFF / OBJ / PLY reading (exact vertices and fan-triangulated faces, malformed files),
// crease-aware corner normals, area, and the area-weighted sampler (count, surface, normals,
// stratification, determinism), plus the real fandisk.off.
#include "input_error_expect.h"
#include "io/input_error.h"
#include "io/mesh.h"
#include "io/point_source.h"
#include "test_tmp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

namespace {

using ps::InputError;
using ps::Mesh;
using ps::PointSet;
using Tri = std::array<std::uint32_t, 3>;

using ps::test::expect_input_error;
using ps::test::scratch_for_test;
using ps::test::write_scratch_file;

// The unit cube centred at the origin, as quads (OFF text).
const char* kCubeOff = R"(OFF
# a unit cube, quads
8 6 12
-0.5 -0.5 -0.5
 0.5 -0.5 -0.5
 0.5  0.5 -0.5
-0.5  0.5 -0.5
-0.5 -0.5  0.5
 0.5 -0.5  0.5
 0.5  0.5  0.5   # trailing comment
-0.5  0.5  0.5

4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 2 3 7 6
4 1 2 6 5
4 3 0 4 7   255 0 0
)";

Mesh cube_mesh() {
  Mesh m = ps::read_mesh(write_scratch_file("cube.off", kCubeOff));
  return m;
}

// Icosahedron subdivided `levels` times, vertices on the unit sphere.
Mesh icosphere(int levels) {
  Mesh m;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  for (auto v : {glm::dvec3(-1, t, 0), glm::dvec3(1, t, 0), glm::dvec3(-1, -t, 0), glm::dvec3(1, -t, 0),
                 glm::dvec3(0, -1, t), glm::dvec3(0, 1, t), glm::dvec3(0, -1, -t), glm::dvec3(0, 1, -t),
                 glm::dvec3(t, 0, -1), glm::dvec3(t, 0, 1), glm::dvec3(-t, 0, -1), glm::dvec3(-t, 0, 1)})
    m.vertices.push_back(glm::normalize(v));
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back(glm::normalize(m.vertices[a] + m.vertices[b]));
      return mid[key] = std::uint32_t(m.vertices.size() - 1);
    };
    std::vector<Tri> next;
    for (const auto& f : m.triangles) {
      const std::uint32_t a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.insert(next.end(), {Tri{f[0], a, c}, Tri{f[1], b, a}, Tri{f[2], c, b}, Tri{a, b, c}});
    }
    m.triangles = std::move(next);
  }
  return m;
}

glm::dvec3 face_axis(const glm::dvec3& p) {  // the cube face a surface point lies on
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(p[k]) - 0.5) < 1e-9) {
      glm::dvec3 n(0.0);
      n[k] = p[k] > 0 ? 1.0 : -1.0;
      return n;
    }
  return glm::dvec3(0.0);
}

PointSet sample(const Mesh& m, std::uint64_t count, std::uint64_t seed = 1, double crease = 45.0,
                std::size_t batch_size = 4096) {
  ps::MeshSampling s;
  s.samples = count;
  s.seed = seed;
  s.crease_angle_deg = crease;
  auto src = ps::sample_mesh(m, s, "test.off");
  PointSet all, batch;
  while (src->read(batch, batch_size) > 0) all.append(batch);
  return all;
}

// ---- reading ------------------------------------------------------------------------------------

TEST(ReadMesh, OffCubeQuadsAreFanTriangulated) {
  const Mesh m = cube_mesh();
  ASSERT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.vertices[6], glm::dvec3(0.5, 0.5, 0.5));
  ASSERT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.triangles[0], (Tri{0, 3, 2}));
  EXPECT_EQ(m.triangles[1], (Tri{0, 2, 1}));
  EXPECT_EQ(m.triangles[11], (Tri{3, 4, 7}));
  EXPECT_TRUE(m.colors.empty());
  EXPECT_DOUBLE_EQ(ps::mesh_area(m), 6.0);
}

// A concave face is cut into ears: a fan from its first vertex made an L-shaped hexagon a square with a
// flap outside it. Judged by area and by each triangle lying in the L (its centroid, and the orientation
// of the polygon kept: every normal +z); the OBJ refers to its vertices before they are read.
TEST(ReadMesh, ConcavePolygonsAreCutIntoEarsAndConvexOnesKeepTheFan) {
  const std::string l_obj = "f 1 2 3 4 5 6\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nv 0 0 0\n";
  const std::string l_off = "OFF\n6 1 0\n2 0 0\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n0 0 0\n6 0 1 2 3 4 5\n";
  for (const auto& [name, text] : {std::pair{"l.obj", l_obj}, std::pair{"l.off", l_off}}) {
    const Mesh m = ps::read_mesh(write_scratch_file(name, text));
    ASSERT_EQ(m.triangles.size(), 4u) << name;
    double area = 0.0;
    for (const auto& t : m.triangles) {
      const glm::dvec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
      const glm::dvec3 n = glm::cross(b - a, c - a);
      EXPECT_GT(n.z, 0.0) << name << ": the polygon's orientation";
      area += 0.5 * glm::length(n);
      const glm::dvec3 g = (a + b + c) / 3.0;
      EXPECT_FALSE(g.x > 1.0 && g.y > 1.0) << name << ": a triangle in the L's notch";
    }
    EXPECT_NEAR(area, 3.0, 1e-12) << name;
  }
  const Mesh quad = ps::read_mesh(write_scratch_file("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  ASSERT_EQ(quad.triangles.size(), 2u);
  EXPECT_EQ(quad.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(quad.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(ReadMesh, OffVariants) {
  const Mesh c = ps::read_mesh(write_scratch_file("c.off",
                                                  "COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 128 0 255\n"
                                                  "0 1 0 0.0 0.0 1.0 1.0\n3 0 1 2\n"));
  ASSERT_EQ(c.colors.size(), 3u);
  EXPECT_EQ(c.colors[0], glm::u8vec3(255, 0, 0));
  EXPECT_EQ(c.colors[1], glm::u8vec3(0, 128, 0));
  EXPECT_EQ(c.colors[2], glm::u8vec3(0, 0, 255));  // a '.' means [0, 1]
  const Mesh n = ps::read_mesh(write_scratch_file("n.OFF",
                                                  "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"
                                                  "5 0 1 2 0 1\n"));
  EXPECT_EQ(n.vertices[1], glm::dvec3(1, 0, 0));
  EXPECT_EQ(n.triangles.size(), 3u);  // pentagon (with repeats) -> 3 triangles
}

TEST(ReadMesh, ObjQuadsSlashesAndNegativeIndices) {
  const Mesh m = ps::read_mesh(write_scratch_file("q.obj", R"(# quads
mtllib nothing.mtl
o thing
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vn 0 0 1
vt 0 0
g group
usemtl stuff
s 1
f 1 2 3 4
f 1/1 2/1 3/1
f 1//1 3//1 4//1
v 0 0 1
v 1 0 1
v 1 1 1
f -3/1/1 -2/1/1 -1/1/1 # negative: the last three
)"));
  ASSERT_EQ(m.vertices.size(), 7u);
  EXPECT_EQ(m.vertices[6], glm::dvec3(1, 1, 1));
  const std::vector<Tri> expected = {{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  EXPECT_EQ(m.triangles, expected);
  EXPECT_TRUE(m.colors.empty());
}

TEST(ReadMesh, ObjVertexColours) {
  const Mesh m = ps::read_mesh(write_scratch_file("c.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nf 1 2 3\n"));
  ASSERT_EQ(m.colors.size(), 3u);
  EXPECT_EQ(m.colors[2], glm::u8vec3(0, 0, 128));
}

TEST(ReadMesh, PlyAsciiAndBinaryFaces) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                           "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                           "element face 2\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
                           "element edge 1\nproperty int a\nend_header\n";
  const Mesh a =
      ps::read_mesh(write_scratch_file("a.ply", head + "0 0 0 1 2 3\n1 0 0 4 5 6\n1 1 0 7 8 9\n0 1 0 10 11 12\n"
                                                       "0 4 0 1 2 3\n7 3 0 2 3\n"));
  ASSERT_EQ(a.vertices.size(), 4u);
  EXPECT_EQ(a.triangles, (std::vector<Tri>{{0, 1, 2}, {0, 2, 3}, {0, 2, 3}}));
  EXPECT_EQ(a.colors[3], glm::u8vec3(10, 11, 12));

  std::string bin = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar uint vertex_index\n"
                    "element vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  const auto put_be = [&](auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    std::reverse(b, b + sizeof v);
    bin.append(b, sizeof v);
  };
  bin += char(3);
  for (std::uint32_t i : {2u, 1u, 0u}) put_be(i);
  for (double d : {0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0, 0.0}) put_be(d);
  const Mesh b = ps::read_mesh(write_scratch_file("b.ply", bin));
  ASSERT_EQ(b.vertices.size(), 3u);
  EXPECT_EQ(b.vertices[2], glm::dvec3(0, 2, 0));
  EXPECT_EQ(b.triangles, (std::vector<Tri>{{2, 1, 0}}));
  EXPECT_DOUBLE_EQ(ps::mesh_area(b), 2.0);
}

struct BadMesh {
  const char* name;
  std::string text;
  const char* needle;
};

TEST(ReadMesh, MalformedRejected) {
  const std::string tri = "3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  const std::vector<BadMesh> cases = {
      {"magic.off", "OFX\n" + tri + "3 0 1 2\n", "expected an OFF header"},
      {"4d.off", "4OFF\n" + tri + "3 0 1 2\n", "4D and nD"},
      {"empty.off", "# only a comment\n", "empty file"},
      {"counts.off", "OFF\nthree 1 0\n", "vertex and face counts"},
      {"range.off", "OFF\n" + tri + "3 0 1 3\n", "vertex index 3 out of range (3 vertices)"},
      {"negative.off", "OFF\n" + tri + "3 0 -1 2\n", "out of range"},
      {"fewverts.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n", "file ends after 2 of 5 vertices"},
      {"fewfaces.off", "OFF\n" + std::string("3 4 0\n0 0 0\n1 0 0\n0 1 0\n") + "3 0 1 2\n", "file ends after 1 of 4 faces"},
      {"edge.off", "OFF\n" + tri + "2 0 1\n", "at least 3"},
      {"shortface.off", "OFF\n" + tri + "4 0 1 2\n", "expected 4 vertex indices, found end of line"},
      {"badcoord.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "found 'zero'"},
      {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "expected a vertex index"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "vertex index 4 out of range (3 vertices)"},
      {"negrange.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n", "out of range"},
      // Found by fuzz_mesh: a face naming vertex 1 before any vertex (and none after) was accepted, and
      // sampling the mesh threw std::invalid_argument.
      {"novertex.obj", "f 1 1 1\n", "vertex index 1 out of range (0 vertices)"},
      {"word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "found 'x'"},
      {"vert.obj", "v 0 0\n", "expected 3 vertex coordinates"},
      {"twoface.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "at least 3 vertices"},
      {"range.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n",
       "vertex index 9 out of range (3 vertices)"},
      {"noface.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                     "end_header\n0 0 0\n", "expected an element 'face'"},
      {"trunc.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                        std::string(36, '\0') + "\x03" + std::string(5, '\0'),
       "file ends after 0 of 1 faces"},
      {"unknown.stl", "solid\n", "unknown mesh format"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = write_scratch_file(c.name, c.text);
    expect_input_error([&] { ps::read_mesh(path); }, path, c.needle);
  }
  const std::string path = scratch_for_test("missing.obj");
  expect_input_error([&] { ps::read_mesh(path); }, path, "No such file");
}

// ---- normals and area ---------------------------------------------------------------------------

TEST(CornerNormals, CubeWithCreaseKeepsFaceNormals) {
  Mesh m = cube_mesh();
  ps::compute_corner_normals(m, 45.0);
  ASSERT_EQ(m.corner_normals.size(), 36u);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& f = m.triangles[t];
    const glm::dvec3 n =
        glm::normalize(glm::cross(m.vertices[f[1]] - m.vertices[f[0]], m.vertices[f[2]] - m.vertices[f[0]]));
    EXPECT_GT(glm::dot(n, glm::normalize(m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]])), 0.0)
        << "cube fixture faces point outwards";
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 c = m.corner_normals[3 * t + std::size_t(k)];
      EXPECT_NEAR(c.x, n.x, 1e-6);
      EXPECT_NEAR(c.y, n.y, 1e-6);
      EXPECT_NEAR(c.z, n.z, 1e-6);
    }
  }
}

TEST(CornerNormals, CubeSmoothIsAngleWeighted) {
  Mesh m = cube_mesh();
  ps::compute_corner_normals(m, 180.0);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      // each of the three faces at a corner spans 90 degrees there (one or two triangles): (±1,±1,±1)/√3
      const glm::dvec3 expected = glm::normalize(glm::sign(m.vertices[m.triangles[t][std::size_t(k)]]));
      const glm::vec3 c = m.corner_normals[3 * t + std::size_t(k)];
      EXPECT_NEAR(glm::distance(glm::dvec3(c), expected), 0.0, 1e-6);
    }
}

TEST(CornerNormals, DegenerateAndNonManifoldGiveNoNaN) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {2, 0, 0},
                {std::nan(""), 0, 0}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4},  // three faces on edge 0-1 (non-manifold)
                 {0, 0, 2}, {0, 1, 5},             // repeated vertex; collinear
                 {0, 1, 6}};                       // non-finite vertex
  ps::compute_corner_normals(m, 45.0);
  for (const auto& n : m.corner_normals) {
    EXPECT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    EXPECT_TRUE(n == glm::vec3(0) || std::abs(glm::length(n) - 1.0f) < 1e-6f);
  }
  for (std::size_t c = 9; c < 18; ++c) EXPECT_EQ(m.corner_normals[c], glm::vec3(0)) << c;  // degenerate faces
  EXPECT_EQ(m.corner_normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(ps::mesh_area(m), 0.5 + 0.5 + 0.5);
}

TEST(CornerNormals, HighValenceFanStaysSmooth) {
  Mesh m;  // a cone apex with 2000 faces: the pooled path
  m.vertices.push_back({0, 0, 1});
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    m.vertices.push_back({std::cos(a), std::sin(a), 0.0});
  }
  for (int i = 0; i < n; ++i) m.triangles.push_back({0, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % n)});
  ps::compute_corner_normals(m, 60.0);
  for (int i = 0; i < n; ++i) {
    const glm::vec3 apex = m.corner_normals[3 * std::size_t(i)];
    EXPECT_NEAR(glm::length(apex), 1.0f, 1e-5f);
    const glm::dvec3 face = glm::normalize(glm::cross(m.vertices[m.triangles[std::size_t(i)][1]] - m.vertices[0],
                                                      m.vertices[m.triangles[std::size_t(i)][2]] - m.vertices[0]));
    // faces within 60 degrees of a face at 45-degree slope: an arc of the cone, tilted towards the face
    EXPECT_GT(glm::dot(glm::dvec3(apex), face), std::cos(std::numbers::pi / 4));
    EXPECT_GT(apex.z, face.z);
  }
}

TEST(MeshArea, IcosphereApproachesSphere) {
  const Mesh m = icosphere(4);
  EXPECT_NEAR(ps::mesh_area(m), 4 * std::numbers::pi, 0.05);
  EXPECT_LT(ps::mesh_area(m), 4 * std::numbers::pi);
}

// ---- sampling -----------------------------------------------------------------------------------

TEST(SampleMesh, CubeSamplesLieOnFacesWithFaceNormals) {
  const Mesh m = cube_mesh();
  const PointSet p = sample(m, 6000);
  ASSERT_EQ(p.size(), 6000u);
  ASSERT_EQ(p.normals.size(), 6000u);
  EXPECT_TRUE(p.colors.empty());
  std::map<std::tuple<double, double, double>, int> per_face;
  glm::dvec3 mean(0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 axis = face_axis(p.positions[i]);
    ASSERT_NE(axis, glm::dvec3(0.0)) << "sample " << i << " is off the cube surface";
    for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(p.positions[i][k]), 0.5 + 1e-12);
    ASSERT_NEAR(glm::distance(glm::dvec3(p.normals[i]), axis), 0.0, 1e-6) << i;
    ++per_face[{axis.x, axis.y, axis.z}];
    mean += p.positions[i];
  }
  ASSERT_EQ(per_face.size(), 6u);
  for (const auto& [axis, count] : per_face) EXPECT_NEAR(count, 1000, 1) << "stratified: each face its share";
  EXPECT_NEAR(glm::length(mean / double(p.size())), 0.0, 0.01);
}

TEST(SampleMesh, IcosphereNormalsFollowPositions) {
  const Mesh m = icosphere(3);
  const PointSet p = sample(m, 5000);
  ASSERT_EQ(p.size(), 5000u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(glm::length(p.positions[i]), 1.0, 0.02);
    EXPECT_GT(glm::dot(glm::dvec3(p.normals[i]), glm::normalize(p.positions[i])), 0.999) << i;
  }
}

TEST(SampleMesh, DeterministicAndBatchIndependent) {
  const Mesh m = icosphere(2);
  const PointSet a = sample(m, 1000, 7, 45.0, 4096);
  const PointSet b = sample(m, 1000, 7, 45.0, 3);
  const PointSet c = sample(m, 1000, 8);
  ASSERT_EQ(a.size(), 1000u);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_NE(a.positions, c.positions);
}

TEST(SampleMesh, CountFromDensityOrDefault) {
  const Mesh m = cube_mesh();
  ps::MeshSampling s;
  s.density = 10.25;  // area 6 -> 61.5 -> 62
  auto a = ps::sample_mesh(m, s, "cube.off");
  EXPECT_EQ(a->info().declared_count, 62u);
  EXPECT_EQ(a->info().format, "mesh-off");
  EXPECT_TRUE(a->info().has_normals);
  EXPECT_EQ(ps::read_all(*a).size(), 62u);
  EXPECT_EQ(a->stats().accepted, 62u);
  auto b = ps::sample_mesh(m, {}, "cube.off");
  EXPECT_EQ(ps::read_all(*b).size(), 100000u);
}

TEST(SampleMesh, BatchesOfThree) {
  auto src = ps::sample_mesh(cube_mesh(), {10, 0.0, 1, 45.0}, "cube.off");
  PointSet batch;
  std::vector<std::size_t> sizes;
  for (int k = 0; k < 5; ++k) sizes.push_back(src->read(batch, 3));
  EXPECT_EQ(sizes, (std::vector<std::size_t>{3, 3, 3, 1, 0}));
}

TEST(SampleMesh, ColoursAreInterpolated) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  m.colors = {{0, 100, 7}, {200, 100, 7}, {0, 100, 7}};
  const PointSet p = sample(m, 500);
  ASSERT_EQ(p.colors.size(), 500u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.colors[i].y, 100);
    EXPECT_EQ(p.colors[i].z, 7);
    EXPECT_NEAR(double(p.colors[i].x), 200.0 * p.positions[i].x, 0.51);
  }
}

TEST(SampleMesh, ZeroAreaMeshIsAnInputError) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}};
  expect_input_error([&] { ps::sample_mesh(m, {}, "flat.off"); }, "flat.off", "positive");
  // Faces, all of them degenerate: still a mesh, and nothing to sample.
  const std::string path = write_scratch_file("flat.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
  expect_input_error([&] { ps::open_point_source(path); }, path, "positive");
}

// CGAL writes point sets as OFF with no faces ("5210 0 0", data/points_3/kitten.off): their vertices
// are the points, in file order, with NOFF normals (made unit) and colours where the file has them.
TEST(MeshVertices, OffWithoutFacesIsAPointSet) {
  const std::string plain = write_scratch_file("pts.off", "OFF\n3 0 0\n\n1 2 3\n-4 5.5 6\n7 8 -9e3\n");
  auto src = ps::open_point_source(plain);
  EXPECT_EQ(src->info().format, "off-points");
  EXPECT_EQ(src->info().declared_count, 3u);
  EXPECT_FALSE(src->info().has_normals);
  EXPECT_FALSE(src->info().has_colors);
  PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.positions[0], glm::dvec3(1, 2, 3));
  EXPECT_EQ(p.positions[1], glm::dvec3(-4, 5.5, 6));
  EXPECT_EQ(p.positions[2], glm::dvec3(7, 8, -9000));
  EXPECT_FALSE(p.has_normals());

  // Normals (one of them zero: unknown, counted) and colours, in batches of two.
  const std::string noff = write_scratch_file(
      "pts_n.off", "CNOFF 3 0 0\n0 0 0  0 0 2  255 0 0\n1 0 0  3 0 0  0 128 0\n0 1 0  0 0 0  0 0 255\n");
  src = ps::open_point_source(noff);
  EXPECT_TRUE(src->info().has_normals);
  EXPECT_TRUE(src->info().has_colors);
  PointSet batch, all;
  while (src->read(batch, 2) > 0) all.append(batch);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all.colors[1], glm::u8vec3(0, 128, 0));
  EXPECT_EQ(all.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(all.normals[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(all.normals[2], glm::vec3(0, 0, 0));
  EXPECT_EQ(src->stats().normals_invalid, 1u);
  EXPECT_EQ(src->stats().accepted, 3u);
}

TEST(MeshVertices, ObjWithoutFacesIsAPointSetAndNonFiniteVerticesAreSkipped) {
  const std::string path = write_scratch_file("pts.obj", "# points\nv 0 0 0\nv 1 nan 0\nv 2 0 1\nvn 0 0 1\n");
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().format, "obj-points");
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(2, 0, 1));
  EXPECT_EQ(src->stats().records, 3u);
  EXPECT_EQ(src->stats().skipped_nonfinite, 1u);
  // No vertex at all is still an error, not an empty point set.
  const std::string empty = write_scratch_file("none.off", "OFF\n0 0 0\n");
  expect_input_error([&] { ps::open_point_source(empty); }, empty, "positive");
}

TEST(SampleMesh, OpenPointSourceSamplesObj) {
  const std::string path = write_scratch_file("quad.obj", "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n");
  ps::MeshSampling s;
  s.samples = 1234;
  auto src = ps::open_point_source(path, s);
  EXPECT_EQ(src->info().format, "mesh-obj");
  EXPECT_EQ(src->info().declared_count, 1234u);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 1234u);
  for (const auto& q : p.positions) {
    EXPECT_EQ(q.z, 0.0);
    EXPECT_TRUE(q.x >= 0 && q.x <= 2 && q.y >= 0 && q.y <= 1);
  }
}

// ---- real data (tools/fetch-data.sh) ------------------------------------------------------------

TEST(RealData, Fandisk) {
  const std::string path = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off";
  ASSERT_TRUE(std::filesystem::exists(path)) << "missing test data " << path << ": run tools/fetch-data.sh";
  Mesh m = ps::read_mesh(path);
  EXPECT_EQ(m.vertices.size(), 6475u);
  EXPECT_EQ(m.triangles.size(), 12946u);
  ps::compute_corner_normals(m, 45.0);
  std::size_t unknown = 0;
  for (const auto& n : m.corner_normals) {
    ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    unknown += n == glm::vec3(0);
  }
  EXPECT_EQ(unknown, 0u);
  const double area = ps::mesh_area(m);
  EXPECT_GT(area, 0.0);
  const PointSet p = sample(m, 50000);
  EXPECT_EQ(p.size(), 50000u);
}

}  // namespace
