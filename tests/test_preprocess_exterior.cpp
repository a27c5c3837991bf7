// The exterior grid (exterior_grid.h): the empty space a flood from the cube's border reaches, and the
// side of a surface it tells normal estimation. Expected values from the geometry of boxes and planes.
#include "preprocess/exterior_grid.h"

#include "io/input_error.h"

#include <gtest/gtest.h>

namespace ps {
namespace {

// Samples on the faces of the box [-b, b]^3 (n x n per face), in the cube [-1, 1]^3.
OccupancyPyramid hollow_box(double b, int n) {
  const StoreCube cube{{-1.0, -1.0, -1.0}, 2.0};
  OccupancyPyramid o(cube);
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {-b, b})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          glm::dvec3 p;
          p[axis] = side;
          p[(axis + 1) % 3] = -b + 2.0 * b * i / (n - 1);
          p[(axis + 2) % 3] = -b + 2.0 * b * j / (n - 1);
          o.add(p);
        }
  return o;
}

TEST(ExteriorGrid, AClosedBoxEnclosesItsInsideAndTellsOutFromIn) {
  const OccupancyPyramid o = hollow_box(0.5, 200);  // 240,000 samples, spacing 0.005
  // Level 7 (cells 1/64): the faces cover 6 * 64^2 cells, 9.8 samples each: too few. Level 6: 6 * 32^2
  // cells, 39 samples each.
  const int level = o.choose_level(6 * 200 * 200, 16.0);
  EXPECT_EQ(level, 6);
  const ExteriorGrid g = ExteriorGrid::flood(o, level);
  ASSERT_TRUE(g.known());
  EXPECT_EQ(g.enclosed_cells(), 31u * 31u * 31u) << "the box's inside: cells 17..47 of 64 on each axis";
  EXPECT_TRUE(g.outside({0.9, 0.9, 0.9}));
  EXPECT_FALSE(g.outside({0.0, 0.0, 0.0}));
  EXPECT_TRUE(g.outside({5.0, 0.0, 0.0})) << "beyond the cube is outside";
  // On the +x face: +x points out, -x in; a tangent direction cannot tell.
  EXPECT_EQ(g.side({0.5, 0.1, 0.2}, {1.0, 0.0, 0.0}), 1);
  EXPECT_EQ(g.side({0.5, 0.1, 0.2}, {-1.0, 0.0, 0.0}), -1);
  EXPECT_EQ(g.side({0.5, 0.1, 0.2}, {0.0, 1.0, 0.0}), 0);
  EXPECT_EQ(g.side({-0.5, 0.0, 0.0}, {-1.0, 0.0, 0.0}), 1);
  // The binary form round-trips; a damaged one is refused.
  const ExteriorGrid back = ExteriorGrid::decode(g.encode(), "exterior.bin");
  EXPECT_EQ(back.level(), g.level());
  EXPECT_EQ(back.enclosed_cells(), g.enclosed_cells());
  EXPECT_EQ(back.side({0.5, 0.1, 0.2}, {1.0, 0.0, 0.0}), 1);
  std::vector<std::uint8_t> bad = g.encode();
  bad.pop_back();
  EXPECT_THROW(ExteriorGrid::decode(bad, "exterior.bin"), InputError);
  bad[0] = 'X';
  EXPECT_THROW(ExteriorGrid::decode(bad, "exterior.bin"), InputError);
  EXPECT_FALSE(ExteriorGrid::decode(ExteriorGrid{}.encode(), "exterior.bin").known());
}

TEST(ExteriorGrid, AnOpenSurfaceOrAGappyOneDecidesNothing) {
  const StoreCube cube{{-1.0, -1.0, -1.0}, 2.0};
  OccupancyPyramid plane(cube);  // a terrain: both sides are outside
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) plane.add({-1.0 + 2.0 * i / 299, -1.0 + 2.0 * j / 299, 0.1});
  const ExteriorGrid g = ExteriorGrid::flood(plane, plane.choose_level(90000, 16.0));
  ASSERT_TRUE(g.known());
  EXPECT_EQ(g.enclosed_cells(), 0u);
  EXPECT_EQ(g.side({0.0, 0.0, 0.1}, {0.0, 0.0, 1.0}), 0);
  EXPECT_EQ(g.side({0.0, 0.0, 0.1}, {0.0, 0.0, -1.0}), 0);
  // A box sampled so sparsely that no level has 16 samples per occupied cell: no grid at all.
  const OccupancyPyramid sparse = hollow_box(0.5, 6);
  EXPECT_EQ(sparse.choose_level(6 * 36, 16.0), -1);
  EXPECT_FALSE(ExteriorGrid::flood(sparse, -1).known());
  EXPECT_EQ(ExteriorGrid{}.side({0.5, 0.0, 0.0}, {1.0, 0.0, 0.0}), 0);
}

}  // namespace
}  // namespace ps
