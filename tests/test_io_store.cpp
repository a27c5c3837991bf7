// The store's binary formats and reader: node keys and their order, record layout and round trips (bounds
// rounded outwards, octant counts), CRC-32, corrupt files, validation on open, damaged payloads, PayloadFiles.
#include "geom/random.h"
#include "geom/morton.h"
#include "io/input_error.h"
#include "io/store_format.h"
#include "io/store_reader.h"

#include "input_error_expect.h"
#include "test_tmp.h"

#include <gtest/gtest.h>

#include <random>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <thread>

namespace ps {
namespace {

TEST(StoreFormat, Crc32MatchesTheStandardCheckValue) {
  // The CRC-32 (IEEE) check value of "123456789" is 0xCBF43926 (e.g. zlib, PNG, Ethernet).
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32("", 0), 0u);
  EXPECT_EQ(crc32("56789", 5, crc32("1234", 4)), 0xCBF43926u);  // continuation
}

TEST(StoreFormat, NodeKeysNestAndOrderByLevelThenMorton) {
  const NodeKey root;
  const NodeKey c5 = root.child(5);  // +x, +z
  EXPECT_EQ(c5.level, 1);
  EXPECT_EQ(c5.x, 1u);
  EXPECT_EQ(c5.y, 0u);
  EXPECT_EQ(c5.z, 1u);
  EXPECT_EQ(c5.octant_in_parent(), 5);
  EXPECT_EQ(c5.child(3).parent(), c5);
  EXPECT_EQ(c5.child(3).child(7).ancestor(1), c5);
  EXPECT_TRUE(root < c5);
  EXPECT_TRUE(root.child(1) < root.child(2));  // x is the lowest Morton bit
  StoreCube cube{{-1, -1, -1}, 2.0};
  EXPECT_EQ(cube.key_at({0.9, -0.9, 0.1}, 1), (NodeKey{1, 1, 0, 1}));
  const Bounds b = cube.box(NodeKey{2, 3, 0, 1});
  EXPECT_EQ(b.min, glm::dvec3(0.5, -1.0, -0.5));
  EXPECT_EQ(b.max, glm::dvec3(1.0, -0.5, 0.0));
  EXPECT_EQ(cube.key_at({5, 5, 5}, 3), (NodeKey{3, 7, 7, 7}));  // clamped into the cube
}

TEST(StoreFormat, HierarchyRoundTripAndCorruptionIsCaught) {
  const StoreCube cube{{-1, -1, -1}, 2.0};
  std::vector<NodeRecord> nodes(3);
  nodes[1].key = {1, 1, 0, 1};
  nodes[1].child_mask = 0x81;
  nodes[1].file = 4;
  nodes[1].offset = 1ull << 40;
  nodes[1].splat_count = 12345;
  nodes[1].checksum = 0xdeadbeef;
  nodes[1].geometric_error = 0.25f;
  nodes[1].octant_count = {12000, 0, 0, 0, 0, 0, 0, 345};
  nodes[1].bounds = {{0.25, -1.5, 0.0}, {1.5, -0.25, 0.75}};
  nodes[2].key = {3, 7, 6, 5};
  const std::string path = test::scratch_for_test("hierarchy.bin");
  write_hierarchy(path, nodes, cube);
  EXPECT_EQ(std::filesystem::file_size(path), 16 + 3 * 104 + 4);
  const std::vector<NodeRecord> back = read_hierarchy(path, cube);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[1].key, nodes[1].key);
  EXPECT_EQ(back[1].child_mask, 0x81);
  EXPECT_EQ(back[1].offset, 1ull << 40);
  EXPECT_EQ(back[1].splat_count, 12345u);
  EXPECT_EQ(back[1].checksum, 0xdeadbeefu);
  EXPECT_EQ(back[1].geometric_error, 0.25f);
  EXPECT_EQ(back[1].octant_count, nodes[1].octant_count);
  EXPECT_EQ(back[1].octant_begin(7), 12000u);
  EXPECT_EQ(back[1].bounds.min, nodes[1].bounds.min);  // dyadic offsets from the cell: exact in float
  EXPECT_EQ(back[1].bounds.max, nodes[1].bounds.max);
  // A node without splats stores its cell minimum as both corners, whatever its bounds said.
  EXPECT_EQ(back[2].bounds.min, cube.box(nodes[2].key).min);
  EXPECT_EQ(back[2].bounds.max, cube.box(nodes[2].key).min);
  {  // flip one byte of a record: the CRC catches it
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(16 + 104 + 28);
    f.put('\x7f');
  }
  try {
    read_hierarchy(path, cube);
    FAIL() << "a corrupt hierarchy was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  {  // truncated
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "PSHIER01";
  }
  EXPECT_THROW(read_hierarchy(path, cube), InputError);
}

template <class T>
T field(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

// The byte layout of docs/FORMAT.md, field by field.
TEST(StoreFormat, NodeRecordBytesAreTheDocumentedLayout) {
  EXPECT_EQ(kStoreFormatVersion, 3u);
  EXPECT_EQ(kNodeRecordBytes, 104u);
  const StoreCube cube{{10.0, 20.0, 30.0}, 16.0};
  NodeRecord n;
  n.key = {2, 3, 1, 2};  // cell minimum (22, 24, 38), size 4
  n.child_mask = 0x24;
  n.file = 7;
  n.offset = 0x0102030405060708ull;
  n.splat_count = 10;
  n.checksum = 0xcafef00d;
  n.geometric_error = 0.125f;
  n.spacing = 0.03125f;
  n.octant_count = {0, 0, 6, 0, 0, 4, 0, 0};
  n.bounds = {{21.5, 24.25, 38.0}, {26.0, 27.75, 42.5}};
  const std::vector<std::uint8_t> b = encode_node_records({n}, cube);
  ASSERT_EQ(b.size(), 104u);
  EXPECT_EQ(b[0], 2);
  EXPECT_EQ(b[1], 0x24);
  EXPECT_EQ(field<std::uint16_t>(b, 2), 0);
  EXPECT_EQ(field<std::uint32_t>(b, 4), 3u);
  EXPECT_EQ(field<std::uint32_t>(b, 8), 1u);
  EXPECT_EQ(field<std::uint32_t>(b, 12), 2u);
  EXPECT_EQ(field<std::uint32_t>(b, 16), 7u);
  EXPECT_EQ(field<std::uint64_t>(b, 20), 0x0102030405060708ull);
  EXPECT_EQ(field<std::uint32_t>(b, 28), 10u);
  EXPECT_EQ(field<std::uint32_t>(b, 32), 0xcafef00du);
  EXPECT_EQ(field<float>(b, 36), 0.125f);
  EXPECT_EQ(field<float>(b, 40), 0.03125f);
  EXPECT_EQ(field<std::uint32_t>(b, 44), 0u);
  for (std::size_t o = 0; o < 8; ++o) EXPECT_EQ(field<std::uint32_t>(b, 48 + 4 * o), n.octant_count[o]) << o;
  const float expected[6] = {-0.5f, 0.25f, 0.0f, 4.0f, 3.75f, 4.5f};  // relative to the cell minimum
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(field<float>(b, 80 + 4 * k), expected[k]) << k;
  const std::vector<NodeRecord> back = decode_node_records(b, "test", cube);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].bounds.min, n.bounds.min);
  EXPECT_EQ(back[0].bounds.max, n.bounds.max);
  EXPECT_EQ(back[0].octant_begin(0), 0u);
  EXPECT_EQ(back[0].octant_begin(3), 6u);
  EXPECT_EQ(back[0].octant_begin(6), 10u);
  EXPECT_EQ(back[0].octant_begin(8), 10u);
  EXPECT_THROW(decode_node_records(std::vector<std::uint8_t>(b.begin(), b.end() - 1), "test", cube), InputError);
}

// Bounds are floats relative to the cell: rounded outwards, the decoded double box still holds the box
// it was given, and is only float rounding larger. Far from the origin (6.4e6) and with values that no
// float holds, nearest rounding would cut into the box about half the time.
TEST(StoreFormat, DecodedBoundsContainTheEncodedOnes) {
  const StoreCube cube{{6.4e6 + 0.1, -3.3e6, 17.0}, 1000.0 / 3.0};
  SplitMix64 rng(11);
  std::vector<NodeRecord> nodes(3000);
  for (NodeRecord& n : nodes) {
    n.key.level = std::uint8_t(rng.next() % 8);
    const std::uint32_t cells = 1u << n.key.level;
    n.key.x = std::uint32_t(rng.next() % cells), n.key.y = std::uint32_t(rng.next() % cells);
    n.key.z = std::uint32_t(rng.next() % cells);
    n.splat_count = 1;
    const Bounds cell = cube.box(n.key);
    const double size = cell.max.x - cell.min.x;
    for (int k = 0; k < 3; ++k) {
      const double a = cell.min[k] + size * rng.uniform(-0.5, 1.5), b = cell.min[k] + size * rng.uniform(-0.5, 1.5);
      n.bounds.min[k] = std::min(a, b), n.bounds.max[k] = std::max(a, b);
    }
  }
  const std::vector<NodeRecord> back = decode_node_records(encode_node_records(nodes, cube), "test", cube);
  ASSERT_EQ(back.size(), nodes.size());
  std::size_t outside = 0, loose = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double size = cube.size / double(1u << nodes[i].key.level);
    for (int k = 0; k < 3; ++k) {
      outside += back[i].bounds.min[k] > nodes[i].bounds.min[k] || back[i].bounds.max[k] < nodes[i].bounds.max[k];
      // |offset| < 1.5 sizes: a float step there is below 2^-23 * 2 * size; two steps at most.
      loose += nodes[i].bounds.min[k] - back[i].bounds.min[k] > 5e-7 * size ||
               back[i].bounds.max[k] - nodes[i].bounds.max[k] > 5e-7 * size;
    }
  }
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(loose, 0u);
}

// A small store written by hand: a root (chunks/top.bin) over two leaves (chunks/0.bin), payloads of
// arbitrary bytes (every 32-byte pattern is a valid compact splat) with their CRC-32s.
struct MiniStore {
  std::string dir;
  StoreCube cube{{-2.0, 1.0, 6.4e6}, 8.0};
  std::vector<NodeRecord> nodes;
  std::vector<std::uint8_t> top, chunk;

  explicit MiniStore(const std::string& name) : dir(test::scratch_for_test(name)) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir + "/chunks");
    std::ofstream(dir + "/meta.json") << R"({"format": "phongsplat-store", "format_version": 3,
      "cube": {"origin": [-2.0, 1.0, 6400000.0], "size": 8.0}, "counts": {"chunks": 1, "nodes": 3}})";
    SplitMix64 rng(5);
    auto add = [&](NodeKey key, std::uint8_t mask, std::uint32_t file, std::array<std::uint32_t, 8> counts) {
      NodeRecord n;
      n.key = key;
      n.child_mask = mask;
      n.file = file;
      std::vector<std::uint8_t>& payload = file == 0 ? top : chunk;
      n.offset = payload.size();
      for (std::uint32_t c : counts) n.splat_count += c;
      n.octant_count = counts;
      for (std::uint32_t i = 0; i < 32 * n.splat_count; ++i) payload.push_back(std::uint8_t(rng.next()));
      n.checksum = crc32(payload.data() + n.offset, payload.size() - n.offset);
      n.geometric_error = 0.5f / float(1 + key.level);
      n.spacing = float(cube.size / double(1u << key.level) / 128.0);
      const Bounds cell = cube.box(key);
      n.bounds = {cell.min + 0.25, cell.max + 0.125};
      nodes.push_back(n);
    };
    add({0, 0, 0, 0}, 0x81, 0, {2, 0, 0, 0, 0, 0, 0, 1});
    add({1, 0, 0, 0}, 0x00, 1, {0, 0, 4, 0, 0, 0, 0, 0});
    add({1, 1, 1, 1}, 0x00, 1, {1, 0, 0, 0, 0, 4, 0, 0});
    write_file_atomic(dir + "/chunks/top.bin", top.data(), top.size());
    write_file_atomic(dir + "/chunks/0.bin", chunk.data(), chunk.size());
    write();
  }
  std::string hierarchy() const { return dir + "/hierarchy.bin"; }
  void write() const { write_hierarchy(hierarchy(), nodes, cube); }
};

TEST(StoreReader, AHandWrittenStoreOpensWithItsRecords) {
  const MiniStore m("mini");
  const Store store(m.dir);
  ASSERT_EQ(store.nodes().size(), 3u);
  EXPECT_EQ(store.payload_file_count(), 2u);
  EXPECT_EQ(store.payload_path(0), m.dir + "/chunks/top.bin");
  EXPECT_EQ(store.payload_path(1), m.dir + "/chunks/0.bin");
  EXPECT_EQ(store.damaged_nodes(), 0u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(store.damage(i), "");
    EXPECT_EQ(store.nodes()[i].key, m.nodes[i].key);
    EXPECT_EQ(store.nodes()[i].octant_count, m.nodes[i].octant_count);
    EXPECT_EQ(store.nodes()[i].bounds.min, m.nodes[i].bounds.min);
    EXPECT_EQ(store.nodes()[i].bounds.max, m.nodes[i].bounds.max);
    std::vector<std::uint8_t> octants;
    EXPECT_EQ(store.read_splats(store.nodes()[i], &octants).size(), m.nodes[i].splat_count);
  }
}

// Each structural rule of "Validation on open", broken alone: the open fails with an InputError naming
// hierarchy.bin, the byte offset of the bad record and its node.
TEST(StoreReader, StructuralDamageIsRejectedOnOpen) {
  struct Case {
    const char* name;
    std::function<void(std::vector<NodeRecord>&)> damage;
    std::size_t record;  // the record the error must point at
    const char* words;   // part of the message
  };
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<Case> cases = {
      {"leaves out of order", [](auto& n) { std::swap(n[1], n[2]); }, 2, "increasing"},
      {"a key twice", [](auto& n) { n[2].key = n[1].key; }, 2, "increasing"},
      {"an orphan",
       [](auto& n) {
         n[0].child_mask = 0x01;
         n[0].octant_count = {3, 0, 0, 0, 0, 0, 0, 0};
         n[2].key = {2, 3, 3, 3};  // its parent L1-1-1-1 is gone
       },
       2, "parent L1-1-1-1"},
      {"a mask bit without its child", [](auto& n) { n[0].child_mask = 0x83; }, 0, "child L1-1-0-0"},
      {"a child without its mask bit",
       [](auto& n) {
         n[0].child_mask = 0x01;
         n[0].octant_count = {3, 0, 0, 0, 0, 0, 0, 0};
       },
       0, "bit 7"},
      {"a NaN geometric error", [&](auto& n) { n[1].geometric_error = nan; }, 1, "geometric error"},
      {"a negative geometric error", [](auto& n) { n[2].geometric_error = -0.5f; }, 2, "geometric error"},
      {"an infinite spacing", [&](auto& n) { n[0].spacing = inf; }, 0, "spacing"},
      {"a NaN bound", [](auto& n) { n[1].bounds.min.y = std::numeric_limits<double>::quiet_NaN(); }, 1, "bounds"},
      {"an infinite bound", [](auto& n) { n[1].bounds.max.z = 1e300; }, 1, "bounds"},
      {"min above max", [](auto& n) { n[2].bounds.min.x = n[2].bounds.max.x + 1.0; }, 2, "bounds"},
      {"octant counts short of the splats", [](auto& n) { n[2].octant_count[5] = 3; }, 2, "octant counts"},
      {"octant counts past the splats", [](auto& n) { n[0].octant_count[0] = 0xffffffffu; }, 0, "octant counts"},
      {"splats in an octant without a child", [](auto& n) { n[0].octant_count = {1, 0, 0, 1, 0, 0, 0, 1}; }, 0,
       "octant 3"},
      {"a payload file beyond the chunks", [](auto& n) { n[1].file = 2; }, 1, "payload file index"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    MiniStore m("damaged");
    EXPECT_NO_THROW(Store ok(m.dir));
    c.damage(m.nodes);
    m.write();
    try {
      const Store store(m.dir);
      ADD_FAILURE() << "a store with " << c.name << " opened";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), m.hierarchy());
      EXPECT_EQ(e.offset(), 16 + c.record * 104) << what;
      EXPECT_NE(what.find("node " + m.nodes[c.record].key.name()), std::string::npos) << what;
      EXPECT_NE(what.find(c.words), std::string::npos) << what;
    }
  }
}

TEST(StoreReader, MetaWithoutAChunkCountIsRejected) {
  const MiniStore m("nochunks");
  std::ofstream(m.dir + "/meta.json", std::ios::trunc) << R"({"format": "phongsplat-store", "format_version": 3,
    "cube": {"origin": [-2.0, 1.0, 6400000.0], "size": 8.0}, "counts": {"nodes": 3}})";
  EXPECT_THROW(Store s(m.dir), InputError);
}

// meta.json is untrusted input too: a member the reader needs that is missing or of the wrong type fails the
// open with an InputError naming meta.json and the member's key path (json_io.h's JsonField), never
// std::bad_variant_access or a message that leaves the reader to guess which member.
TEST(StoreReader, DamagedMetaFailsNamingTheMember) {
  const MiniStore m("badmeta");
  const std::string meta = m.dir + "/meta.json";
  const std::string head = R"("format": "phongsplat-store", "format_version": 3)";
  const std::string cube = R"("cube": {"origin": [-2.0, 1.0, 6400000.0], "size": 8.0})";
  const std::string counts = R"("counts": {"chunks": 1, "nodes": 3})";
  struct Case {
    std::string json, key, found;
  };
  const std::vector<Case> cases = {
      {"{" + head + R"(, "cube": {"origin": [-2.0, 1.0, 6400000.0], "size": "x"}, )" + counts + "}",
       R"(key "cube"."size")", R"(found the string "x")"},
      {"{" + head + ", " + counts + "}", R"(key "cube")", "found nothing"},
      {"{" + head + R"(, "cube": {"origin": [-2.0, 1.0, 6400000.0]}, )" + counts + "}", R"(key "cube"."size")",
       "found nothing"},
      {"{" + head + R"(, "cube": [1, 2], )" + counts + "}", R"(key "cube")", "found an array of 2 elements"},
      {"{" + head + R"(, "cube": {"origin": [-2.0, 1.0], "size": 8.0}, )" + counts + "}", R"(key "cube"."origin")",
       "found an array of 2 elements"},
      {"{" + head + R"(, "cube": {"origin": [-2.0, "1", 6400000.0], "size": 8.0}, )" + counts + "}",
       R"(key "cube"."origin"[1])", R"(found the string "1")"},
      {"{" + head + R"(, "cube": {"origin": [-2.0, 1.0, 6400000.0], "size": -8.0}, )" + counts + "}",
       R"(key "cube"."size")", "found the number -8"},
      {"{" + head + ", " + cube + R"(, "counts": {"chunks": 1.5}})", R"(key "counts"."chunks")",
       "found the number 1.5"},
      {"{" + head + ", " + cube + R"(, "counts": {"chunks": -1}})", R"(key "counts"."chunks")", "found the number -1"},
      {"{" + head + ", " + cube + R"(, "counts": {"chunks": "1"}})", R"(key "counts"."chunks")",
       R"(found the string "1")"},
      {"{" + head + ", " + cube + R"(, "counts": 3})", R"(key "counts")", "found the number 3"},
      {R"({"format": "phongsplat-store", "format_version": "3", )" + cube + ", " + counts + "}",
       R"(key "format_version")", R"(found the string "3")"},
      {R"({"format": "phongsplat-store", "format_version": 1, )" + cube + ", " + counts + "}",
       R"(key "format_version")", "found the number 1"},
      {R"({"format": 7, "format_version": 3, )" + cube + ", " + counts + "}", R"(key "format")", "found the number 7"},
      {"[1, 2]", "the top level", "found an array of 2 elements"},
  };
  for (const Case& c : cases) {
    std::ofstream(meta, std::ios::trunc) << c.json;
    try {
      const Store s(m.dir);
      ADD_FAILURE() << "a store with this meta.json opened: " << c.json;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), meta) << what;
      EXPECT_NE(what.find(c.key + ": expected "), std::string::npos) << "expected '" << c.key << "' in: " << what;
      EXPECT_NE(what.find(c.found), std::string::npos) << "expected '" << c.found << "' in: " << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected InputError for " << c.json << ", got " << typeid(e).name() << ": " << e.what();
    }
  }
  // Not JSON: the parser's position (the second comma, where a key was expected), as every reader says it.
  const std::string broken = "{\"format\": \"phongsplat-store\",\n \"format_version\": 2,, }";
  std::ofstream(meta, std::ios::trunc) << broken;
  const InputError e = test::expect_input_error([&] { const Store s(m.dir); }, meta, "expected");
  EXPECT_EQ(e.offset(), broken.find(",,") + 1);
  EXPECT_EQ(e.line(), 2u);
}

// Payloads that are not where their records say do not fail the open: the nodes are reported.
TEST(StoreReader, MissingAndTruncatedPayloadFilesAreReportedNotFatal) {
  {
    const MiniStore m("missing");
    std::filesystem::remove(m.dir + "/chunks/0.bin");
    const Store store(m.dir);
    EXPECT_EQ(store.damaged_nodes(), 2u);
    EXPECT_EQ(store.damage(0), "");
    for (std::size_t i : {1u, 2u}) {
      EXPECT_NE(store.damage(i).find("chunks/0.bin"), std::string::npos) << store.damage(i);
      EXPECT_NE(store.damage(i).find(m.nodes[i].key.name()), std::string::npos) << store.damage(i);
      EXPECT_NE(store.damage(i).find("missing"), std::string::npos) << store.damage(i);
    }
    EXPECT_THROW(store.read_splats(store.nodes()[1]), InputError);
    EXPECT_EQ(store.read_splats(store.nodes()[0]).size(), 3u);
  }
  {
    const MiniStore m("truncated");
    std::filesystem::resize_file(m.dir + "/chunks/0.bin", m.chunk.size() - 1);  // cuts the last node's payload
    const Store store(m.dir);
    EXPECT_EQ(store.damaged_nodes(), 1u);
    EXPECT_EQ(store.damage(1), "");
    EXPECT_NE(store.damage(2).find(m.nodes[2].key.name()), std::string::npos) << store.damage(2);
    EXPECT_NE(store.damage(2).find("offset " + std::to_string(m.nodes[2].offset)), std::string::npos)
        << store.damage(2);
    EXPECT_THROW(store.read_splats(store.nodes()[2]), InputError);
  }
}

// A record's splat count is its own word: 2^32 - 16 splats (137 GB) claimed for a 5-splat payload.
// read_splats allocated that much before reading (std::bad_alloc here, an OOM kill elsewhere); the
// payload file's size is checked first now.
TEST(StoreReader, AHugeSplatCountIsAShortReadNotAnAllocation) {
  MiniStore m("huge_count");
  m.nodes[2].splat_count = 0xFFFFFFF0u;
  m.nodes[2].octant_count = {0xFFFFFFF0u - 4u, 0, 0, 0, 0, 4, 0, 0};  // still summing to the count
  m.write();
  const Store store(m.dir);
  EXPECT_NE(store.damage(2).find("past the end of the file"), std::string::npos) << store.damage(2);
  try {
    store.read_splats(store.nodes()[2]);
    ADD_FAILURE() << "read_splats returned";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the file ends before the payload does"), std::string::npos) << e.what();
  }
}

TEST(PayloadFiles, ReadsVerifyChecksumsAndReportMissingFiles) {
  const MiniStore m("payloads");
  {
    const Store store(m.dir);
    const PayloadFiles files(store);
    for (std::size_t i = 0; i < 3; ++i) {
      const NodeRecord& n = store.nodes()[i];
      std::vector<std::uint8_t> out(32 * n.splat_count);
      ASSERT_EQ(files.read(n, out.data()), PayloadStatus::ok) << i;
      const std::vector<std::uint8_t>& payload = n.file == 0 ? m.top : m.chunk;
      EXPECT_TRUE(std::equal(out.begin(), out.end(), payload.begin() + long(n.offset))) << i;
    }
  }
  {  // flip one byte of the second leaf's payload
    std::fstream f(m.dir + "/chunks/0.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(m.nodes[2].offset + 17));
    f.put(char(m.chunk[m.nodes[2].offset + 17] ^ 0x10));
  }
  {
    const Store store(m.dir);
    const PayloadFiles files(store);
    std::vector<std::uint8_t> out(32 * 5);
    EXPECT_EQ(files.read(store.nodes()[1], out.data()), PayloadStatus::ok);
    EXPECT_EQ(files.read(store.nodes()[2], out.data()), PayloadStatus::checksum_mismatch);
    const std::string line = describe(PayloadStatus::checksum_mismatch, store.nodes()[2], store.payload_path(1));
    EXPECT_NE(line.find("chunks/0.bin"), std::string::npos) << line;
    EXPECT_NE(line.find("L1-1-1-1"), std::string::npos) << line;
    EXPECT_NE(line.find("offset 128"), std::string::npos) << line;
    EXPECT_NE(line.find("CRC"), std::string::npos) << line;
  }
  std::filesystem::remove(m.dir + "/chunks/0.bin");
  {
    const Store store(m.dir);
    const PayloadFiles files(store);
    std::vector<std::uint8_t> out(32 * 5);
    EXPECT_EQ(files.read(store.nodes()[0], out.data()), PayloadStatus::ok);
    EXPECT_EQ(files.read(store.nodes()[1], out.data()), PayloadStatus::missing_file);
    EXPECT_EQ(files.read(store.nodes()[2], out.data()), PayloadStatus::missing_file);
    EXPECT_NE(describe(PayloadStatus::missing_file, store.nodes()[1], store.payload_path(1)).find("missing"),
              std::string::npos);
  }
}

TEST(PayloadFiles, ATruncatedFileIsAShortRead) {
  const MiniStore m("short");
  std::filesystem::resize_file(m.dir + "/chunks/0.bin", m.chunk.size() - 1);
  const Store store(m.dir);
  const PayloadFiles files(store);
  std::vector<std::uint8_t> out(32 * 5);
  EXPECT_EQ(files.read(store.nodes()[1], out.data()), PayloadStatus::ok);
  EXPECT_EQ(files.read(store.nodes()[2], out.data()), PayloadStatus::short_read);
}

// Several threads share the lazily opened descriptors (run under TSan to see the synchronization).
TEST(PayloadFiles, ThreadsReadAtOnce) {
  const MiniStore m("threads");
  const Store store(m.dir);
  const PayloadFiles files(store);
  std::atomic<int> bad{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      std::vector<std::uint8_t> out(32 * 5);
      for (int round = 0; round < 200; ++round)
        for (const NodeRecord& n : store.nodes()) bad += files.read(n, out.data()) != PayloadStatus::ok;
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(bad.load(), 0);
}

TEST(StoreFormat, RawPointsRoundTrip) {
  PointSet p;
  p.positions = {{6.4e6 + 0.123456789, -1.5, 3e6}, {0, 0, 0}};
  p.normals = {{0, 0, 1}, {0, 0, 0}};
  p.colors = {{1, 2, 3}, {4, 5, 6}};
  std::vector<std::uint8_t> bytes;
  append_raw_points(bytes, p, 0, 2);
  ASSERT_EQ(bytes.size(), 2 * kRawPointBytes);
  const PointSet q = decode_raw_points(bytes.data(), bytes.size());
  EXPECT_EQ(q.positions, p.positions);
  EXPECT_EQ(q.normals, p.normals);
  EXPECT_EQ(q.colors, p.colors);
}

TEST(StoreFormat, RawPointsReadFromAFileInBlocks) {
  // read_raw_points decodes a file in blocks of 16384 records: across block ends, with a partial record
  // at the end (ignored, as decode_raw_points does), with colours first seen late, and an empty file.
  // Judged against the points written (field by field), not against decode_raw_points.
  PointSet p;
  const std::size_t n = 40000;  // two whole blocks and a part
  for (std::size_t i = 0; i < n; ++i) {
    p.positions.push_back({double(i) * 0.5, -double(i), 1e6 + double(i % 7)});
    p.normals.push_back({float(i % 3), 0.5f, -1.0f});
    p.colors.push_back({std::uint8_t(i), std::uint8_t(i >> 8), 7});
  }
  std::vector<std::uint8_t> bytes;
  PointSet plain = p;
  plain.colors.clear();
  append_raw_points(bytes, plain, 0, 30000);  // no colour flags until record 30000
  append_raw_points(bytes, p, 30000, n);
  bytes.insert(bytes.end(), 17, 0xab);  // a partial record
  const std::string path = test::scratch_for_test("raw");
  write_file_atomic(path, bytes.data(), bytes.size());
  const PointSet q = read_raw_points(path);
  ASSERT_EQ(q.positions.size(), n);
  ASSERT_EQ(q.colors.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(q.positions[i], p.positions[i]) << i;
    ASSERT_EQ(q.normals[i], p.normals[i]) << i;
    ASSERT_EQ(q.colors[i], i < 30000 ? glm::u8vec3(0) : p.colors[i]) << i;
  }
  write_file_atomic(path, bytes.data(), 0);
  EXPECT_TRUE(read_raw_points(path).empty());
  EXPECT_THROW(read_raw_points(path + ".missing"), InputError);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(NodeKey, OrderIsTheMortonOrderWithinALevel) {
  // The comparison never interleaves bits; judge it against morton_code on random keys, near and far apart.
  std::mt19937 rng(11);
  int disagreements = 0;
  for (int i = 0; i < 200000; ++i) {
    const std::uint32_t mask = i % 3 == 0 ? 7u : (1u << 21) - 1;
    auto r = [&] { return std::uint32_t(rng()) & mask; };  // mt19937 yields 32 bits
    NodeKey a{12, r(), r(), r()}, b{12, r(), r(), r()};
    if (i % 5 == 0) b.x = a.x;
    if (i % 7 == 0) b.y = a.y;
    const bool morton_less = morton_code(a.x, a.y, a.z) < morton_code(b.x, b.y, b.z);
    disagreements += (a < b) != morton_less;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_TRUE((NodeKey{1, 1, 1, 1} < NodeKey{2, 0, 0, 0}));  // level first
  EXPECT_FALSE((NodeKey{3, 2, 5, 1} < NodeKey{3, 2, 5, 1}));
}

}  // namespace
}  // namespace ps
