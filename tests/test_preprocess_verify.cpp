// `verify_store` against damage done here: 1% of the payloads bit-flipped, a chunk file truncated, one
// deleted, the hierarchy, meta.json and the occupancy grid damaged. The damaged set each test expects is
// worked out from the byte ranges it touched (the records' offsets and sizes), not from the verifier.
#include "preprocess/build_store.h"
#include "preprocess/store_verify.h"

#include "geom/analytic_surfaces.h"
#include "geom/random.h"
#include "io/store_format.h"

#include "test_tmp.h"
#include "xyz_fixture.h"

#include <gtest/gtest.h>
#include <map>
#include <functional>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

namespace ps {
namespace {

namespace fs = std::filesystem;

// A torus of 100k samples at a 16 MiB budget and leaves of at most 1024 samples: many chunks, a few
// hundred nodes. Built once; each test
// damages its own copy.
const std::string& pristine() {
  static const std::string dir = [] {
    const PointSet samples = sample_analytic(AnalyticSurface::torus, 100000, 31);
    const std::string input = test::scratch("verify_torus.xyz");
    test::write_xyz(input, samples);
    BuildOptions o;
    o.inputs = {input};
    o.output = test::scratch("verify_torus.store");
    o.memory_bytes = 16ull << 20;
    o.threads = 2;
    o.force = true;
    o.epsilon = 1e-3;
    o.lod.leaf_max = 1024;  // small leaves: a deep tree
    build_store(o);
    return o.output;
  }();
  return dir;
}

std::string copy_of(const std::string& name) {
  const std::string dir = test::scratch("verify_" + name + ".store");
  fs::remove_all(dir);
  fs::copy(pristine(), dir, fs::copy_options::recursive);
  return dir;
}

std::vector<NodeRecord> records(const std::string& dir) {
  // The cube only places the records' bounds; the offsets, sizes and files used here do not depend on it.
  return read_hierarchy(dir + "/hierarchy.bin", StoreCube{});
}

std::string payload_file(const std::string& dir, std::uint32_t file) {
  return dir + "/chunks/" + (file == 0 ? std::string("top") : std::to_string(file - 1)) + ".bin";
}

std::set<std::string> damaged(const VerifyReport& r) { return {r.damaged_nodes.begin(), r.damaged_nodes.end()}; }

TEST(Verify, AnIntactStoreVerifies) {
  const VerifyReport r = verify_store(pristine());
  EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems.front().what);
  const std::vector<NodeRecord> nodes = records(pristine());
  EXPECT_EQ(r.nodes, nodes.size());
  std::uint64_t splats = 0;
  for (const NodeRecord& n : nodes) splats += n.splat_count;
  EXPECT_EQ(r.splats, splats);
  EXPECT_EQ(r.payload_bytes, 32 * splats);
  EXPECT_GT(nodes.size(), 100u) << "the fixture should have enough nodes for 1% to mean something";
}

TEST(Verify, OnePercentOfThePayloadsBitFlippedAreAllFound) {
  const std::string dir = copy_of("flipped");
  const std::vector<NodeRecord> nodes = records(dir);
  std::vector<std::size_t> with_splats;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].splat_count > 0) with_splats.push_back(i);
  SplitMix64 rng(2026);
  const std::size_t count = std::max<std::size_t>(2, with_splats.size() / 100);
  std::set<std::string> expected;
  while (expected.size() < count) {
    const NodeRecord& n = nodes[with_splats[rng.next() % with_splats.size()]];
    if (!expected.insert(n.key.name()).second) continue;
    const std::uint64_t bit = rng.next() % (std::uint64_t(n.splat_count) * 32 * 8);
    std::fstream f(payload_file(dir, n.file), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(n.offset + bit / 8));
    char byte = 0;
    f.read(&byte, 1);
    byte = char(byte ^ char(1u << (bit % 8)));
    f.seekp(std::streamoff(n.offset + bit / 8));
    f.write(&byte, 1);
  }
  const VerifyReport r = verify_store(dir);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(damaged(r), expected);
  for (const VerifyProblem& p : r.problems) EXPECT_NE(p.what.find("CRC-32"), std::string::npos) << p.what;
}

TEST(Verify, ATruncatedChunkFileDamagesExactlyTheNodesPastItsNewEnd) {
  const std::string dir = copy_of("truncated");
  const std::vector<NodeRecord> nodes = records(dir);
  const std::uint32_t file = 1;  // chunks/0.bin
  const std::uint64_t size = fs::file_size(payload_file(dir, file));
  const std::uint64_t cut = size - size / 7;
  fs::resize_file(payload_file(dir, file), cut);
  std::set<std::string> expected;
  for (const NodeRecord& n : nodes)
    if (n.file == file && n.splat_count > 0 && n.offset + 32ull * n.splat_count > cut) expected.insert(n.key.name());
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(damaged(verify_store(dir)), expected);
}

TEST(Verify, ADeletedChunkFileDamagesEveryNodeInIt) {
  const std::string dir = copy_of("deleted");
  const std::vector<NodeRecord> nodes = records(dir);
  const std::uint32_t file = 2;  // chunks/1.bin
  fs::remove(payload_file(dir, file));
  std::set<std::string> expected;
  for (const NodeRecord& n : nodes)
    if (n.file == file && n.splat_count > 0) expected.insert(n.key.name());
  ASSERT_FALSE(expected.empty());
  const VerifyReport r = verify_store(dir);
  EXPECT_EQ(damaged(r), expected);
  for (const VerifyProblem& p : r.problems) EXPECT_NE(p.what.find("chunks/1.bin"), std::string::npos) << p.what;
}

TEST(Verify, DamageOutsideThePayloadsIsAStoreProblem) {
  {  // one bit of hierarchy.bin: its CRC-32 fails, nothing else can be trusted
    const std::string dir = copy_of("hierarchy");
    std::fstream f(dir + "/hierarchy.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x7f');
    f.close();
    const VerifyReport r = verify_store(dir);
    EXPECT_FALSE(r.opened);
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].what.find("hierarchy.bin"), std::string::npos) << r.problems[0].what;
  }
  {  // meta.json gone
    const std::string dir = copy_of("meta");
    fs::remove(dir + "/meta.json");
    const VerifyReport r = verify_store(dir);
    EXPECT_FALSE(r.ok());
    EXPECT_FALSE(r.opened);
  }
  {  // the occupancy grid truncated to half
    const std::string dir = copy_of("occupancy");
    fs::resize_file(dir + "/occupancy.vdb", fs::file_size(dir + "/occupancy.vdb") / 2);
    const VerifyReport r = verify_store(dir);
    EXPECT_TRUE(r.opened);
    EXPECT_TRUE(r.damaged_nodes.empty());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].what.find("occupancy.vdb"), std::string::npos) << r.problems[0].what;
  }
  {  // one bit of the occupancy grid: its size is right, the CRC-32 meta.json records is not
    const std::string dir = copy_of("occupancy_bit");
    std::fstream f(dir + "/occupancy.vdb", std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(fs::file_size(dir + "/occupancy.vdb") / 2));
    const int c = f.get();
    f.seekp(std::streamoff(fs::file_size(dir + "/occupancy.vdb") / 2));
    f.put(char(c ^ 0x04));
    f.close();
    const VerifyReport r = verify_store(dir);
    EXPECT_TRUE(r.opened);
    EXPECT_TRUE(r.damaged_nodes.empty());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].what.find("occupancy.vdb"), std::string::npos) << r.problems[0].what;
    EXPECT_NE(r.problems[0].what.find("CRC-32"), std::string::npos) << r.problems[0].what;
  }
}

// meta.json rewritten with one member changed; the hierarchy is intact, so exactly one store problem.
void expect_meta_problem(const std::string& name, const std::function<void(nlohmann::json&)>& change,
                         const std::string& words) {
  const std::string dir = copy_of("meta_" + name);
  nlohmann::json meta = nlohmann::json::parse(test::slurp(dir + "/meta.json"));
  change(meta);
  std::ofstream(dir + "/meta.json", std::ios::trunc) << meta.dump(1);
  const VerifyReport r = verify_store(dir);
  EXPECT_TRUE(r.opened) << name;
  EXPECT_TRUE(r.damaged_nodes.empty()) << name;
  ASSERT_EQ(r.problems.size(), 1u) << name << ": " << (r.problems.empty() ? "" : r.problems[1].what);
  EXPECT_NE(r.problems[0].what.find("meta.json"), std::string::npos) << r.problems[0].what;
  EXPECT_NE(r.problems[0].what.find(words), std::string::npos) << r.problems[0].what;
}

TEST(Verify, MetaJsonDisagreeingWithTheHierarchyIsFound) {
  // The hierarchy's own totals, counted here from its records, are what meta.json must say.
  const std::vector<NodeRecord> nodes = records(pristine());
  std::uint64_t splats = 0;
  std::map<int, std::uint64_t> per_level;
  for (const NodeRecord& n : nodes) splats += n.splat_count, per_level[n.key.level] += n.splat_count;
  ASSERT_GE(per_level.size(), 3u);
  expect_meta_problem("nodes", [&](nlohmann::json& m) { m["counts"]["nodes"] = nodes.size() + 1; }, "counts.nodes");
  expect_meta_problem("splats", [&](nlohmann::json& m) { m["counts"]["splats"] = splats - 1; }, "counts.splats");
  expect_meta_problem("level_splats", [&](nlohmann::json& m) {
    m["levels"][1]["splats"] = per_level[1] + 5;
  }, "levels[1] of level 1");
  expect_meta_problem("level_missing", [&](nlohmann::json& m) { m["levels"].erase(m["levels"].size() - 1); },
                      "one entry per level");
  expect_meta_problem("level_type", [&](nlohmann::json& m) { m["levels"][0]["nodes"] = "many"; },
                      "\"levels\"[0].\"nodes\"");
  // One chunk file more than the build wrote: chunks/<n>.bin would hold no node.
  expect_meta_problem("chunks", [&](nlohmann::json& m) {
    m["counts"]["chunks"] = m["counts"]["chunks"].get<int>() + 1;
  }, "holds no node of the hierarchy");
  expect_meta_problem("occupancy_digest", [&](nlohmann::json& m) {
    m["occupancy"]["crc32"] = m["occupancy"]["crc32"].get<std::uint32_t>() ^ 1u;
  }, "CRC-32");
  expect_meta_problem("occupancy_level", [&](nlohmann::json& m) {
    m["parameters"]["occupancy_level"] = m["parameters"]["occupancy_level"].get<int>() + 1;
  }, "occupancy_level");
}

}  // namespace
}  // namespace ps
