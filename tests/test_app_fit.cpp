// `phongsplat fit` end to end on real data from Debian's libcgal-demo: the written splat PLY covers
// every input sample within epsilon, fandisk's creases are clip-lined, bad input fails cleanly.
#include "geom/analytic_surfaces.h"
#include "geom/kdtree.h"
#include "io/mesh.h"
#include "io/point_source.h"
#include "io/splat_ply.h"
#include "io/store_format.h"

#include "splat_oracle.h"
#include "test_tmp.h"
#include "xyz_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string data(const std::string& rel) {
  const std::string p = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/" + rel;
  if (!fs::exists(p)) ADD_FAILURE() << p << " is missing: run tools/fetch-data.sh";
  return p;
}

std::string tmp(const std::string& name) { return test::scratch("app_fit_" + name); }

using test::CommandResult;

CommandResult run(const std::string& args) {
  return test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "app_fit");
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return NAN;
  return std::stod(json.substr(at + key.size() + 3));
}

// For every sample: some splat within eps of it (plane distance) whose clipped ellipse contains it, by
// Splat::covers and (`oracle`) by the independent judge of splat_oracle.h, which reads the splat's fields
// only.
std::size_t uncovered(const PointSet& pts, const std::vector<Splat>& splats, double eps, bool oracle = false) {
  std::vector<glm::dvec3> centers;
  double reach = 0.0;
  for (const Splat& s : splats) centers.push_back(s.center), reach = std::max({reach, s.radius_u(), s.radius_v()});
  const KdTree tree(centers);
  std::vector<Neighbor> nb;
  std::size_t missing = 0;
  for (const auto& p : pts.positions) {
    tree.radius(p, reach * 1.001, nb);
    bool ok = false;
    for (const Neighbor& n : nb) {
      const Splat& s = splats[n.index];
      // float storage of the axes: allow 1e-6 of the splat's size on top of epsilon
      const double tol = eps + 1e-6 * s.radius_u();
      if (oracle ? test::oracle_covers(s, p, tol, 1e-5) : std::abs(s.plane_distance(p)) <= tol && s.covers(p, 1e-5)) {
        ok = true;
        break;
      }
    }
    missing += !ok;
  }
  return missing;
}

TEST(FitCommand, FandiskEverySampleCoveredAndCreasesClipLined) {
  const std::string in = data("data/meshes/fandisk.off"), out = tmp("fandisk.ply");
  const CommandResult r = run("fit " + in + " -o " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  std::cout << r.out;
  const double eps = json_number(r.out, "epsilon");
  ASSERT_GT(eps, 0.0);
  const std::vector<Splat> splats = read_splat_ply(out);
  EXPECT_EQ(double(splats.size()), json_number(r.out, "splats_written"));

  // The same samples the command drew (default sampling: 100000 samples, seed 1).
  auto source = open_point_source(in, MeshSampling{});
  const PointSet pts = read_all(*source);
  ASSERT_EQ(pts.size(), 100000u);
  EXPECT_EQ(uncovered(pts, splats, eps), 0u);
  EXPECT_EQ(uncovered(pts, splats, eps, true), 0u) << "by the oracle";

  // Sharp edges of the mesh (dihedral angle above the 40-degree crease angle): points along them.
  const Mesh mesh = read_mesh(in);
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<glm::dvec3>> edge_faces;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 n = glm::normalize(glm::cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                                   mesh.vertices[t[2]] - mesh.vertices[t[0]]));
    for (int k = 0; k < 3; ++k) {
      const auto a = t[k], b = t[(k + 1) % 3];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(n);
    }
  }
  std::vector<glm::dvec3> edge_points;
  for (const auto& [e, normals] : edge_faces)
    if (normals.size() == 2 && glm::dot(normals[0], normals[1]) < std::cos(40.0 * std::numbers::pi / 180.0))
      for (int k = 1; k < 4; ++k)
        edge_points.push_back(mesh.vertices[e.first] + (k / 4.0) * (mesh.vertices[e.second] - mesh.vertices[e.first]));
  ASSERT_GT(edge_points.size(), 100u);

  // Splats whose footprint reaches over a sharp edge must be clipped there.
  std::vector<bool> at_edge(splats.size(), false);
  std::vector<glm::dvec3> centers;
  double reach = 0.0;
  for (const Splat& s : splats) centers.push_back(s.center), reach = std::max(reach, s.radius_u());
  const KdTree tree(centers);
  std::vector<Neighbor> nb;
  for (const auto& p : edge_points) {
    tree.radius(p, reach, nb);
    for (const Neighbor& n : nb) {
      const Splat& s = splats[n.index];
      const glm::dvec2 uv = s.params(p);
      if (std::abs(s.plane_distance(p)) <= eps && glm::dot(uv, uv) < 0.8) at_edge[n.index] = true;
    }
  }
  std::size_t edge_splats = 0, clipped = 0;
  for (std::size_t i = 0; i < splats.size(); ++i)
    if (at_edge[i]) ++edge_splats, clipped += splats[i].clip_count() > 0;
  std::cout << "fandisk: " << edge_splats << " splats reach over a sharp edge, " << clipped << " of them clipped\n";
  ASSERT_GT(edge_splats, 50u);
  EXPECT_GE(double(clipped), 0.9 * double(edge_splats));
}

TEST(FitCommand, BuildingPointSetEverySampleCovered) {
  const std::string in = data("data/points_3/building.ply"), out = tmp("building.ply");
  const CommandResult r = run("fit " + in + " -o " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  std::cout << r.out;
  const double eps = json_number(r.out, "epsilon");
  const std::vector<Splat> splats = read_splat_ply(out);
  auto source = open_point_source(in);
  const PointSet pts = read_all(*source);
  ASSERT_EQ(pts.size(), 100000u);
  EXPECT_EQ(uncovered(pts, splats, eps), 0u);
  EXPECT_EQ(uncovered(pts, splats, eps, true), 0u) << "by the oracle";
  EXPECT_LT(splats.size(), pts.size() / 2);  // clusters of more than two samples on average
}

TEST(FitCommand, AutoEpsilonModelsTheSurfaceNotItsNoise) {
  // A gently curved height field sampled on a 0.1 grid, no normals, 2 cm Gaussian noise in z: a tolerance
  // below the noise models the noise (a splat every few samples); auto reads the noise and the spacing and
  // (the default) fits at least 10 samples per splat, every sample still covered.
  const std::string in = tmp("noisy_field.xyz"), out = tmp("noisy_field.ply");
  test::write_noisy_height_field(in, 150, 0.02, 3);
  const CommandResult r = run("fit " + in + " -o " + out + " --epsilon auto --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  std::cout << r.out;
  EXPECT_NE(r.out.find("\"epsilon_source\":\"auto\""), std::string::npos);
  EXPECT_NEAR(json_number(r.out, "noise"), 0.02, 0.005);
  EXPECT_NEAR(json_number(r.out, "spacing"), 0.1, 0.02);
  EXPECT_LE(json_number(r.out, "splats_per_sample"), 0.1);
  const double eps = json_number(r.out, "epsilon");
  EXPECT_GE(eps, 3.0 * 0.02 * 0.75);
  auto source = open_point_source(in);
  {
    const PointSet samples = read_all(*source);
    const std::vector<Splat> splats = read_splat_ply(out);
    EXPECT_EQ(uncovered(samples, splats, eps), 0u);
    EXPECT_EQ(uncovered(samples, splats, eps, true), 0u) << "by the oracle";
  }
  // A tolerance of the noise itself (2 cm, the old default of 1e-3 of the diagonal): far more splats.
  const CommandResult d = run("fit " + in + " -o " + out + " --epsilon 0.02 --quiet");
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_NE(d.out.find("\"epsilon_source\":\"given\""), std::string::npos);
  EXPECT_GT(json_number(d.out, "splats_per_sample"), 2.0 * json_number(r.out, "splats_per_sample"));
  // Leaving --epsilon out is auto.
  const CommandResult plain = run("fit " + in + " -o " + out + " --quiet");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("\"epsilon_source\":\"auto\""), std::string::npos);
  EXPECT_EQ(json_number(plain.out, "splats_written"), json_number(r.out, "splats_written"));
  EXPECT_EQ(run("fit " + in + " -o " + out + " --epsilon automatic").status, 2);
}

TEST(FitCommand, BadInputFailsWithFileAndOffsetAndLeavesNoOutput) {
  const std::string bad = tmp("truncated.ply"), out = tmp("never.ply");
  {
    std::ofstream f(bad, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n";
    const float xyz[6] = {0, 0, 0, 1, 1, 1};
    f.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  }
  fs::remove(out);
  const CommandResult r = run("fit " + bad + " -o " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("byte"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));

  const CommandResult usage = run("fit");
  EXPECT_EQ(usage.status, 2);
  EXPECT_NE(usage.err.find("--help"), std::string::npos);
  const CommandResult help = run("fit --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--epsilon"), std::string::npos);
  const CommandResult unknown = run("fit " + bad + " -o " + out + " --bogus 3");
  EXPECT_EQ(unknown.status, 2);
}

TEST(SplatPly, RoundTripKeepsDoublePrecisionCentresFarFromTheOrigin) {
  std::vector<Splat> splats(3);
  splats[0].center = {6378137.123456, -1234567.654321, 3000000.5};
  splats[0].axis_u = {0.5f, 0, 0};
  splats[0].axis_v = {0, 0.25f, 0};
  splats[0].alpha = 0.125f;
  splats[0].color = {1, 2, 3};
  splats[0].clip[0] = {0.6f, 0.8f, 0.1f};
  splats[1].center = {1, 2, 3};
  splats[2].center = {-1e-3, 5e-4, 0};
  const std::string path = tmp("roundtrip.ply");
  write_splat_ply(path, splats);
  const std::vector<Splat> back = read_splat_ply(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_LT(glm::length(back[0].center - splats[0].center), 1e-6);  // float alone would be ~0.25 m off
  EXPECT_EQ(back[0].axis_u, splats[0].axis_u);
  EXPECT_EQ(back[0].alpha, 0.125f);
  EXPECT_EQ(back[0].color, glm::u8vec3(1, 2, 3));
  EXPECT_EQ(back[0].clip[0].c, 0.1f);
  EXPECT_FALSE(back[0].clip[1].active());
  EXPECT_LT(glm::length(back[2].center - splats[2].center), 1e-15);
}

TEST(SplatPly, TheSamplesBoundsTravelInAHeaderComment) {
  std::vector<Splat> splats(1);
  splats[0].center = {1, 2, 3};
  Bounds given;
  given.extend({-0.1, 0.2, 1e-17});
  given.extend({6378137.123456789, 2.5, 3.25});
  const std::string with = tmp("with_bounds.ply"), without = tmp("without_bounds.ply");
  write_splat_ply(with, splats, &given);
  write_splat_ply(without, splats);
  Bounds back;
  ASSERT_EQ(read_splat_ply(with, &back).size(), 1u);
  EXPECT_EQ(back.min, given.min);  // %.17g: every double exactly
  EXPECT_EQ(back.max, given.max);
  read_splat_ply(without, &back);
  EXPECT_TRUE(back.empty());
  // A foreign or malformed bounds comment is ignored, not an error.
  const std::string foreign = tmp("foreign_bounds.ply");
  {
    std::ifstream in(with, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const std::size_t at = bytes.find("comment bounds ");
    ASSERT_NE(at, std::string::npos);
    bytes.insert(at, "comment bounds of the survey: block 7\ncomment bounds 1 1 1 0 0 0\n");
    std::ofstream(foreign, std::ios::binary) << bytes;
  }
  ASSERT_EQ(read_splat_ply(foreign, &back).size(), 1u);
  EXPECT_EQ(back.min, given.min);
  EXPECT_EQ(back.max, given.max);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

// RMS angle (degrees) between each splat's centre normal and the unit sphere's radial direction there: the
// analytic truth, independent of the fitter.
double rms_angle_to_sphere(const std::vector<Splat>& splats) {
  double sum = 0.0;
  for (const Splat& s : splats) {
    const double c = std::abs(glm::dot(glm::normalize(glm::dvec3(s.normal)), glm::normalize(s.center)));
    const double a = std::acos(std::min(c, 1.0)) * 180.0 / std::numbers::pi;
    sum += a * a;
  }
  return std::sqrt(sum / double(splats.size()));
}

TEST(FitCommand, AutoCreaseAngleTellsNoisyNormalsFromCreases) {
  // 30k samples of the unit sphere moved along the normal by Gaussian noise about the sample spacing, no
  // normals: the estimated normals are so noisy that a fixed 40-degree crease test sees creases everywhere
  // on a surface that has none. Auto reads the angle between neighbouring normals and raises the crease
  // angle: few clip lines, fewer splats, and splat normals no farther from the true ones.
  const std::string in = tmp("noisy_sphere.xyz"), out = tmp("noisy_sphere.ply"), fixed = tmp("noisy_sphere40.ply");
  test::write_noisy_sphere(in);
  const CommandResult a = run("fit " + in + " -o " + out + " --quiet");
  ASSERT_EQ(a.status, 0) << a.err;
  std::cout << a.out;
  const CommandResult f = run("fit " + in + " -o " + fixed + " --crease-angle 40 --quiet");
  ASSERT_EQ(f.status, 0) << f.err;
  std::cout << f.out;
  EXPECT_NE(a.out.find("\"crease_source\":\"auto\""), std::string::npos);
  EXPECT_NE(f.out.find("\"crease_source\":\"given\""), std::string::npos);
  EXPECT_GT(json_number(a.out, "crease_angle"), 40.0);
  const double auto_clipped = json_number(a.out, "clip_lined_splats") / json_number(a.out, "splats_written");
  const double fixed_clipped = json_number(f.out, "clip_lined_splats") / json_number(f.out, "splats_written");
  EXPECT_GT(fixed_clipped, 0.1);
  EXPECT_LT(auto_clipped, 0.1);
  EXPECT_LT(auto_clipped, fixed_clipped / 3.0);
  EXPECT_LT(json_number(a.out, "splats_written"), json_number(f.out, "splats_written"));
  const std::vector<Splat> sa = read_splat_ply(out), sf = read_splat_ply(fixed);
  std::cout << "RMS angle to the sphere's normal: auto " << rms_angle_to_sphere(sa) << ", 40 degrees "
            << rms_angle_to_sphere(sf) << "\n";
  EXPECT_LE(rms_angle_to_sphere(sa), rms_angle_to_sphere(sf));
  auto source = open_point_source(in);
  const PointSet samples = read_all(*source);
  EXPECT_EQ(uncovered(samples, sa, json_number(a.out, "epsilon")), 0u);
  EXPECT_EQ(uncovered(samples, sa, json_number(a.out, "epsilon"), true), 0u) << "by the oracle";
}

TEST(FitCommand, AutoCreaseAngleKeepsTheCreasesOfCleanData) {
  // fandisk's normals are exact: auto stays at 40 degrees and the fit is the fixed-angle fit, byte for byte.
  const std::string in = data("data/meshes/fandisk.off"), out = tmp("fandisk_auto.ply"), fixed = tmp("fandisk_40.ply");
  const CommandResult a = run("fit " + in + " -o " + out + " --samples 30000 --quiet");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(run("fit " + in + " -o " + fixed + " --samples 30000 --crease-angle 40 --quiet").status, 0);
  EXPECT_EQ(json_number(a.out, "crease_angle"), 40.0);
  EXPECT_GT(json_number(a.out, "clip_lined_splats"), 0.0);
  EXPECT_EQ(read_file_bytes(out), read_file_bytes(fixed));
  EXPECT_EQ(run("fit " + in + " -o " + out + " --crease-angle sharp").status, 2);
}

}  // namespace
}  // namespace ps
