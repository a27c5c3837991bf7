// Normal estimation (geom/normal_estimation.h): accuracy against analytic and mesh normals, consistent
// orientation, anchors, degenerate input, determinism. Sample spacing h = sqrt(area / samples) (the
// side of the square each sample covers; the mean nearest-neighbour distance is about h / 2).
#include "geom/kdtree.h"
#include "geom/normal_estimation.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using glm::dvec3;

/// splitmix64: deterministic on every platform, unlike the <random> distributions.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  double uniform() {  // [0, 1)
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

struct Samples {
  ps::PointSet points;
  std::vector<dvec3> truth;    // true unit normal, outward
  std::vector<dvec3> outward;  // a normal n points outwards when n . outward > 0
  std::vector<bool> counted;   // false: near a sharp edge, left out of the accuracy figure
};

Samples sphere(std::size_t n, std::uint64_t seed, dvec3 centre = dvec3(0.0)) {
  Rng rng(seed);
  Samples s;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 2.0 * rng.uniform() - 1.0;
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const dvec3 d(r * std::cos(phi), r * std::sin(phi), z);
    s.points.positions.push_back(centre + d);
    s.truth.push_back(d);
    s.outward.push_back(d);
    s.counted.push_back(true);
  }
  return s;
}

/// Uniform samples of the surface of [-0.5, 0.5]^3; those within `exclude` of an edge are not counted.
Samples cube(std::size_t n, std::uint64_t seed, double exclude) {
  Rng rng(seed);
  Samples s;
  for (std::size_t i = 0; i < n; ++i) {
    const int face = std::min(5, int(6.0 * rng.uniform()));
    const int axis = face / 2;
    const double side = face % 2 ? 0.5 : -0.5;
    const double u = rng.uniform() - 0.5, v = rng.uniform() - 0.5;
    dvec3 p, normal(0.0);
    p[axis] = side;
    p[(axis + 1) % 3] = u;
    p[(axis + 2) % 3] = v;
    normal[axis] = side > 0 ? 1.0 : -1.0;
    s.points.positions.push_back(p);
    s.truth.push_back(normal);
    s.outward.push_back(p);  // from the centre: the truth's sign is ambiguous at an edge
    s.counted.push_back(std::min(0.5 - std::abs(u), 0.5 - std::abs(v)) >= exclude);
  }
  return s;
}

struct Mesh {
  std::vector<dvec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

/// Just enough of OFF for CGAL's fandisk.off: "OFF", counts, vertices, "3 i j k" triangles.
bool read_off(const std::string& path, Mesh& mesh) {
  std::ifstream in(path);
  std::string magic;
  std::size_t nv = 0, nf = 0, ne = 0;
  if (!(in >> magic >> nv >> nf >> ne) || magic != "OFF") return false;
  mesh.vertices.resize(nv);
  for (dvec3& v : mesh.vertices) in >> v.x >> v.y >> v.z;
  mesh.faces.resize(nf);
  for (auto& f : mesh.faces) {
    int corners = 0;
    in >> corners >> f[0] >> f[1] >> f[2];
    if (corners != 3) return false;
  }
  return bool(in);
}

double segment_distance(const dvec3& p, const dvec3& a, const dvec3& b) {
  const dvec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

/// Area-weighted uniform samples of the mesh, true normal = face normal; samples closer than
/// `exclude_spacings` * h to an edge with a dihedral angle over 30 degrees (or a boundary edge) are not
/// counted.
Samples sample_mesh(const Mesh& mesh, std::size_t n, std::uint64_t seed, double exclude_spacings, double& h) {
  std::vector<dvec3> face_normal;
  std::vector<double> cumulative;
  double area = 0.0;
  for (const auto& f : mesh.faces) {
    const dvec3 c =
        glm::cross(mesh.vertices[f[1]] - mesh.vertices[f[0]], mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    face_normal.push_back(glm::normalize(c));
    area += 0.5 * glm::length(c);
    cumulative.push_back(area);
  }
  h = std::sqrt(area / double(n));

  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edge_faces;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = mesh.faces[i][c], b = mesh.faces[i][(c + 1) % 3];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(i);
    }
  std::vector<std::pair<dvec3, dvec3>> sharp;
  const double cos30 = std::cos(30.0 * std::numbers::pi / 180.0);
  for (const auto& [edge, faces] : edge_faces)
    if (faces.size() != 2 || glm::dot(face_normal[faces[0]], face_normal[faces[1]]) < cos30)
      sharp.emplace_back(mesh.vertices[edge.first], mesh.vertices[edge.second]);
  std::cout << "  fandisk: " << mesh.faces.size() << " triangles, area " << area << ", " << sharp.size()
            << " sharp edges\n";

  Rng rng(seed);
  Samples s;
  for (std::size_t i = 0; i < n; ++i) {
    const double target = rng.uniform() * area;
    const std::size_t f =
        std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
    const auto& tri = mesh.faces[std::min(f, mesh.faces.size() - 1)];
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    const dvec3 p = (1.0 - r1) * mesh.vertices[tri[0]] + r1 * (1.0 - r2) * mesh.vertices[tri[1]] +
                    r1 * r2 * mesh.vertices[tri[2]];
    bool near = false;
    for (const auto& [a, b] : sharp) near = near || segment_distance(p, a, b) < exclude_spacings * h;
    s.points.positions.push_back(p);
    s.truth.push_back(face_normal[std::min(f, mesh.faces.size() - 1)]);
    s.outward.push_back(s.truth.back());
    s.counted.push_back(!near);
  }
  return s;
}

struct Accuracy {
  double within = 0.0;      // % of counted samples whose normal line is within 10 degrees of the truth
  double within_all = 0.0;  // the same over all samples, creases included
  double oriented = 0.0;    // % of all samples with n . outward > 0
};

Accuracy measure(const Samples& s) {
  const double cos10 = std::cos(10.0 * std::numbers::pi / 180.0);
  std::size_t counted = 0, within = 0, within_all = 0, oriented = 0;
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    const double d = glm::dot(dvec3(s.points.normals[i]), s.truth[i]);
    oriented += glm::dot(dvec3(s.points.normals[i]), s.outward[i]) > 0.0;
    within_all += std::abs(d) >= cos10;
    if (!s.counted[i]) continue;
    ++counted;
    within += std::abs(d) >= cos10;
  }
  const double all = double(s.truth.size());
  return {100.0 * double(within) / double(counted), 100.0 * double(within_all) / all,
          100.0 * double(oriented) / all};
}

void expect_unit(const ps::PointSet& points) {
  ASSERT_EQ(points.normals.size(), points.size());
  for (const glm::vec3& n : points.normals) {
    ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
}

/// Estimates with crease sharpening on and off, prints both, returns the default's (sharpening on).
Accuracy run_and_report(Samples& s, const char* name, int exclusion_spacings) {
  Accuracy off;
  {
    Samples copy = s;
    ps::NormalEstimation params;
    params.refine_creases = false;
    ps::estimate_normals(copy.points, params);
    off = measure(copy);
  }
  const ps::NormalEstimationStats stats = ps::estimate_normals(s.points, {});
  const Accuracy on = measure(s);
  const auto counted = std::count(s.counted.begin(), s.counted.end(), true);
  std::cout << std::fixed << std::setprecision(2) << "  " << name << ": " << s.points.size() << " samples, "
            << counted << " counted"
            << (exclusion_spacings > 0 ? " (>= " + std::to_string(exclusion_spacings) + " h from creases)" : "")
            << "\n"
            << "    within 10 deg: " << on.within << "% (crease sharpening off: " << off.within << "%)\n"
            << "    within 10 deg, all samples: " << on.within_all << "% (off: " << off.within_all << "%)\n"
            << "    outward:       " << on.oriented << "% (off: " << off.oriented << "%)\n"
            << "    stats: estimated " << stats.estimated << ", flipped " << stats.flipped << ", components "
            << stats.components << ", anchored " << stats.anchored << ", unreliable " << stats.unreliable
            << "\n";
  expect_unit(s.points);
  return on;
}

TEST(GeomNormals, SphereAccurateAndOutward) {
  Samples s = sphere(20000, 1);
  const Accuracy a = run_and_report(s, "sphere", 0);
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);
}

TEST(GeomNormals, NeighbourListsAreTheKNearestByBruteForce) {
  // With a caller's tree, estimate_normals hands back the k-NN lists it used (a store chunk's covers
  // borrow them): k per sample, nearest first, the sample itself among them; rows of all ones for the
  // samples it did not estimate (given normals). Judged by brute force over all pairs.
  Samples s = sphere(3000, 5);
  s.points.normals.assign(s.points.size(), glm::vec3(0.0f));
  for (std::size_t i = 0; i < s.points.size(); i += 3) s.points.normals[i] = glm::vec3(s.truth[i]);
  const ps::KdTree tree(s.points.positions);
  std::vector<std::uint32_t> lists;
  ps::NormalEstimation params;
  const ps::NormalEstimationStats stats = ps::estimate_normals(s.points.positions, s.points.normals, params, &tree, &lists);
  const std::size_t n = s.points.size(), k = std::size_t(params.k);
  ASSERT_EQ(stats.estimated, n - (n + 2) / 3);
  ASSERT_EQ(lists.size(), n * k);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t* row = &lists[i * k];
    if (i % 3 == 0) {
      for (std::size_t j = 0; j < k; ++j) ASSERT_EQ(row[j], 0xffffffffu) << i;
      continue;
    }
    std::vector<std::pair<double, std::uint32_t>> all;
    for (std::size_t j = 0; j < n; ++j) {
      const dvec3 d = s.points.positions[j] - s.points.positions[i];
      all.push_back({glm::dot(d, d), std::uint32_t(j)});
    }
    std::partial_sort(all.begin(), all.begin() + std::ptrdiff_t(k), all.end());
    for (std::size_t j = 0; j < k; ++j) ASSERT_EQ(row[j], all[j].second) << "sample " << i << " rank " << j;
  }
  // Without a tree (the samples are then visited in Morton order) no lists come back.
  s.points.normals.assign(n, glm::vec3(0.0f));
  ps::estimate_normals(s.points.positions, s.points.normals, params, nullptr, &lists);
  EXPECT_TRUE(lists.empty());
}

TEST(GeomKdTree, BoundedKnnFindsWhatTheUnboundedFinds) {
  // KdTree::knn with a bound from the previous query (knn_bound) must give exactly the unbounded result,
  // ties included: a lattice (every distance repeats) and a far-off random cloud, queried in order.
  // Distances judged by brute force, indices against the unbounded search; a bound that is too small
  // (fewer than k within it) must still give the right answer.
  std::vector<dvec3> pts;
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y)
      for (int z = 0; z < 6; ++z) pts.push_back(dvec3(x, y, z) * 0.25);
  Rng rng(11);
  for (int i = 0; i < 800; ++i) pts.push_back(dvec3(1e6) + dvec3(rng.uniform(), rng.uniform(), rng.uniform()));
  const ps::KdTree tree(pts);
  for (const std::size_t k : {std::size_t(1), std::size_t(9), std::size_t(16), std::size_t(27)}) {
    std::vector<ps::Neighbor> bounded, plain;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const bool chained = i > 0 && bounded.size() == k;
      const double b = chained ? ps::knn_bound(pts[i], pts[i - 1], bounded.back().distance_sq) : 1e300;
      tree.knn(pts[i], k, bounded, b);
      tree.knn(pts[i], k, plain);
      ASSERT_EQ(bounded.size(), k);
      ASSERT_EQ(plain.size(), k);
      std::vector<double> brute;
      for (const dvec3& q : pts) brute.push_back(glm::dot(q - pts[i], q - pts[i]));
      std::sort(brute.begin(), brute.end());
      for (std::size_t j = 0; j < k; ++j) {
        ASSERT_EQ(bounded[j].index, plain[j].index) << "query " << i << " k " << k << " rank " << j;
        ASSERT_EQ(bounded[j].distance_sq, brute[j]) << "query " << i << " k " << k << " rank " << j;
      }
    }
    std::vector<ps::Neighbor> small;  // a bound below the k-th distance: the unbounded answer anyway
    tree.knn(pts[100], k, small, 1e-30);
    tree.knn(pts[100], k, plain);
    ASSERT_EQ(small.size(), k);
    for (std::size_t j = 0; j < k; ++j) EXPECT_EQ(small[j].index, plain[j].index);
  }
}

TEST(GeomNormals, CubeAccurateAwayFromEdgesAndOutward) {
  const std::size_t n = 60000;
  const double h = std::sqrt(6.0 / double(n));
  Samples s = cube(n, 2, 2.0 * h);
  std::cout << std::setprecision(5) << "  cube: h = " << h << ", edge exclusion 2 h = " << 2.0 * h << "\n";
  const Accuracy a = run_and_report(s, "cube", 2);
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);
}

TEST(GeomNormals, FandiskAccurateAwayFromSharpEdges) {
  const std::string path = PHONGSPLAT_DATA_DIR "/cgal/data/meshes/fandisk.off";
  Mesh mesh;
  ASSERT_TRUE(read_off(path, mesh)) << "cannot read " << path << ": run tools/fetch-data.sh";
  double h = 0.0;
  Samples s = sample_mesh(mesh, 100000, 3, 2.0, h);
  std::cout << std::setprecision(5) << "  fandisk: h = " << h << ", sharp-edge exclusion 2 h = " << 2.0 * h
            << "\n";
  const Accuracy a = run_and_report(s, "fandisk", 2);
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);  // fandisk.off is closed and consistently wound outwards
}

TEST(GeomNormals, NoisySphere) {  // radial noise, standard deviation 0.2 h (Box-Muller)
  Samples s = sphere(20000, 13);
  const double h = std::sqrt(4.0 * std::numbers::pi / 20000.0);
  Rng rng(14);
  for (dvec3& p : s.points.positions) {
    const double g =
        std::sqrt(-2.0 * std::log(1.0 - rng.uniform())) * std::cos(2.0 * std::numbers::pi * rng.uniform());
    p *= 1.0 + 0.2 * h * g;
  }
  const Accuracy a = run_and_report(s, "sphere, noise 0.2 h", 0);
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);
}

TEST(GeomNormals, FarFromOriginKeepsPrecision) {
  Samples s = sphere(20000, 4, dvec3(3.0e6, -5.0e6, 1.2e3));
  ps::estimate_normals(s.points, {});
  const Accuracy a = measure(s);
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);
}

// A small object far out: a sphere of radius 2e-5 at 1e7 (spacing 1e-13 of the coordinates, 300 ulps).
// Its estimated normals must be those of the same samples moved to the origin (the move is exact):
// before, a "coincident" test scaled by 1e-13 of the coordinates called every neighbourhood a point, and
// the crease sharpening compared distances to centroids rounded at 1e7.
TEST(GeomNormals, ASmallObjectFarOutGetsTheNormalsItGetsAtTheOrigin) {
  const dvec3 far(1e7, 1e7, 1e7);
  Samples s = sphere(6000, 5);
  for (dvec3& p : s.points.positions) p = far + 2e-5 * p;  // rounded to the doubles near 1e7
  ps::PointSet moved = s.points;
  for (dvec3& p : moved.positions) p -= far;
  ps::estimate_normals(s.points, {});
  ps::estimate_normals(moved, {});
  std::size_t differ = 0;
  for (std::size_t i = 0; i < moved.size(); ++i)
    differ += std::abs(glm::dot(glm::dvec3(s.points.normals[i]), glm::dvec3(moved.normals[i]))) < std::cos(1.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(differ, 0u) << "of " << moved.size() << " normals differ by more than a degree";
  const Accuracy a = measure(s);  // and they are right
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);
}

TEST(GeomNormals, SeparateComponentsEachOutward) {
  Samples s = sphere(5000, 5);
  Samples t = sphere(5000, 6, dvec3(10.0, 0.0, 0.0));
  s.points.append(t.points);
  s.truth.insert(s.truth.end(), t.truth.begin(), t.truth.end());
  s.outward.insert(s.outward.end(), t.outward.begin(), t.outward.end());
  s.counted.insert(s.counted.end(), t.counted.begin(), t.counted.end());
  const ps::NormalEstimationStats stats = ps::estimate_normals(s.points, {});
  EXPECT_EQ(stats.components, 2u);
  EXPECT_EQ(stats.anchored, 0u);
  EXPECT_GE(measure(s).oriented, 99.0);
}

TEST(GeomNormals, SideVotesOverruleTheRootOfEachComponent) {
  // Told from outside that the inside of the sphere is "out" (as an exterior grid would say of a
  // sphere's inner face), every component turns inwards; a side that never decides changes nothing.
  Samples s = sphere(5000, 8);
  ps::NormalEstimation params;
  params.side = [](const dvec3& p, const dvec3& n) { return glm::dot(n, p) < 0.0 ? 1 : -1; };
  const ps::NormalEstimationStats stats = ps::estimate_normals(s.points, params);
  EXPECT_EQ(stats.sided, stats.components);
  EXPECT_EQ(stats.side_flipped, stats.components) << "the outward root rule chose the other side";
  EXPECT_EQ(measure(s).oriented, 0.0);
  s.points.normals.clear();
  params.side = [](const dvec3&, const dvec3&) { return 0; };
  EXPECT_EQ(ps::estimate_normals(s.points, params).sided, 0u);
  EXPECT_GE(measure(s).oriented, 99.0);
}

TEST(GeomNormals, UpwardAndViewpointModes) {
  Samples s = sphere(5000, 7);
  ps::NormalEstimation params;
  params.orientation = ps::NormalOrientation::upward;
  ps::estimate_normals(s.points, params);
  EXPECT_GE(measure(s).oriented, 99.0);

  s.points.normals.clear();
  params.orientation = ps::NormalOrientation::toward_viewpoint;  // from the centre: all inward
  ps::estimate_normals(s.points, params);
  EXPECT_EQ(measure(s).oriented, 0.0);
}

TEST(GeomNormals, OnlyMissingKeepsGivenNormalsAndFollowsThem) {
  for (const double sign : {1.0, -1.0}) {  // anchors outward, then all inward
    Samples s = sphere(20000, 8);
    std::size_t given = 0;
    for (std::size_t i = 0; i < s.truth.size(); ++i) {
      const bool known = i % 3 == 0;
      s.points.normals.push_back(known ? glm::vec3(sign * s.truth[i]) : glm::vec3(0.0f));
      given += known;
    }
    const std::vector<glm::vec3> before = s.points.normals;
    const ps::NormalEstimationStats stats = ps::estimate_normals(s.points, {});
    EXPECT_EQ(stats.estimated, s.truth.size() - given);
    EXPECT_EQ(stats.anchored, stats.components);
    for (std::size_t i = 0; i < s.truth.size(); i += 3) ASSERT_EQ(s.points.normals[i], before[i]) << i;
    expect_unit(s.points);
    const double oriented = measure(s).oriented;
    EXPECT_GE(sign > 0 ? oriented : 100.0 - oriented, 99.0);
  }
}

TEST(GeomNormals, ReestimateAllFollowsOldSigns) {
  Samples s = sphere(5000, 9);
  for (const dvec3& t : s.truth) s.points.normals.push_back(glm::vec3(-t));  // inward, exact
  ps::NormalEstimation params;
  params.only_missing = false;
  const ps::NormalEstimationStats stats = ps::estimate_normals(s.points, params);
  EXPECT_EQ(stats.estimated, s.truth.size());
  EXPECT_EQ(measure(s).oriented, 0.0);
}

TEST(GeomNormals, DegenerateInputsGiveUnitNormals) {
  ps::PointSet one;
  one.positions = {dvec3(1, 2, 3)};
  EXPECT_EQ(ps::estimate_normals(one, {}).unreliable, 1u);
  expect_unit(one);

  ps::PointSet two;
  two.positions = {dvec3(0, 0, 0), dvec3(1, 0, 0)};
  EXPECT_EQ(ps::estimate_normals(two, {}).unreliable, 2u);
  expect_unit(two);
  for (const glm::vec3& n : two.normals) EXPECT_NEAR(n.x, 0.0f, 1e-6f);  // perpendicular to the line

  ps::PointSet same;
  same.positions.assign(50, dvec3(1e6, -2e6, 7.0));
  EXPECT_EQ(ps::estimate_normals(same, {}).unreliable, 50u);
  expect_unit(same);

  ps::PointSet line;
  for (int i = 0; i < 100; ++i) line.positions.push_back(dvec3(0.1 * i, 0.2 * i, -0.05 * i));
  EXPECT_EQ(ps::estimate_normals(line, {}).unreliable, 100u);
  expect_unit(line);
  const glm::vec3 dir = glm::normalize(glm::vec3(0.1f, 0.2f, -0.05f));
  for (const glm::vec3& n : line.normals) EXPECT_NEAR(glm::dot(n, dir), 0.0f, 1e-5f);

  // A few duplicated samples on a plane borrow their neighbours' normals.
  ps::PointSet plane;
  for (int i = 0; i < 400; ++i) plane.positions.push_back(dvec3(i % 20, i / 20, 0.0));
  plane.positions.insert(plane.positions.end(), 20, dvec3(3, 3, 0));
  ps::NormalEstimation params;
  params.k = 8;
  ps::estimate_normals(plane, params);
  expect_unit(plane);
  for (const glm::vec3& n : plane.normals) EXPECT_NEAR(std::abs(n.z), 1.0f, 1e-5f);

  ps::PointSet empty;
  EXPECT_EQ(ps::estimate_normals(empty, {}).estimated, 0u);
  EXPECT_TRUE(empty.normals.empty());
}

TEST(GeomNormals, RejectsBadArguments) {
  Samples s = sphere(10, 10);
  ps::NormalEstimation params;
  params.k = 2;
  EXPECT_THROW(ps::estimate_normals(s.points, params), std::invalid_argument);
  s.points.normals.resize(3);
  EXPECT_THROW(ps::estimate_normals(s.points, {}), std::invalid_argument);
}

TEST(GeomNormals, SameResultOnAnyThreadCount) {
  Samples s = cube(30000, 11, 0.0);
  ps::PointSet serial = s.points;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    ps::estimate_normals(serial, {});
  }
  ps::estimate_normals(s.points, {});
  ASSERT_EQ(serial.normals.size(), s.points.normals.size());
  for (std::size_t i = 0; i < serial.normals.size(); ++i)
    ASSERT_EQ(serial.normals[i], s.points.normals[i]) << i;
}

TEST(GeomNormals, MillionSamplesAccurateAndOutward) {
  Samples s = sphere(1000000, 12);
  const ps::NormalEstimationStats stats = ps::estimate_normals(s.points, {});
  const Accuracy a = measure(s);
  std::cout << std::fixed << std::setprecision(2) << "  1M sphere samples: within 10 deg " << a.within
            << "%, outward " << a.oriented << "%, components " << stats.components << "\n";
  EXPECT_GE(a.within, 95.0);
  EXPECT_GE(a.oriented, 99.0);
}

}  // namespace
