// gen_points end to end: every surface written, re-read through ps::open_point_source, with the exact
// count, the declared attributes, points on the surface and unit normals; far offsets in double precision
// (and the float warning), noise, determinism; usage errors exit 2 and I/O failures exit 1, leaving
// neither the output nor its .partial behind.
#include "io/mesh.h"
#include "io/point_source.h"

#include "test_tmp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifndef GEN_POINTS_BINARY
#error "GEN_POINTS_BINARY is defined by tools/gen/CMakeLists.txt"
#endif

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) { return test::scratch("app_gen_" + name); }

using test::CommandResult;
using test::slurp;

CommandResult gen(const std::string& args) {
  return test::run_command(std::string(GEN_POINTS_BINARY) + " " + args, "app_gen");
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return NAN;
  return std::stod(json.substr(at + key.size() + 3));
}

PointSet generate_and_read(const std::string& name, const std::string& args, std::size_t count) {
  const std::string out = tmp(name + ".ply");
  fs::remove(out);
  const CommandResult r = gen(args + " --count " + std::to_string(count) + " -o " + out);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_number(r.out, "count"), double(count)) << r.out;
  EXPECT_EQ(json_number(r.out, "bytes"), double(fs::file_size(out))) << r.out;
  EXPECT_FALSE(fs::exists(out + ".partial"));
  auto source = open_point_source(out);
  EXPECT_EQ(source->info().format, "ply-binary-le");
  EXPECT_EQ(source->info().declared_count, count);
  PointSet p = read_all(*source);
  EXPECT_EQ(p.size(), count);
  return p;
}

void expect_unit_normals(const PointSet& p) {
  ASSERT_EQ(p.normals.size(), p.size());
  for (const glm::vec3& n : p.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-6f);
}

TEST(GenPoints, EveryProceduralSurfaceReadsBackOnItsSurface) {
  const std::size_t n = 100000;
  const PointSet sphere = generate_and_read("sphere", "--surface sphere", n);
  expect_unit_normals(sphere);
  for (std::size_t i = 0; i < sphere.size(); ++i) {
    ASSERT_NEAR(glm::length(sphere.positions[i]), 1.0, 1e-6);
    ASSERT_GT(glm::dot(glm::dvec3(sphere.normals[i]), sphere.positions[i]), 0.9999);
  }
  const PointSet torus = generate_and_read("torus", "--surface torus", n);
  expect_unit_normals(torus);
  for (const glm::dvec3& x : torus.positions) ASSERT_NEAR(std::hypot(std::hypot(x.x, x.y) - 1.0, x.z), 0.35, 1e-6);
  const PointSet terrain = generate_and_read("terrain", "--surface terrain", n);
  expect_unit_normals(terrain);
  for (std::size_t i = 0; i < terrain.size(); ++i) {
    const glm::dvec3 x = terrain.positions[i];
    ASSERT_TRUE(x.x >= 0 && x.x <= 1000 && x.y >= 0 && x.y <= 1000 && std::abs(x.z) <= 60) << i;
    ASSERT_GT(terrain.normals[i].z, 0.6f);
  }
  const PointSet city = generate_and_read("city", "--surface city --seed 5", n);
  expect_unit_normals(city);
  std::size_t up = 0, high = 0;
  for (std::size_t i = 0; i < city.size(); ++i) {
    const glm::dvec3 x = city.positions[i];
    ASSERT_TRUE(x.x >= 0 && x.x <= 1000 && x.y >= 0 && x.y <= 1000 && x.z >= 0 && x.z <= 200) << i;
    const glm::vec3 a = glm::abs(city.normals[i]);
    ASSERT_EQ(a.x + a.y + a.z, 1.0f) << "not a face axis at " << i;
    up += city.normals[i].z == 1.0f;
    high += x.z > 3.0;
  }
  EXPECT_GT(up, n / 2);       // ground and roofs
  EXPECT_GT(high, n / 20);    // roofs and upper walls
  EXPECT_LT(up, n - n / 20);  // walls
}

TEST(GenPoints, MeshSamplesLieOnFandiskWithExactCount) {
  const std::string mesh_path = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off";
  if (!fs::exists(mesh_path)) GTEST_FAIL() << mesh_path << " is missing: run tools/fetch-data.sh";
  const PointSet p = generate_and_read("fandisk", "--surface mesh:" + mesh_path + " --colors", 100003);
  expect_unit_normals(p);
  EXPECT_EQ(p.colors.size(), p.size());
  const Mesh mesh = read_mesh(mesh_path);
  Bounds box;
  for (const glm::dvec3& v : mesh.vertices) box.extend(v);
  const double slack = 1e-6 * glm::length(box.extent());
  for (const glm::dvec3& x : p.positions)
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(x[k], box.min[k] - slack);
      ASSERT_LE(x[k], box.max[k] + slack);
    }
}

TEST(GenPoints, FarOffsetKeepsDoublePrecisionAndWarnsForFloat) {
  const glm::dvec3 offset(6.4e6, 0.0, 3e6);
  const std::string args = "--surface sphere --offset 6.4e6,0,3e6 --colors";
  const PointSet exact = generate_and_read("far_double", args + " --double", 20000);
  EXPECT_EQ(exact.colors.size(), exact.size());
  for (const glm::dvec3& x : exact.positions) ASSERT_NEAR(glm::length(x - offset), 1.0, 1e-9);
  EXPECT_EQ(gen(args + " --double --count 10 -o " + tmp("far_double.ply")).err, "");

  const CommandResult warned = gen(args + " --count 10 -o " + tmp("far_float.ply"));
  EXPECT_EQ(warned.status, 0);
  EXPECT_NE(warned.err.find("warning"), std::string::npos) << warned.err;
  EXPECT_NE(warned.err.find("--double"), std::string::npos) << warned.err;
  EXPECT_EQ(gen("--surface city --count 10 -o " + tmp("near_float.ply")).err, "");
}

TEST(GenPoints, NoNormalsNoiseAndDeterminism) {
  const PointSet bare = generate_and_read("bare", "--surface torus --no-normals", 1000);
  EXPECT_FALSE(bare.has_normals());
  EXPECT_FALSE(bare.has_colors());
  EXPECT_LT(fs::file_size(tmp("bare.ply")), 1000u * 12u + 400u);

  const PointSet noisy = generate_and_read("noisy", "--surface sphere --double --noise 0.01", 50000);
  double sum2 = 0.0;
  for (const glm::dvec3& x : noisy.positions) sum2 += (glm::length(x) - 1.0) * (glm::length(x) - 1.0);
  EXPECT_NEAR(std::sqrt(sum2 / double(noisy.size())), 0.01, 0.0003);

  for (const std::string& s :
       std::vector<std::string>{"city", "mesh:" + std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off"}) {
    ASSERT_EQ(gen("--surface " + s + " --count 5000 --seed 9 --colors -o " + tmp("a.ply")).status, 0);
    ASSERT_EQ(gen("--surface " + s + " --count 5000 --seed 9 --colors -o " + tmp("b.ply")).status, 0);
    ASSERT_EQ(gen("--surface " + s + " --count 5000 --seed 10 --colors -o " + tmp("c.ply")).status, 0);
    EXPECT_EQ(slurp(tmp("a.ply")), slurp(tmp("b.ply"))) << s;
    EXPECT_NE(slurp(tmp("a.ply")), slurp(tmp("c.ply"))) << s;
  }
  EXPECT_EQ(gen("--surface sphere --count 1000 -o /dev/null").status, 0);
}

TEST(GenPoints, UsageErrorsExit2AndIoFailuresExit1LeavingNothing) {
  const std::string out = tmp("never.ply");
  fs::remove(out);
  for (const std::string& args : std::vector<std::string>{
           "", "--count 10 -o " + out, "--surface cube --count 10 -o " + out, "--surface city -o " + out,
           "--surface city --count 0 -o " + out, "--surface city --count 1.5 -o " + out,
           "--surface city --count ten -o " + out, "--surface city --count 10", "--surface city --count 10 -o",
           "--surface city --count 10 -o " + out + " --offset 1,2",
           "--surface city --count 10 -o " + out + " --noise -1", "--surface city --count 10 -o " + out + " --seed -3",
           "--surface city --count 10 -o " + out + " --bogus", "--surface city --count 10 -o " + out + " --colors=yes",
           "--surface mesh: --count 10 -o " + out, "--surface city --count 10 --count 20 -o " + out,
           "stray --surface city --count 10 -o " + out}) {
    const CommandResult r = gen(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("gen_points:"), std::string::npos) << args;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  const CommandResult help = gen("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("usage: gen_points"), std::string::npos);

  const std::string missing_dir = tmp("no_such_dir") + "/x.ply";
  const CommandResult no_dir = gen("--surface city --count 10 -o " + missing_dir);
  EXPECT_EQ(no_dir.status, 1) << no_dir.err;
  EXPECT_FALSE(fs::exists(missing_dir + ".partial"));

  const CommandResult full = gen("--surface city --count 100000 -o /dev/full");  // ENOSPC on every write
  EXPECT_EQ(full.status, 1) << full.err;

  const std::string dir = tmp("a_directory");
  fs::create_directories(dir);
  const CommandResult into_dir = gen("--surface city --count 10 -o " + dir);
  EXPECT_EQ(into_dir.status, 1) << into_dir.err;
  EXPECT_FALSE(fs::exists(dir + ".partial"));
  EXPECT_TRUE(fs::is_directory(dir));

  const CommandResult no_mesh = gen("--surface mesh:" + tmp("missing.off") + " --count 10 -o " + out);
  EXPECT_EQ(no_mesh.status, 1) << no_mesh.err;
  EXPECT_NE(no_mesh.err.find("missing.off"), std::string::npos) << no_mesh.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

}  // namespace
}  // namespace ps
