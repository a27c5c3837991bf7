// `phongsplat build`, `info` and `export` end to end: SIGKILL at random moments never leaves an openable
// store and --resume then finishes it identically; threads do not change the bytes; folders of tiles and
// mixed formats build into one store.
#include "geom/analytic_surfaces.h"
#include "io/input_error.h"
#include "io/point_source.h"
#include "io/store_format.h"
#include "io/splat_ply.h"
#include "io/store_reader.h"

#include "las_fixture.h"
#include "splat_oracle.h"
#include "test_tmp.h"
#include "xyz_fixture.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <functional>
#include <iostream>
#include <map>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) { return test::scratch("app_build_" + name); }

int run(const std::string& args) {
  return test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "app_build").status;
}

std::map<std::string, std::string> files_of(const std::string& dir) { return test::store_files(dir); }

const std::string& input() {
  static const std::string path = [] {
    const std::string p = tmp("sphere.xyz");
    test::write_xyz(p, sample_analytic(AnalyticSurface::sphere, 120000, 5));
    return p;
  }();
  return path;
}

const std::string kArgs = " --memory 16M --epsilon 2e-3 --quiet";

TEST(BuildCommand, ForceReplacesStoresAndNothingElse) {
  // --force replaced whatever -o named: a user's folder, or the input itself (the build then deleted it).
  const std::string dir = test::scratch_for_test("force");
  fs::remove_all(dir);
  fs::create_directories(dir + "/notes");
  const std::string xyz = dir + "/in.xyz", note = dir + "/notes/keep.txt";
  test::write_xyz(xyz, sample_analytic(AnalyticSurface::sphere, 3000, 2));
  std::ofstream(note) << "mine\n";
  const std::string small = " --memory 16M --epsilon 0.01 --quiet --force";
  auto fails = [&](const std::string& args, const std::string& message) {
    const auto r = test::run_command(std::string(PHONGSPLAT_BINARY) + " build " + args + small, "force");
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  };
  fails(xyz + " -o " + dir + "/notes", "is not a phongsplat store");
  EXPECT_EQ(test::slurp(note), "mine\n");
  fails(xyz + " -o " + xyz, "is or holds the input");
  fails(dir + " -o " + dir, "is or holds the input");
  fails(xyz + " -o " + dir + "/../" + fs::path(dir).filename().string(), "is or holds the input");
  EXPECT_TRUE(fs::is_regular_file(xyz));
  EXPECT_EQ(test::slurp(note), "mine\n");
  // A store, or an empty folder, is replaced.
  fs::create_directories(dir + "/empty");
  EXPECT_EQ(run("build " + xyz + " -o " + dir + "/empty" + small), 0);
  EXPECT_EQ(run("build " + xyz + " -o " + dir + "/empty" + small), 0);
  EXPECT_TRUE(fs::exists(dir + "/empty/meta.json"));
}

TEST(PointSet, DropDuplicatePositionsKeepsTheFirstOfEach) {
  PointSet p;
  p.positions = {{1, 2, 3}, {0.0, 0, 0}, {1, 2, 3}, {-0.0, 0, 0}, {1, 2, 3.0000000000000004}, {0, 0, 0}};
  p.colors = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {4, 4, 4}, {5, 5, 5}, {6, 6, 6}};
  EXPECT_EQ(drop_duplicate_positions(p), 3u);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.positions[0], glm::dvec3(1, 2, 3));
  EXPECT_EQ(p.positions[1], glm::dvec3(0, 0, 0));
  EXPECT_EQ(p.positions[2], glm::dvec3(1, 2, 3.0000000000000004));  // one ulp away: another position
  EXPECT_EQ(p.colors[0], glm::u8vec3(1));
  EXPECT_EQ(p.colors[1], glm::u8vec3(2));
  EXPECT_EQ(p.colors[2], glm::u8vec3(5));
}

TEST(BuildCommand, EverySampleTwiceFitsAndBuildsAsOnce) {
  // Each sample of a sphere twice (merged scans repeat points): the k-NN graphs folded onto half as many
  // distinct points, and `fit` gave half the automatic epsilon, 527 splats instead of 251 and holes (28
  // boundary clip lines on a closed sphere). Both fit and build now drop the repeats first.
  const std::string dir = test::scratch_for_test("twice");
  fs::create_directories(dir);
  const PointSet once = sample_analytic(AnalyticSurface::sphere, 3000, 9);
  PointSet twice;
  for (std::size_t i = 0; i < once.size(); ++i)
    for (int r = 0; r < 2; ++r) twice.positions.push_back(once.positions[i]), twice.normals.push_back(once.normals[i]);
  test::write_xyz(dir + "/once.xyz", once);
  test::write_xyz(dir + "/twice.xyz", twice);
  for (const char* name : {"once", "twice"}) {
    ASSERT_EQ(run(std::string("fit ") + dir + "/" + name + ".xyz -o " + dir + "/" + name + ".ply --quiet"), 0);
    ASSERT_EQ(run(std::string("build ") + dir + "/" + name + ".xyz -o " + dir + "/" + name + ".store --memory 16M --quiet --force"), 0);
  }
  EXPECT_EQ(test::slurp(dir + "/once.ply"), test::slurp(dir + "/twice.ply"));
  auto a = files_of(dir + "/once.store"), b = files_of(dir + "/twice.store");
  a.erase("meta.json"), b.erase("meta.json");
  EXPECT_TRUE(a == b) << "the stores differ beyond meta.json";
}

TEST(BuildCommand, ThreadsDoNotChangeTheStore) {
  const std::string a = tmp("t1.store"), b = tmp("t2.store");
  ASSERT_EQ(run("build " + input() + " -o " + a + kArgs + " --threads 1 --force"), 0);
  ASSERT_EQ(run("build " + input() + " -o " + b + kArgs + " --threads 2 --force"), 0);
  const auto fa = files_of(a);
  EXPECT_GT(fa.size(), 4u);
  EXPECT_TRUE(fa == files_of(b)) << "--threads 1 and --threads 2 stores differ";
}

using test::count_files;

// Runs `cmd` and sends it SIGKILL once `reached()` holds; false when it exited before that.
bool killed_when(const std::string& cmd, const std::function<bool()>& reached) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " 2>/dev/null >/dev/null").c_str(), nullptr);
    _exit(127);
  }
  int status = 0;
  while (!reached()) {
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return !WIFEXITED(status);
}

TEST(BuildCommand, KilledBuildsNeverOpenAndResumeFinishesThemIdentically) {
  const std::string reference = tmp("reference.store"), store = tmp("killed.store"), work = store + ".building";
  ASSERT_EQ(run("build " + input() + " -o " + reference + kArgs + " --force"), 0);
  const auto expected = files_of(reference);
  // SIGKILL at moments spread over the build, recognised by what the build has written so far (no timing):
  // while distributing, right after the plan, with some chunks done, while indexing and at the very end.
  const std::vector<std::pair<const char*, std::function<bool()>>> moments = {
      {"distributing", [&] { return count_files(work + "/points", ".raw") > 0; }},
      {"planned", [&] { return fs::exists(work + "/plan.json"); }},
      {"some chunks done", [&] { return count_files(work + "/chunks", ".nodes") >= 3; }},
      {"most chunks done", [&] { return count_files(work + "/chunks", ".nodes") >= 8; }},
      {"indexed", [&] { return fs::exists(work + "/hierarchy.bin"); }},
  };
  int interrupted = 0;
  for (const auto& [name, reached] : moments) {
    fs::remove_all(store);
    fs::remove_all(work);
    const std::string cmd = std::string(PHONGSPLAT_BINARY) + " build " + input() + " -o " + store + kArgs;
    if (!killed_when(cmd, reached)) continue;  // finished before that moment: nothing to check
    ++interrupted;
    EXPECT_THROW(Store s(store), InputError) << "an interrupted build opened as a store (killed " << name << ")";
    EXPECT_EQ(run("verify " + store + " --quiet"), 1) << "verify passed an interrupted build (killed " << name << ")";
    ASSERT_EQ(run("build " + input() + " -o " + store + kArgs + " --resume"), 0) << "resume after kill " << name;
    EXPECT_TRUE(files_of(store) == expected) << "resumed store differs from the uninterrupted one (killed " << name << ")";
    EXPECT_EQ(run("verify " + store + " --quiet"), 0) << "the resumed store does not verify (killed " << name << ")";
  }
  std::cout << interrupted << " of " << moments.size() << " builds were killed mid-way\n";
  EXPECT_GE(interrupted, 3);
}

TEST(BuildCommand, FolderOfMixedTilesBuildsIntoOneStoreAndExportsLevels) {
  const std::string dir = tmp("tiles");
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Three tiles of one surface in two formats.
  const PointSet s = sample_analytic(AnalyticSurface::torus, 30000, 9);
  for (int t = 0; t < 3; ++t) {
    std::ofstream f(dir + "/tile" + std::to_string(t) + (t == 2 ? ".pwn" : ".xyz"));
    f.precision(17);
    for (std::size_t i = std::size_t(t); i < s.size(); i += 3)
      f << s.positions[i].x << ' ' << s.positions[i].y << ' ' << s.positions[i].z << ' ' << s.normals[i].x << ' '
        << s.normals[i].y << ' ' << s.normals[i].z << '\n';
  }
  const std::string store = tmp("tiles.store");
  ASSERT_EQ(run("build " + dir + " -o " + store + kArgs + " --force"), 0);
  const Store st(store);
  EXPECT_EQ(st.meta()["counts"]["points"].number(), 30000.0);
  EXPECT_EQ(st.meta()["inputs"].size(), 3u);
  ASSERT_EQ(run("info " + store), 0);
  EXPECT_EQ(run("verify " + store), 0);
  const std::string finest = tmp("tiles_finest.ply"), coarse = tmp("tiles_level0.ply");
  ASSERT_EQ(run("export " + store + " --level finest -o " + finest), 0);
  ASSERT_GT(st.depth(), 0);
  ASSERT_EQ(run("export " + store + " --level 0 -o " + coarse), 0);
  EXPECT_GT(read_splat_ply(finest).size(), read_splat_ply(coarse).size());
  EXPECT_EQ(run("export " + store + " --level 99 -o " + coarse), 2);
  EXPECT_EQ(run("build " + dir + " -o " + store + kArgs), 1) << "an existing store must not be overwritten silently";
  // A trailing slash names the same store (not a folder inside it).
  ASSERT_EQ(run("build " + dir + " -o " + store + "/" + kArgs + " --force"), 0);
  EXPECT_NO_THROW(Store again(store));
  EXPECT_FALSE(fs::exists(store + "/.building"));
  EXPECT_EQ(run("build " + dir + " -o " + store + kArgs + " --epsilon 0 --force"), 2);
  EXPECT_EQ(run("info " + dir), 1);
  EXPECT_EQ(run("verify " + dir), 1) << "a folder of tiles is not a store";
  EXPECT_EQ(run("verify"), 2);
  EXPECT_EQ(run("verify " + store + " " + store), 2);

  // One flipped byte in a payload: `verify --json` names that node, and only it.
  {
    std::fstream f(store + "/chunks/0.bin", std::ios::in | std::ios::out | std::ios::binary);
    char byte = 0;
    f.read(&byte, 1);
    f.seekp(0);
    f.put(char(byte ^ 0x10));
  }
  const test::CommandResult r = test::run_command(std::string(PHONGSPLAT_BINARY) + " verify --json --quiet " + store, "verify");
  EXPECT_EQ(r.status, 1);
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report.at("ok"), false);
  std::string first;  // the node whose payload starts chunks/0.bin: offset 0 with splats
  const Store flipped(store);
  for (const NodeRecord& n : flipped.nodes())
    if (n.file == 1 && n.offset == 0 && n.splat_count > 0) first = n.key.name();
  EXPECT_EQ(report.at("damaged_nodes"), nlohmann::json::array({first}));
}

TEST(BuildCommand, FolderOfLasTilesBuildsIntoOneStoreWithColoursAndEstimatedNormals) {
  // An aerial survey comes as LAS tiles without normals: four tiles of a unit sphere (one per quadrant
  // of x, y), 1 mm integer coordinates, one RGB colour for all (format 2, 16-bit colour as LAS stores it).
  const std::string dir = tmp("las_tiles");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const PointSet s = sample_analytic(AnalyticSurface::sphere, 24000, 12);
  std::vector<test::LasPoint> tiles[4];
  for (std::size_t i = 0; i < s.size(); ++i) {
    const glm::dvec3& p = s.positions[i];
    const glm::ivec3 q(glm::round(p * 1000.0));
    tiles[(p.x >= 0.0 ? 1 : 0) + (p.y >= 0.0 ? 2 : 0)].push_back(
        {q.x, q.y, q.z, std::uint16_t(40 * 257), std::uint16_t(120 * 257), std::uint16_t(220 * 257)});
  }
  test::LasSpec spec;
  spec.format = 2;
  spec.record_length = 26;
  spec.scale = glm::dvec3(0.001);
  for (int t = 0; t < 4; ++t) {
    ASSERT_GT(tiles[t].size(), 1000u);
    std::ofstream(dir + "/tile" + std::to_string(t) + ".las", std::ios::binary) << test::las_bytes(spec, tiles[t]);
  }
  const std::string store = tmp("las_tiles.store"), finest = tmp("las_tiles_finest.ply");
  const test::CommandResult r = test::run_command(
      std::string(PHONGSPLAT_BINARY) + " build " + dir + " -o " + store + kArgs + " --force", "app_build_las");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"normals_estimated\":24000,"), std::string::npos) << r.out;
  const Store st(store);
  EXPECT_EQ(st.meta()["counts"]["points"].number(), 24000.0);
  EXPECT_EQ(st.meta()["inputs"].size(), 4u);
  EXPECT_GT(st.meta()["counts"]["chunks"].number(), 1.0) << "tiles and chunks should not coincide";
  ASSERT_EQ(run("export " + store + " --level finest -o " + finest), 0);
  const std::vector<Splat> splats = read_splat_ply(finest);
  ASSERT_GT(splats.size(), 100u);
  std::size_t radial = 0;
  for (const Splat& sp : splats) {
    // Every sample has the same colour, so every average of them is that colour (not the neutral grey).
    EXPECT_EQ(glm::ivec3(sp.color), glm::ivec3(40, 120, 220));
    // Estimated normals (unoriented) along the sphere's radius, across the tile borders too.
    if (std::abs(glm::dot(glm::dvec3(sp.normal), glm::normalize(sp.center))) > std::cos(glm::radians(10.0))) ++radial;
  }
  EXPECT_GE(double(radial), 0.95 * double(splats.size()));

  // Interrupted after some chunks and resumed, the build still reports every normal it estimated (the
  // chunks of the first run included) and writes the same store.
  const std::string again = tmp("las_tiles_resumed.store");
  fs::remove_all(again);
  fs::remove_all(again + ".building");
  const std::string cmd = std::string(PHONGSPLAT_BINARY) + " build " + dir + " -o " + again + kArgs;
  if (killed_when(cmd, [&] { return count_files(again + ".building/chunks", ".nodes") >= 1; })) {
    const test::CommandResult resumed = test::run_command(cmd + " --resume", "app_build_las_resume");
    ASSERT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_NE(resumed.out.find("\"resumed\":true"), std::string::npos) << resumed.out;
    EXPECT_NE(resumed.out.find("\"normals_estimated\":24000,"), std::string::npos) << resumed.out;
    EXPECT_TRUE(files_of(again) == files_of(store));
  } else {
    std::cout << "the LAS build finished before it could be interrupted; resume not checked\n";
  }
}

TEST(BuildCommand, MultiFileRealDataFromLibcgalDemo) {
  // data/points_3/*.xyz: several real point sets, with and without normals, one store.
  const std::string dir = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/points_3";
  ASSERT_TRUE(fs::exists(dir)) << dir << " is missing: run tools/fetch-data.sh";
  std::string files;
  std::size_t count = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".xyz") files += " " + e.path().string(), ++count;
  ASSERT_GT(count, 5u);
  const std::string store = tmp("points3.store");
  ASSERT_EQ(run("build" + files + " -o " + store + " --memory 32M --quiet --force"), 0);
  const Store st(store);
  EXPECT_EQ(st.meta()["inputs"].size(), count);
  EXPECT_GT(st.nodes().size(), 1u);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(BuildCommand, AutoEpsilonReadsTheNoiseAndStopsModellingIt) {
  // 90k samples of a gently curved height field on a 0.1 grid with 2 cm Gaussian noise in z, no normals,
  // in several chunks: auto (the default) measures noise and spacing on the chunks and fits well over 10
  // samples per finest splat; a tolerance below the noise (4 mm, the old default of 1e-4 of the diagonal)
  // models the noise.
  const std::string xyz = tmp("auto_field.xyz");
  test::write_noisy_height_field(xyz, 300, 0.02, 5);
  auto finest_samples_per_splat = [](const Store& st) {
    const JsonField levels = st.meta()["levels"];
    return 90000.0 / levels[levels.size() - 1]["splats"].number();
  };
  const std::string store = tmp("auto_field.store"), fixed = tmp("fixed_field.store");
  ASSERT_EQ(run("build " + xyz + " -o " + store + " --memory 16M --epsilon auto --quiet --force"), 0);
  const Store st(store);
  const JsonField p = st.meta()["parameters"];
  EXPECT_EQ(p["epsilon_source"].string(), "auto");
  EXPECT_NEAR(p["noise"].number(), 0.02, 0.005);
  EXPECT_NEAR(p["spacing"].number(), 0.1, 0.02);
  EXPECT_GT(st.meta()["counts"]["chunks"].number(), 1.0);
  EXPECT_GE(finest_samples_per_splat(st), 10.0);
  ASSERT_EQ(run("build " + xyz + " -o " + fixed + " --memory 16M --epsilon 0.004 --quiet --force"), 0);
  EXPECT_LT(finest_samples_per_splat(Store(fixed)), 0.5 * finest_samples_per_splat(st));
  EXPECT_EQ(Store(fixed).meta()["parameters"]["epsilon_source"].string(), "given");
  // Leaving --epsilon out is auto: the same store.
  const std::string plain = tmp("plain_field.store");
  ASSERT_EQ(run("build " + xyz + " -o " + plain + " --memory 16M --quiet --force"), 0);
  EXPECT_EQ(read_file_bytes(plain + "/hierarchy.bin"), read_file_bytes(store + "/hierarchy.bin"));
  EXPECT_NE(run("build " + xyz + " -o " + tmp("bad.store") + " --epsilon car --quiet"), 0);
}

TEST(BuildCommand, ChunkStepAloneReproducesTheFullBuild) {
  // A budget large enough for one chunk at the root: the whole build is that one chunk, so
  // `build --chunk` on the same samples must write the same payload bytes as the full build.
  const PointSet s = sample_analytic(AnalyticSurface::sphere, 20000, 6);
  const std::string xyz = tmp("one_chunk.xyz"), raw = tmp("one_chunk.raw"), store = tmp("one_chunk.store");
  test::write_xyz(xyz, s);
  ASSERT_EQ(run("build " + xyz + " -o " + store + " --memory 1G --epsilon 2e-3 --quiet --force"), 0);
  const Store st(store);
  ASSERT_EQ(st.meta()["counts"]["chunks"].number(), 1.0);
  // The raw records as the distribution pass writes them: the samples as read, in file order, minus the
  // cube's origin.
  auto source = open_point_source(xyz);
  PointSet read = read_all(*source);
  for (glm::dvec3& p : read.positions) p -= st.cube().origin;
  std::vector<std::uint8_t> bytes;
  append_raw_points(bytes, read, 0, read.size());
  write_file_atomic(raw, bytes.data(), bytes.size());
  char cube[200];
  std::snprintf(cube, sizeof cube, "%.17g,%.17g,%.17g,%.17g", st.cube().origin.x, st.cube().origin.y, st.cube().origin.z,
                st.cube().size);
  const std::string out = tmp("one_chunk_alone");
  const int leaf_level = int(st.meta()["parameters"]["leaf_level"].number());
  ASSERT_EQ(run("build --chunk " + raw + " --key 0,0,0,0 --cube " + cube + " --epsilon 2e-3 --memory 1G --leaf-level " +
                std::to_string(leaf_level) + " -o " + out),
            0);
  const auto a = read_file_bytes(out + ".bin"), b = read_file_bytes(store + "/chunks/0.bin");
  EXPECT_GT(a.size(), 0u);
  EXPECT_TRUE(a == b) << "the chunk step alone differs from the full build";
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(BuildCommand, AutoCreaseAngleReadsNoisyNormalsOnTheChunks) {
  // The noisy sphere of FitCommand.AutoCreaseAngleTellsNoisyNormalsFromCreases, in several chunks, no
  // normals: the build measures the angle between neighbouring (estimated) normals on its chunk files,
  // raises the crease angle, and its leaves need fewer splats and far fewer clip lines than at a fixed 40
  // degrees.
  const std::string xyz = tmp("noisy_sphere.xyz"), store = tmp("noisy_sphere.store"), fixed = tmp("noisy_sphere40.store");
  test::write_noisy_sphere(xyz);
  ASSERT_EQ(run("build " + xyz + " -o " + store + " --memory 16M --quiet --force"), 0);
  ASSERT_EQ(run("build " + xyz + " -o " + fixed + " --memory 16M --crease-angle 40 --quiet --force"), 0);
  auto leaves = [](const Store& st, std::size_t& clipped) {
    std::size_t n = 0;
    clipped = 0;
    for (const NodeRecord& node : st.nodes())
      if (node.is_leaf())
        for (const Splat& sp : st.read_splats(node)) ++n, clipped += sp.clip_count() > 0;
    return n;
  };
  const Store a(store), f(fixed);
  EXPECT_GT(a.meta()["counts"]["chunks"].number(), 1.0);
  const JsonField p = a.meta()["parameters"];
  EXPECT_EQ(p["crease_source"].string(), "auto");
  EXPECT_GT(p["neighbor_angle_deg"].number(), 8.0);
  EXPECT_GT(p["crease_angle"].number(), 60.0);
  EXPECT_EQ(f.meta()["parameters"]["crease_angle"].number(), 40.0);
  std::size_t clipped_a = 0, clipped_f = 0;
  const std::size_t na = leaves(a, clipped_a), nf = leaves(f, clipped_f);
  std::cout << "leaf splats auto " << na << " (" << clipped_a << " clip-lined), 40 degrees " << nf << " (" << clipped_f
            << ")\n";
  EXPECT_GT(double(clipped_f) / double(nf), 0.1);
  EXPECT_LT(double(na), 0.6 * double(nf));
  EXPECT_LT(double(clipped_a) / double(na), 0.1);
  EXPECT_LT(double(clipped_a) / double(na), double(clipped_f) / double(nf) / 3.0);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(BuildCommand, NodeFacesAreNotEdgesOfTheData) {
  // A flat 30 x 30 square, jittered grid of step 0.1 with exact normals, built in many chunks and leaves:
  // a leaf's cover sees the samples around its own (the rest of its chunk, the chunk's halo), so no clip
  // line cuts a splat anywhere inside its chunk's cell (node faces there are no edges of the data) except
  // at the square's outer rim. Past the chunk's cell and halo its builder has seen nothing, and a line may
  // stand there (the neighbouring chunk's own splats cover what lies beyond). Judged by the samples: every
  // one inside the chunk's cell that projects into a splat's ellipse must be kept by its clip lines.
  PointSet s;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.03, 0.03);
  for (int j = 0; j < 300; ++j)
    for (int i = 0; i < 300; ++i) {
      s.positions.push_back({0.1 * i + jitter(rng), 0.1 * j + jitter(rng), 0.0});
      s.normals.push_back({0.0f, 0.0f, 1.0f});
    }
  const std::string xyz = tmp("flat_square.xyz"), store = tmp("flat_square.store");
  test::write_xyz(xyz, s);
  ASSERT_EQ(run("build " + xyz + " -o " + store + " --memory 16M --epsilon 0.01 --quiet --force"), 0);
  const Store st(store);
  ASSERT_GT(st.meta()["counts"]["chunks"].number(), 4.0);
  // A chunk's cell: its shallowest node (payload file c + 1 holds chunk c's nodes).
  std::map<std::uint32_t, NodeKey> chunk_root;
  for (const NodeRecord& node : st.nodes())
    if (node.file > 0) {
      auto it = chunk_root.find(node.file);
      if (it == chunk_root.end() || node.key.level < it->second.level) chunk_root[node.file] = node.key;
    }
  std::size_t leaves = 0, splats = 0, clipped_inside = 0, clipped = 0;
  for (const NodeRecord& node : st.nodes()) {
    if (!node.is_leaf()) continue;
    ++leaves;
    ASSERT_TRUE(chunk_root.count(node.file)) << node.key.name();
    Bounds cell = st.cube().box(chunk_root[node.file]);
    cell.min.z = -1.0, cell.max.z = 1.0;  // the square's plane, whatever the cube's z extent
    for (const Splat& sp : st.read_splats(node)) {
      ++splats;
      const glm::dvec3 c = sp.center;
      const double rim = std::max(sp.radius_u(), sp.radius_v()) + 0.3;
      if (c.x < rim || c.y < rim || c.x > 29.9 - rim || c.y > 29.9 - rim || sp.clip_count() == 0) continue;
      ++clipped;
      clipped_inside += std::any_of(s.positions.begin(), s.positions.end(), [&](const glm::dvec3& p) {
        const test::OracleFootprint f = test::oracle_footprint(sp, p);  // splat_oracle.h
        return cell.contains(p) && f.valid && f.level <= 1.0 && f.clipped;
      });
    }
  }
  std::cout << leaves << " leaves, " << splats << " splats, " << clipped << " clip-lined away from the rim, "
            << clipped_inside << " of them cut inside their chunk's cell\n";
  EXPECT_GT(leaves, 8u);
  EXPECT_EQ(clipped_inside, 0u);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

// `info` prints JSON that parses back, store paths included whatever their characters (UTF-8 kept as it
// is, quotes and backslashes escaped); it and report_levels read meta.json through checked fields, so a
// damaged member fails with a message naming meta.json and the member (it was std::bad_variant_access in
// `info`, a null dereference in report_levels).
TEST(BuildCommand, InfoAndReportLevelsReadMetaJsonSafely) {
  const std::string xyz = tmp("meta_checks.xyz");
  test::write_xyz(xyz, sample_analytic(AnalyticSurface::sphere, 20000, 8));
  // A quote, a backslash, a tab and "é" (UTF-8) in the store's folder name.
  const std::string store = tmp("meta \"checks\\ \t\xc3\xa9.store");
  ASSERT_EQ(run("build " + xyz + " -o '" + store + "'" + kArgs + " --force"), 0);
  const std::string bin = PHONGSPLAT_BINARY;
  const test::CommandResult info = test::run_command(bin + " info '" + store + "'", "app_build_info");
  ASSERT_EQ(info.status, 0) << info.err;
  nlohmann::json out;
  ASSERT_NO_THROW(out = nlohmann::json::parse(info.out)) << info.out;
  EXPECT_EQ(out["store"], store);
  const nlohmann::json meta = nlohmann::json::parse(test::slurp(store + "/meta.json"));
  EXPECT_EQ(out["bounds"], meta["bounds"]);
  EXPECT_EQ(out["parameters"]["epsilon"], meta["parameters"]["epsilon"]);
  EXPECT_EQ(meta["inputs"][0], xyz);

  auto damage = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json m = meta;
    edit(m);
    std::ofstream(store + "/meta.json", std::ios::trunc) << m.dump(2);
  };
  damage([](nlohmann::json& m) { m["bounds"]["min"][0] = "x"; });
  const test::CommandResult bad = test::run_command(bin + " info '" + store + "'", "app_build_info_bad");
  EXPECT_EQ(bad.status, 1) << bad.err;
  EXPECT_NE(bad.err.find("meta.json: key \"bounds\".\"min\"[0]: expected a number"), std::string::npos) << bad.err;
#ifdef REPORT_LEVELS_BINARY
  damage([](nlohmann::json& m) { m["counts"].erase("points"); });
  const test::CommandResult levels =
      test::run_command(std::string(REPORT_LEVELS_BINARY) + " '" + store + "'", "app_build_report_levels");
  EXPECT_EQ(levels.status, 1) << levels.err;
  EXPECT_NE(levels.err.find("meta.json: key \"counts\".\"points\": expected a whole number"), std::string::npos)
      << levels.err;
  damage([](nlohmann::json&) {});
  const test::CommandResult good =
      test::run_command(std::string(REPORT_LEVELS_BINARY) + " '" + store + "'", "app_build_report_levels_good");
  ASSERT_EQ(good.status, 0) << good.err;
  // One JSON object per line; the summary (last) names the store.
  nlohmann::json last;
  std::istringstream lines(good.out);
  for (std::string line; std::getline(lines, line);) ASSERT_NO_THROW(last = nlohmann::json::parse(line)) << line;
  EXPECT_EQ(last["report"], "levels_summary");
  EXPECT_EQ(last["store"], store);
#endif
}

}  // namespace
}  // namespace ps
