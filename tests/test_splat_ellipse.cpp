// Minimum enclosing ellipse with fixed axes: containment and optimality against an independent brute force.
#include "geom/random.h"
#include "splat/enclosing_ellipse.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace ps {
namespace {

// The smallest circle by brute force, sharing no code with the implementation: every circle through two
// points (as a diameter) or three, the smallest that holds them all. Returns the squared radius.
double brute_force_circle_r2(const std::vector<glm::dvec2>& q) {
  double r2best = 1e300;
  auto try_circle = [&](glm::dvec2 c, double r2) {
    if (r2 >= r2best) return;
    for (const auto& p : q)
      if (glm::dot(p - c, p - c) > r2 * (1 + 1e-12) + 1e-18) return;
    r2best = r2;
  };
  const std::size_t n = q.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const glm::dvec2 c = 0.5 * (q[i] + q[j]);
      try_circle(c, glm::dot(q[i] - c, q[i] - c));
      for (std::size_t l = j + 1; l < n; ++l) {
        const glm::dvec2 a = q[i], b = q[j], d = q[l];
        const double den = 2 * (a.x * (b.y - d.y) + b.x * (d.y - a.y) + d.x * (a.y - b.y));
        if (std::abs(den) < 1e-14) continue;
        const double a2 = glm::dot(a, a), b2 = glm::dot(b, b), d2 = glm::dot(d, d);
        const glm::dvec2 cc((a2 * (b.y - d.y) + b2 * (d.y - a.y) + d2 * (a.y - b.y)) / den,
                            (a2 * (d.x - b.x) + b2 * (a.x - d.x) + d2 * (b.x - a.x)) / den);
        try_circle(cc, glm::dot(a - cc, a - cc));
      }
    }
  return r2best;
}

// For each aspect on a fine grid, the smallest circle of the scaled points: the smallest axis ellipse.
double brute_force_min_area(const std::vector<glm::dvec2>& pts) {
  double best = 1e300;
  for (int step = -800; step <= 800; ++step) {
    const double k = std::exp(step * 0.005);
    std::vector<glm::dvec2> q;
    for (const auto& p : pts) q.push_back({p.x, p.y * k});
    best = std::min(best, std::numbers::pi * brute_force_circle_r2(q) / k);
  }
  return best;
}

std::vector<glm::dvec2> random_cloud(SplitMix64& rng, int n, double sx, double sy, double shift) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i < n; ++i) {
    const double a = rng.uniform(0, 2 * std::numbers::pi), r = std::sqrt(rng.uniform());
    pts.push_back({shift + sx * r * std::cos(a) + 0.3 * sx * rng.uniform(), sy * r * std::sin(a)});
  }
  return pts;
}

// ((x - cx) / rx)^2 + ((y - cy) / ry)^2 from the fields, not AxisEllipse::level.
double level_of(const AxisEllipse& e, const glm::dvec2& p) {
  const double x = (p.x - e.center.x) / e.radius_x, y = (p.y - e.center.y) / e.radius_y;
  return x * x + y * y;
}

// Containment and area judged on the ellipse's fields (level_of, pi rx ry), and tightness: an enclosing
// ellipse of minimum area is, for its aspect, a minimum enclosing circle of the scaled points, which has
// at least two of them on its rim (with one or none it could shrink). The ellipse is within 1e-7 of the
// optimum, then inflated by 2e-6 (enclosing_ellipse.h): the rim points have a level of at least 1 - 1e-5.
// An ellipse 1% too large (levels at most 0.98), one centred off the cloud or one missing a point fails.
TEST(EnclosingEllipse, ContainsEverySampleAndIsWithinTwoPercentOfOptimum) {
  SplitMix64 rng(7);
  for (int trial = 0; trial < 24; ++trial) {
    const int n = 3 + int(rng.next() % 14);
    const double sx = std::exp(rng.uniform(-1.0, 1.0)), sy = std::exp(rng.uniform(-1.5, 1.5));
    const auto pts = random_cloud(rng, n, sx, sy, rng.uniform(-2, 2));
    const AxisEllipse e = min_enclosing_axis_ellipse(pts, 0.0);
    ASSERT_GT(e.radius_x, 0.0) << "trial " << trial;
    ASSERT_GT(e.radius_y, 0.0) << "trial " << trial;
    int on_rim = 0;
    glm::dvec2 lo(1e300), hi(-1e300);
    for (const auto& p : pts) {
      const double level = level_of(e, p);
      EXPECT_LE(level, 1.0) << "trial " << trial << ": a point outside";
      on_rim += level >= 1.0 - 1e-5;
      lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
    EXPECT_GE(on_rim, 2) << "trial " << trial << ": an enclosing ellipse touching fewer than two points is not the smallest";
    EXPECT_TRUE(e.center.x >= lo.x && e.center.x <= hi.x && e.center.y >= lo.y && e.center.y <= hi.y)
        << "trial " << trial << ": the centre of the smallest ellipse lies in the points' bounding box";
    const double area = std::numbers::pi * e.radius_x * e.radius_y;
    EXPECT_NEAR(e.area(), area, 1e-12 * area) << "trial " << trial;
    const double brute = brute_force_min_area(pts);
    ASSERT_LT(brute, 1e300) << "trial " << trial << ": the brute force found no enclosing circle";
    EXPECT_LE(area, 1.02 * brute) << "trial " << trial << " n=" << n;
    EXPECT_GE(area, 0.98 * brute) << "trial " << trial;
  }
}

TEST(EnclosingEllipse, AxisAlignedRectangleCornersGiveTheCircumscribedEllipse) {
  // The minimum-area axis-aligned ellipse through the corners of a w x h box has radii w/sqrt2, h/sqrt2.
  const std::vector<glm::dvec2> pts = {{-3, -1}, {3, -1}, {-3, 1}, {3, 1}};
  const AxisEllipse e = min_enclosing_axis_ellipse(pts, 0.0);
  EXPECT_NEAR(e.radius_x, 3 * std::sqrt(2.0), 1e-4);
  EXPECT_NEAR(e.radius_y, std::sqrt(2.0), 1e-4);
  EXPECT_NEAR(e.center.x, 0.0, 1e-6);
  EXPECT_NEAR(e.center.y, 0.0, 1e-6);
}

TEST(EnclosingEllipse, DegenerateInputsGetTheMinimumRadius) {
  const std::vector<glm::dvec2> one = {{5, 7}};
  AxisEllipse e = min_enclosing_axis_ellipse(one, 0.25);
  EXPECT_EQ(e.radius_x, 0.25);
  EXPECT_EQ(e.radius_y, 0.25);
  EXPECT_EQ(e.center, glm::dvec2(5, 7));

  const std::vector<glm::dvec2> line = {{0, 1}, {1, 1}, {2, 1}, {4, 1}};
  e = min_enclosing_axis_ellipse(line, 0.1);
  EXPECT_GE(e.radius_y, 0.1);
  for (const auto& p : line) EXPECT_LE(e.level(p), 1.0);
  EXPECT_NEAR(e.radius_x, 2.0, 1e-3);  // the segment's half length; a thin ellipse spans it
}

TEST(EnclosingEllipse, FarFromOriginBehavesLikeAtOrigin) {
  SplitMix64 rng(3);
  auto pts = random_cloud(rng, 40, 1.0, 0.4, 0.0);
  const AxisEllipse a = min_enclosing_axis_ellipse(pts, 0.0);
  for (auto& p : pts) p += glm::dvec2(6.4e6, -3e6);
  const AxisEllipse b = min_enclosing_axis_ellipse(pts, 0.0);
  EXPECT_NEAR(a.area(), b.area(), 1e-6 * a.area());
  for (const auto& p : pts) EXPECT_LE(b.level(p), 1.0);
}

TEST(EnclosingCircle, MatchesKnownCircles) {
  const std::vector<glm::dvec2> tri = {{0, 0}, {2, 0}, {1, 1.7320508075688772}};  // equilateral
  const glm::dvec3 c = min_enclosing_circle(tri);
  EXPECT_NEAR(c.z, 2.0 / std::sqrt(3.0), 1e-9);
  const std::vector<glm::dvec2> obtuse = {{0, 0}, {4, 0}, {2, 0.5}};  // the long side's circle
  EXPECT_NEAR(min_enclosing_circle(obtuse).z, 2.0, 1e-12);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

TEST(EnclosingCircle, MatchesBruteForceAlsoWithRepeatedPoints) {
  // Repeated points (duplicated samples) are the degenerate case of Welzl's two-point step: the circle
  // must still be the smallest.
  SplitMix64 rng(5);
  int wrong = 0;
  for (int t = 0; t < 2000; ++t) {
    std::vector<glm::dvec2> p;
    const int n = 3 + int(rng.next() % 14);
    for (int i = 0; i < n; ++i) p.push_back({rng.uniform(-1, 1), 0.3 * rng.uniform(-1, 1)});
    if (t % 2) p.insert(p.end(), p.begin(), p.begin() + n / 2);
    const double r = min_enclosing_circle(p).z, want = std::sqrt(brute_force_circle_r2(p));
    wrong += std::abs(r - want) > 1e-9 * want;
  }
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace ps
