// The occupancy grid's file round trip at any scale: OpenVDB's transforms cannot hold a voxel below
// ~1.4e-5 (a store of an object a few millimetres across, in metres), so the frame travels as metadata.
#include "preprocess/vdb_grids.h"

#include "input_error_expect.h"
#include "test_tmp.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <fstream>
#include <string>
#include <vector>

namespace ps {
namespace {

// Writes cells (3,4,5)=7 and (10,4,5)=9 at `voxel` and `origin`, reads them back, and traces a ray along
// +x through the row y=4, z=5 in world units: it must meet exactly those two cells, entering each at
// the world x of its near face.
void round_trip(double voxel, const glm::dvec3& origin) {
  SparseIntGrid g(0);
  g.set({3, 4, 5}, 7);
  g.set({10, 4, 5}, 9);
  const std::string path = test::scratch_for_test("grid.vdb");
  g.write(path, "occupancy", voxel, origin);
  const SparseIntGrid r = SparseIntGrid::read(path, "occupancy");
  EXPECT_EQ(r.voxel_size(), voxel);
  EXPECT_EQ(r.get({3, 4, 5}), 7);
  EXPECT_EQ(r.get({10, 4, 5}), 9);
  EXPECT_EQ(r.active_count(), 2u);
  const glm::dvec3 start = origin + voxel * glm::dvec3(-2.0, 4.5, 5.5);
  std::vector<std::pair<int, double>> met;  // (cell x, t at entry) with t in world units along +x
  r.trace(start, {1.0, 0.0, 0.0}, 0.0, 100.0 * voxel, [&](const glm::ivec3& c, std::int32_t, double t0, double) {
    EXPECT_EQ(c.y, 4);
    EXPECT_EQ(c.z, 5);
    met.push_back({c.x, t0});
    return false;
  });
  ASSERT_EQ(met.size(), 2u) << "voxel " << voxel;
  EXPECT_EQ(met[0].first, 3);
  EXPECT_EQ(met[1].first, 10);
  // Within a millionth of a voxel, and the rounding of `start` near a far origin.
  const double tol = 1e-6 * voxel + 1e-15 * glm::length(origin);
  EXPECT_NEAR(met[0].second, 5.0 * voxel, tol);   // from x = -2 to the face at 3
  EXPECT_NEAR(met[1].second, 12.0 * voxel, tol);  // to the face at 10
}

TEST(VdbGrids, OccupancyRoundTripsAtOrdinaryScale) { round_trip(0.25, {-3.0, 2.0, 100.0}); }

TEST(VdbGrids, OccupancyRoundTripsBelowWhatAnOpenVdbTransformHolds) {
  round_trip(1e-9, {0.5, -0.25, 1e-3});  // OpenVDB's ScaleMap threw "Non-zero scale values required" here
  round_trip(3e-6, {1e5, 1e5, -1e5});
}

TEST(VdbGrids, OccupancyRoundTripsAtHugeScale) { round_trip(1e15, {-1e17, 0.0, 3e16}); }

// write() reports the size and CRC-32 of the file it wrote, and read() with them refuses any other bytes
// with its own message, before OpenVDB parses them (an OpenVDB message would mean it had parsed them).
TEST(VdbGrids, ADigestThatDisagreesIsRefusedBeforeOpenVdbParses) {
  SparseIntGrid g(-1);
  g.set({1, 2, 3}, 4);
  const std::string path = test::scratch_for_test("digest.vdb");
  const FileDigest d = g.write(path, "occupancy", 0.5, {0.0, 0.0, 0.0});
  std::string bytes = test::slurp(path);
  EXPECT_EQ(d.bytes, bytes.size());
  EXPECT_EQ(SparseIntGrid::read(path, "occupancy", d).get({1, 2, 3}), 4);
  // One bit flipped in the middle: same size, another CRC.
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  test::expect_input_error([&] { SparseIntGrid::read(path, "occupancy", d); }, path, "CRC-32 meta.json records");
  // Cut short: the size says so first.
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 9);
  test::expect_input_error([&] { SparseIntGrid::read(path, "occupancy", d); }, path,
                           std::to_string(d.bytes) + " bytes, as meta.json records (found " +
                               std::to_string(d.bytes - 9) + ";");
}

// A grid with an active tile (a 4096^3 box at the top node, 8^3 one level down) is refused: phongsplat writes
// voxels only, and visiting a top tile's voxels one by one would take hours.
TEST(VdbGrids, AGridWithActiveTilesIsRefused) {
  openvdb::initialize();
  for (const openvdb::Index level : {1u, 3u}) {
    openvdb::Int32Grid::Ptr grid = openvdb::Int32Grid::create(-1);
    grid->setName("occupancy");
    grid->tree().addTile(level, openvdb::Coord(0, 0, 0), 7, true);
    ASSERT_EQ(grid->tree().activeTileCount(), 1u);
    const std::string path = test::scratch_for_test("tile" + std::to_string(level) + ".vdb");
    openvdb::io::File(path).write({grid});
    test::expect_input_error([&] { SparseIntGrid::read(path, "occupancy"); }, path, "no active tiles (found 1 tiles)");
  }
}

}  // namespace
}  // namespace ps
