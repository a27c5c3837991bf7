// Inputs at the extremes through `phongsplat build` (and `verify`): empty files, a single point, a million
// identical points, points on a line or a plane, coordinates of 1e300, a PLY whose header promises more
// than it holds. Each is either a clear error (exit 1, the file and the reason named) or a store that
// verifies and covers its samples.
#include "io/store_reader.h"

#include "test_tmp.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) { return test::scratch_for_test(name); }

test::CommandResult phongsplat(const std::string& args) {
  return test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "extremes");
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = tmp(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// `count` points p(i), one per line, as XYZ.
template <class F>
std::string write_points(const std::string& name, std::size_t count, F p) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < count; ++i) {
    const auto [x, y, z] = p(i);
    out << x << ' ' << y << ' ' << z << '\n';
  }
  return write_text(name, out.str());
}

struct Built {
  test::CommandResult result;
  std::string store;
};

Built build(const std::string& input, const std::string& options) {
  const std::string store = tmp("store");
  fs::remove_all(store);
  fs::remove_all(store + ".building");
  return {phongsplat("build " + input + " -o " + store + " --quiet --memory 64M " + options), store};
}

// A clear error: exit 1, the message names `file` and says `why`, and no store was left; nor, for an error
// found before the build's plan is written (`before_plan`: the scan's and the count's), its work folder.
void expect_clear_error(const Built& b, const std::string& file, const std::string& why, bool before_plan = true) {
  EXPECT_EQ(b.result.status, 1) << b.result.err;
  EXPECT_NE(b.result.err.find(file), std::string::npos) << "the message names " << file << ": " << b.result.err;
  EXPECT_NE(b.result.err.find(why), std::string::npos) << "the message says '" << why << "': " << b.result.err;
  EXPECT_EQ(b.result.err.find("terminate"), std::string::npos) << b.result.err;
  EXPECT_FALSE(fs::exists(b.store)) << "a failed build left a store";
  if (before_plan) {
    EXPECT_FALSE(fs::exists(b.store + ".building")) << "a build that failed before its plan left its work folder";
  }
}

// A store that verifies, holds `points` samples and at least one splat per level, all finite (verify).
Store expect_store(const Built& b, std::uint64_t points) {
  EXPECT_EQ(b.result.status, 0) << b.result.err;
  const test::CommandResult v = phongsplat("verify " + b.store + " --quiet");
  EXPECT_EQ(v.status, 0) << v.out << v.err;
  Store s(b.store);
  EXPECT_EQ(s.meta()["counts"]["points"].whole(0, ~0ull), points);
  EXPECT_GE(s.meta()["counts"]["splats"].whole(0, ~0ull), 1u);
  return s;
}

// Every sample lies within `epsilon` of the plane of some finest-level splat whose ellipse holds its
// projection: the ellipse test written out here from the splat's stored axes, not Splat::covers.
std::size_t uncovered(const Store& store, const std::vector<glm::dvec3>& samples, double epsilon) {
  std::vector<Splat> leaves;
  for (std::size_t i = 0; i < store.nodes().size(); ++i)
    if (store.nodes()[i].is_leaf()) {
      const std::vector<Splat> s = store.read_splats(store.nodes()[i]);
      leaves.insert(leaves.end(), s.begin(), s.end());
    }
  std::size_t missed = 0;
  for (const glm::dvec3& p : samples) {
    bool hit = false;
    for (const Splat& s : leaves) {
      const glm::dvec3 d = p - s.center;
      const glm::dvec3 u = glm::dvec3(s.axis_u), v = glm::dvec3(s.axis_v);  // axes scaled by the radii
      const glm::dvec3 n = glm::normalize(glm::cross(u, v));
      if (std::abs(glm::dot(d, n)) > epsilon * (1.0 + 1e-4)) continue;
      const double a = glm::dot(d, u) / glm::dot(u, u), c = glm::dot(d, v) / glm::dot(v, v);
      if (a * a + c * c <= 1.0 + 1e-4) {
        hit = true;
        break;
      }
    }
    missed += !hit;
  }
  return missed;
}

TEST(Extremes, EmptyFilesAreClearErrors) {
  const std::string xyz = write_text("empty.xyz", "");
  expect_clear_error(build(xyz, "--epsilon 0.1"), xyz, "holds no usable samples");
  const std::string ply = write_text("empty.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                                  "property float y\nproperty float z\nend_header\n");
  expect_clear_error(build(ply, "--epsilon 0.1"), ply, "holds no usable samples");
  const std::string nothing = write_text("zero_bytes.ply", "");
  expect_clear_error(build(nothing, "--epsilon 0.1"), nothing, "ply");
}

TEST(Extremes, ASinglePointIsOneSplatOrAskedForItsEpsilon) {
  const std::string one = write_points("one.xyz", 1, [](std::size_t) { return std::tuple{1.5, -2.0, 3.25}; });
  const Built given = build(one, "--epsilon 0.1");
  const Store s = expect_store(given, 1);
  EXPECT_EQ(uncovered(s, {{1.5, -2.0, 3.25}}, 0.1), 0u);
  // Without --epsilon there is no spacing to measure it from: say so.
  // (Measured from the distributed chunks: after the plan, whose work folder --resume could reuse.)
  expect_clear_error(build(one, ""), "--epsilon", "no spacing", false);
}

TEST(Extremes, AMillionIdenticalPointsAreAClearError) {
  // No cell of the count grid can be split below a chunk's capacity: the build says why and what to do
  // instead of failing later (or, given the memory, spending quadratic time among coincident neighbours).
  const std::string same = write_points("same.xyz", 1000000, [](std::size_t) { return std::tuple{7.0, 7.0, 7.0}; });
  expect_clear_error(build(same, "--epsilon 0.01"), "1000000 samples", "remove repeated samples");
}

TEST(Extremes, PointsOnALineBuildAndAreCovered) {
  std::vector<glm::dvec3> pts;
  for (int i = 0; i < 20000; ++i) pts.push_back({0.3 + 1e-4 * i, 0.5 + 2e-4 * i, -1.0 + 0.5e-4 * i});
  const std::string line = write_points("line.xyz", pts.size(), [&](std::size_t i) {
    return std::tuple{pts[i].x, pts[i].y, pts[i].z};
  });
  const Store s = expect_store(build(line, "--epsilon 1e-3"), pts.size());
  std::vector<glm::dvec3> every_50th;
  for (std::size_t i = 0; i < pts.size(); i += 50) every_50th.push_back(pts[i]);
  EXPECT_EQ(uncovered(s, every_50th, 1e-3), 0u);
}

TEST(Extremes, PointsOnAPlaneBuildAndAreCovered) {
  std::vector<glm::dvec3> pts;
  for (int i = 0; i < 150; ++i)
    for (int j = 0; j < 150; ++j) pts.push_back({i / 150.0, j / 150.0, 2.0});
  const std::string plane = write_points("plane.xyz", pts.size(), [&](std::size_t i) {
    return std::tuple{pts[i].x, pts[i].y, pts[i].z};
  });
  const Store s = expect_store(build(plane, ""), pts.size());  // auto epsilon: spacing 1/150
  const double eps = s.meta()["parameters"]["epsilon"].number();
  EXPECT_GT(eps, 0.0);
  std::vector<glm::dvec3> some;
  for (std::size_t i = 0; i < pts.size(); i += 37) some.push_back(pts[i]);
  EXPECT_EQ(uncovered(s, some, eps), 0u);
}

TEST(Extremes, ATorusTenMillionUnitsOutVerifiesIntact) {
  // Coordinates of 1e7 (a UTM northing in metres): the builder bounds each node in the cube's own frame
  // and verify decoded at the store's origin, where a splat's extent and its node's bound each round by an
  // ulp of 1e7 (2e-9): a fresh store of this torus verified with 2 "damaged" nodes.
  const double R = 1.0, r = 0.35, off = 1e7;
  const std::string torus = write_points("torus.xyz", 40000, [&](std::size_t i) {
    const double t = 2.0 * M_PI * double(i % 200) / 200.0 + 0.013 * double(i / 200), p = 2.0 * M_PI * double(i / 200) / 200.0;
    return std::tuple{off + (R + r * std::cos(t)) * std::cos(p), off + (R + r * std::cos(t)) * std::sin(p),
                      off + r * std::sin(t)};
  });
  expect_store(build(torus, "--threads 1"), 40000);
}

TEST(Extremes, CoordinatesOf1e300AreAClearError) {
  const std::string far = write_points("far.xyz", 1000, [](std::size_t i) {
    return std::tuple{1e300 * (1.0 + 1e-3 * double(i % 10)), 1e300 * (1.0 + 1e-3 * double(i / 10 % 10)), 1e300};
  });
  expect_clear_error(build(far, "--epsilon 1e297"), far, "coordinates");
  // fit and render: one coordinate beyond float's range would be an infinity in the splat file.
  const std::string outlier = write_points("outlier.xyz", 1000, [](std::size_t i) {
    return std::tuple{i == 500 ? 1e39 : double(i % 10), double(i / 10 % 10), double(i / 100)};
  });
  const std::string splats = tmp("outlier_splats.ply");
  const test::CommandResult fit = phongsplat("fit " + outlier + " -o " + splats + " --epsilon 0.1");
  EXPECT_EQ(fit.status, 1) << fit.err;
  EXPECT_NE(fit.err.find(outlier), std::string::npos) << fit.err;
  EXPECT_NE(fit.err.find("within 1e30"), std::string::npos) << fit.err;
  EXPECT_FALSE(fs::exists(splats));
  const test::CommandResult render = phongsplat("render " + far + " -o " + tmp("far.png"));
  EXPECT_EQ(render.status, 1) << render.err;
  EXPECT_NE(render.err.find("within 1e30"), std::string::npos) << "not a camera error: " << render.err;
}

TEST(Extremes, APlyPromisingMoreThanItHoldsIsAClearError) {
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n0 0 0\n1 0 0\n";
  const std::string path = write_text("short.ply", ply);
  expect_clear_error(build(path, "--epsilon 0.1"), path, "ends after 2 of 100");
}

}  // namespace
}  // namespace ps
