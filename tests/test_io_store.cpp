// The store's binary formats: node keys and their order, record round trips, CRC-32, corrupt files.
#include "io/input_error.h"
#include "io/store_format.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
  std::vector<NodeRecord> nodes(3);
  nodes[1].key = {1, 1, 0, 1};
  nodes[1].child_mask = 0x81;
  nodes[1].file = 4;
  nodes[1].offset = 1ull << 40;
  nodes[1].splat_count = 12345;
  nodes[1].checksum = 0xdeadbeef;
  nodes[1].geometric_error = 0.25f;
  nodes[2].key = {3, 7, 6, 5};
  std::filesystem::create_directories(PHONGSPLAT_TEST_TMP);
  const std::string path = std::string(PHONGSPLAT_TEST_TMP) + "/hierarchy.bin";
  write_hierarchy(path, nodes);
  EXPECT_EQ(std::filesystem::file_size(path), 16 + 3 * kNodeRecordBytes + 4);
  const std::vector<NodeRecord> back = read_hierarchy(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[1].key, nodes[1].key);
  EXPECT_EQ(back[1].child_mask, 0x81);
  EXPECT_EQ(back[1].offset, 1ull << 40);
  EXPECT_EQ(back[1].splat_count, 12345u);
  EXPECT_EQ(back[1].checksum, 0xdeadbeefu);
  EXPECT_EQ(back[1].geometric_error, 0.25f);
  {  // flip one byte of a record: the CRC catches it
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(16 + 48 + 28);
    f.put('\x7f');
  }
  try {
    read_hierarchy(path);
    FAIL() << "a corrupt hierarchy was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  {  // truncated
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "PSHIER01";
  }
  EXPECT_THROW(read_hierarchy(path), InputError);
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

}  // namespace
}  // namespace ps
