// The measures behind the level reports (field_quality.h): which splat a sample is measured against, and
// how far splats reach beyond their samples. Expected values from the geometry of circles and squares.
#include "splat/field_quality.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ps {
namespace {

Splat disc(const glm::dvec3& centre, const glm::vec3& u, const glm::vec3& v) {
  Splat s;
  s.center = centre;
  s.axis_u = u;
  s.axis_v = v;
  s.normal = glm::normalize(glm::cross(u, v));
  return s;
}

// A sample on a wall just below a roof's edge is within epsilon of the roof's plane and inside the roof
// splat, whose centre is nearer than the wall splat's; it lies on the wall, and is measured there.
TEST(CutCoverage, ASampleIsMeasuredOnTheFaceItLiesOn) {
  const std::vector<Splat> splats = {disc({0.2, 0.0, 0.0}, {1.5f, 0.f, 0.f}, {0.f, 1.5f, 0.f}),    // roof z = 0
                                     disc({1.0, 0.0, -1.0}, {0.f, 1.1f, 0.f}, {0.f, 0.f, 1.1f})};  // wall x = 1
  PointSet p;
  p.positions = {{1.0, 0.0, -0.005}};
  p.normals = {{1.0f, 0.0f, 0.0f}};
  ASSERT_LT(glm::length(p.positions[0] - splats[0].center), glm::length(p.positions[0] - splats[1].center));
  const CutCoverage c = cut_coverage(splats, p, 0.01);
  EXPECT_EQ(c.uncovered, 0u);
  EXPECT_LT(c.rms_linear, 1e-6) << "measured against the roof (90 degrees off)";
  EXPECT_LT(c.rms_constant, 1e-6);
  // Off both planes by more than epsilon: uncovered.
  p.positions = {{0.5, 0.0, 0.05}};
  EXPECT_EQ(cut_coverage(splats, p, 0.01).uncovered, 1u);
}

PointSet unit_square_grid(int n) {  // n x n samples over [-1, 1]^2 at z = 0
  PointSet p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) p.positions.push_back({-1.0 + 2.0 * i / (n - 1), -1.0 + 2.0 * j / (n - 1), 0.0});
  return p;
}

TEST(SplatOverhang, TheCircleAroundASquareOverhangsItsEdgesTheInscribedOneDoesNot) {
  const PointSet square = unit_square_grid(201);  // spacing 0.01
  const double r = std::sqrt(2.0);
  const Overhang out = splat_overhang({disc({}, {float(r), 0.f, 0.f}, {0.f, float(r), 0.f})}, square, 0.0, 12);
  EXPECT_NEAR(out.gap, 0.01, 1e-9);
  EXPECT_NEAR(out.area, 2.0 * M_PI, 0.01 * 2.0 * M_PI);
  // Outside the square: (2 pi - 4) / (2 pi) = 36% of the circle; less the strip within the gap of its edges.
  const double outside = (2.0 * M_PI - 4.0) / (2.0 * M_PI);
  EXPECT_LT(out.area_beyond / out.area, outside);
  EXPECT_GT(out.area_beyond / out.area, outside - 0.03);
  // The farthest point: the circle's rim on an axis, sqrt 2 - 1 from the square (the outer ring is a little inside).
  EXPECT_LT(out.max_distance, std::sqrt(2.0) - 1.0);
  EXPECT_GT(out.max_distance, 0.3);
  EXPECT_GT(out.p99_distance, 0.2);

  const Overhang in = splat_overhang({disc({}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f})}, square, 0.0, 12);
  EXPECT_EQ(in.area_beyond, 0.0);
  EXPECT_LE(in.max_distance, 0.01 / std::sqrt(2.0) + 1e-9);  // half a grid cell's diagonal at most
  // A splat lifted 0.2 off the samples is beyond a threshold of 0.1 everywhere, and within 0.3.
  const Overhang lifted = splat_overhang({disc({0, 0, 0.2}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f})}, square, 0.1, 12);
  EXPECT_EQ(lifted.area_beyond, lifted.area);
  EXPECT_EQ(splat_overhang({disc({0, 0, 0.2}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f})}, square, 0.3, 12).area_beyond, 0.0);
}

TEST(SplatOverhang, ClippedPartsDoNotCount) {
  const PointSet square = unit_square_grid(101);
  Splat s = disc({}, {1.4142f, 0.f, 0.f}, {0.f, 1.4142f, 0.f});
  // Clip at u <= 1/sqrt 2 (x <= 1) and v <= 1/sqrt 2 (y <= 1): the overhang beyond x = 1 and y = 1 goes.
  const float k = 1.0f / std::sqrt(2.0f);
  s.clip[0] = {-1.0f, 0.0f, k};
  s.clip[1] = {0.0f, -1.0f, k};
  const Overhang full = splat_overhang({disc({}, {1.4142f, 0.f, 0.f}, {0.f, 1.4142f, 0.f})}, square, 0.0, 12);
  const Overhang clipped = splat_overhang({s}, square, 0.0, 12);
  EXPECT_LT(clipped.area, full.area);
  EXPECT_NEAR(clipped.area_beyond / full.area_beyond, 0.5, 0.05) << "two of the four overhanging caps remain";
}

}  // namespace
}  // namespace ps
