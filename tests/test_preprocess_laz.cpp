// The builder on real LAZ tiles (tools/fetch-data.sh's data/lion: potree-core 1.0.7's lion scan, 200 LAS
// 1.2 tiles as .laz and as .las, written by other people's tools): a folder of LAZ tiles, the folder of
// their LAS twins and a folder mixing both build byte-identical stores (meta.json aside, which records
// timings and the input names), and a bad tile fails the build naming it, leaving no store.
#include "preprocess/build_store.h"
#include "preprocess/store_verify.h"

#include "io/input_error.h"

#include "input_error_expect.h"
#include "test_tmp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string lion(const std::string& rel) { return std::string(PHONGSPLAT_DATA_DIR) + "/lion/" + rel; }

// The tile names (stems), sorted.
std::vector<std::string> tiles() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(lion("lion_takanawa_laz/data"))) names.push_back(e.path().stem());
  std::sort(names.begin(), names.end());
  return names;
}

BuildReport build(const std::string& input, const std::string& output) {
  BuildOptions o;
  o.inputs = {input};
  o.output = output;
  o.memory_bytes = 16ull << 20;  // several chunks
  o.threads = 2;
  o.force = true;
  return build_store(o);
}

double phase_seconds(const BuildReport& r, const std::string& name) {
  for (const auto& [n, s] : r.phase_seconds)
    if (n == name) return s;
  return -1.0;
}

TEST(BuildLaz, LazTilesTheirLasTwinsAndAMixedFolderGiveTheSameStore) {
  ASSERT_TRUE(fs::exists(lion("lion_takanawa_laz/data/r16.laz"))) << "run tools/fetch-data.sh";
  const std::vector<std::string> names = tiles();
  ASSERT_EQ(names.size(), 200u);
  // Mixed: even tiles as LAZ, odd ones as LAS (links to the real files), in one folder.
  const std::string mixed = test::scratch_for_test("mixed");
  fs::remove_all(mixed);
  fs::create_directories(mixed);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string ext = i % 2 ? ".las" : ".laz";
    fs::create_symlink(lion("lion_takanawa_" + ext.substr(1) + "/data/" + names[i] + ext), mixed + "/" + names[i] + ext);
  }
  const std::string las = test::scratch_for_test("las.store"), laz = test::scratch_for_test("laz.store"),
                    mix = test::scratch_for_test("mixed.store");
  const BuildReport rl = build(lion("lion_takanawa_las/data"), las);
  const BuildReport rz = build(lion("lion_takanawa_laz/data"), laz);
  const BuildReport rm = build(mixed, mix);
  EXPECT_GT(rl.chunks, 1u);
  EXPECT_EQ(rl.points, rz.points);
  EXPECT_GT(rz.points, 300000u);
  EXPECT_LT(phase_seconds(rl, "decode"), 0.0) << "no LAZ input, no decode phase";
  EXPECT_GE(phase_seconds(rz, "decode"), 0.0);
  EXPECT_GE(phase_seconds(rm, "decode"), 0.0);
  const auto expected = test::store_files(las);
  EXPECT_GT(expected.size(), 3u);
  EXPECT_TRUE(test::store_files(laz) == expected) << "LAZ tiles and their LAS twins built different stores";
  EXPECT_TRUE(test::store_files(mix) == expected) << "the mixed folder built a different store";
  for (const std::string& s : {las, laz, mix}) {
    EXPECT_TRUE(verify_store(s).ok()) << s;
    EXPECT_FALSE(fs::exists(s + ".building")) << "the decoded twins were left behind";
  }
}

TEST(BuildLaz, ABadTileFailsTheBuildNamingItAndLeavesNoStore) {
  const std::vector<std::string> names = tiles();
  const std::string dir = test::scratch_for_test("tiles");
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (std::size_t i = 0; i < 3; ++i)
    fs::copy_file(lion("lion_takanawa_laz/data/" + names[i] + ".laz"), dir + "/" + names[i] + ".laz");
  std::string bad = test::slurp(lion("lion_takanawa_laz/data/r16.laz"));
  std::fill(bad.begin() + 3000, bad.begin() + 3400, '\0');  // inside its first chunk
  const std::string bad_path = dir + "/zz-bad.laz";
  {
    std::ofstream(bad_path, std::ios::binary).write(bad.data(), std::streamsize(bad.size()));
  }
  const std::string out = test::scratch_for_test("bad.store");
  fs::remove_all(out);
  test::expect_input_error([&] { build(dir, out); }, bad_path, "chunk 0");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace ps
