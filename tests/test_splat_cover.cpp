// Covering whole point sets with splats: every sample within epsilon, creases clipped, determinism.
#include "geom/analytic_surfaces.h"
#include "geom/random.h"
#include "splat/cover.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <stdexcept>

namespace ps {
namespace {

// Brute force over all splats: is sample p inside some splat's (clipped) ellipse within eps of its plane?
std::size_t uncovered(const PointSet& pts, const std::vector<Splat>& splats, double eps) {
  std::size_t missing = 0;
  for (const auto& p : pts.positions) {
    bool ok = false;
    for (const Splat& s : splats) {
      if (glm::length(p - s.center) > std::max(s.radius_u(), s.radius_v()) + eps) continue;
      if (std::abs(s.plane_distance(p)) <= eps * (1 + 1e-9) && s.covers(p)) {
        ok = true;
        break;
      }
    }
    missing += !ok;
  }
  return missing;
}

TEST(Cover, SphereEverySampleWithinEpsilon) {
  const PointSet pts = sample_analytic(AnalyticSurface::sphere, 8000, 21);
  for (const double eps : {1e-3, 1e-2}) {
    CoverParams params;
    params.epsilon = eps;
    const Cover c = cover_point_set(pts, params);
    std::cout << "sphere eps " << eps << ": " << c.splats.size() << " splats, "
              << c.stats.mean_cluster_size << " samples per cluster\n";
    EXPECT_EQ(uncovered(pts, c.splats, eps), 0u) << eps;
    EXPECT_LT(c.splats.size(), pts.size() / 4) << eps;
    EXPECT_EQ(c.stats.clipped_splats, 0u) << "a smooth sphere has no creases";
  }
}

// 10000 random samples of the square [-1, 1]^2 at z = 0, normals +z.
PointSet flat_square(std::uint64_t seed) {
  PointSet pts;
  SplitMix64 rng(seed);
  for (int i = 0; i < 10000; ++i) {
    pts.positions.push_back({rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0});
    pts.normals.push_back({0, 0, 1});
  }
  return pts;
}

// The points of a 41 x 41 grid over the splat's (u, v) square that its clipped ellipse keeps.
std::vector<glm::dvec3> kept_points(const Splat& s) {
  std::vector<glm::dvec3> out;
  for (int a = -20; a <= 20; ++a)
    for (int b = -20; b <= 20; ++b) {
      const double u = a / 20.0, v = b / 20.0;
      if (u * u + v * v > 1.0 || !s.kept_by_clips(u, v)) continue;
      out.push_back(s.center + u * glm::dvec3(s.axis_u) + v * glm::dvec3(s.axis_v));
    }
  return out;
}

TEST(Cover, FlatSquareNeedsFewSplats) {
  const PointSet pts = flat_square(4);
  CoverParams params;
  params.epsilon = 1e-4;
  const Cover c = cover_point_set(pts, params);
  std::cout << "flat square: " << c.splats.size() << " splats for 10000 samples\n";
  EXPECT_EQ(uncovered(pts, c.splats, 1e-4), 0u);
  EXPECT_LT(c.splats.size(), 200u);
}

// The share of the splats' kept area (kept_points, weighted by the ellipse's area) that lies outside the
// square [-1, 1]^2 by more than `slack`.
double area_outside_square(const std::vector<Splat>& splats, double slack) {
  double outside = 0.0, total = 0.0;
  for (const Splat& s : splats) {
    const double w = s.radius_u() * s.radius_v();
    for (const glm::dvec3& q : kept_points(s)) {
      total += w;
      if (std::max(std::abs(q.x), std::abs(q.y)) > 1.0 + slack) outside += w;
    }
  }
  return total > 0.0 ? outside / total : 0.0;
}

TEST(Cover, SplatsAtTheEdgeOfTheDataAreClippedThere) {
  // A flat square with no creases: the clusters that reach its edges are truncated disks, whose ellipses
  // would hang over the edge; boundary clip lines cut that off, a margin outside the last samples.
  const PointSet pts = flat_square(5);
  CoverParams params;
  params.epsilon = 1e-4;
  const Cover c = cover_point_set(pts, params);
  const double spacing = 2.0 / 100.0;  // 10000 samples over 2 x 2
  const double outside = area_outside_square(c.splats, spacing);
  std::cout << "flat square: " << c.splats.size() << " splats, " << c.stats.boundary_clip_lines
            << " boundary clip lines, " << 100.0 * outside << "% of the splat area beyond the edges\n";
  EXPECT_EQ(uncovered(pts, c.splats, 1e-4), 0u);
  EXPECT_GT(c.stats.boundary_clip_lines, 0u);
  EXPECT_EQ(c.stats.clip_lines, c.stats.boundary_clip_lines) << "no creases on a plane";
  // Unclipped, the ellipses spill 19% of their area over the edges (measured with these lines disabled);
  // two lines per splat cannot cut three edges, nor a corner's wedge exactly.
  EXPECT_LT(outside, 0.05);
}

TEST(Cover, CubeCreasesAreClippedAndNothingPokesPastAnEdge) {
  const PointSet pts = sample_analytic(AnalyticSurface::cube, 24000, 8);
  CoverParams params;
  params.epsilon = 1e-3;
  const Cover c = cover_point_set(pts, params);
  std::cout << "cube: " << c.splats.size() << " splats, " << c.stats.clipped_splats << " clipped, "
            << c.stats.clip_lines << " clip lines\n";
  EXPECT_EQ(uncovered(pts, c.splats, 1e-3), 0u);
  EXPECT_GT(c.stats.clipped_splats, 0u);
  // Sample each splat's kept area densely: what survives the clip lines must stay on its face, up to a
  // fraction of the sample spacing (~0.004 here).
  std::size_t poking = 0;
  for (const Splat& s : c.splats) {
    const std::vector<glm::dvec3> kept = kept_points(s);
    poking += std::any_of(kept.begin(), kept.end(), [](const glm::dvec3& q) {
      const glm::dvec3 aq = glm::abs(q);
      return std::max({aq.x, aq.y, aq.z}) > 0.5 + 2e-3;
    });
  }
  EXPECT_EQ(poking, 0u) << "splats whose kept part crosses a cube edge";
}

TEST(Cover, DeterministicAndWorksWithoutNormals) {
  PointSet pts = sample_analytic(AnalyticSurface::torus, 5000, 3);
  CoverParams params;
  params.epsilon = 2e-3;
  const Cover a = cover_point_set(pts, params), b = cover_point_set(pts, params);
  ASSERT_EQ(a.splats.size(), b.splats.size());
  for (std::size_t i = 0; i < a.splats.size(); ++i) {
    EXPECT_EQ(a.splats[i].center, b.splats[i].center);
    EXPECT_EQ(a.splats[i].axis_u, b.splats[i].axis_u);
  }
  pts.normals.clear();
  const Cover n = cover_point_set(pts, params);
  EXPECT_EQ(uncovered(pts, n.splats, 2e-3), 0u);
}

TEST(Cover, SharedIndexGivesTheSameCoverAtEveryTolerance) {
  // One CoverIndex serves covers of the same points at several tolerances and crease angles (a node's
  // refits): each must be the splats a cover that built its own index makes, and an index built for
  // other points or another neighbour count is refused.
  const PointSet pts = sample_analytic(AnalyticSurface::cube, 6000, 9);
  const CoverIndex index(pts.positions, CoverParams{}.neighbors);
  for (const double eps : {1e-3, 4e-3, 1.6e-2})
    for (const double crease : {40.0, 180.0}) {
      CoverParams params;
      params.epsilon = eps;
      params.crease_angle_deg = crease;
      const Cover own = cover_point_set(pts, params), shared = cover_point_set(pts, params, {}, {}, &index);
      ASSERT_EQ(own.splats.size(), shared.splats.size()) << eps << " " << crease;
      for (std::size_t i = 0; i < own.splats.size(); ++i) {
        EXPECT_EQ(own.splats[i].center, shared.splats[i].center);
        EXPECT_EQ(own.splats[i].axis_u, shared.splats[i].axis_u);
        EXPECT_EQ(own.splats[i].axis_v, shared.splats[i].axis_v);
        EXPECT_EQ(own.splats[i].clip_count(), shared.splats[i].clip_count());
      }
      EXPECT_EQ(uncovered(pts, shared.splats, eps), 0u);
    }
  CoverParams params;
  params.epsilon = 1e-3;
  const PointSet other = sample_analytic(AnalyticSurface::cube, 6000, 10);
  EXPECT_THROW(cover_point_set(other, params, {}, {}, &index), std::invalid_argument);
  params.neighbors = 12;
  EXPECT_THROW(cover_point_set(pts, params, {}, {}, &index), std::invalid_argument);
}

TEST(Cover, EpsilonZeroStillCoversEverything) {
  const PointSet pts = sample_analytic(AnalyticSurface::sphere, 500, 5);
  CoverParams params;
  params.epsilon = 0.0;
  const Cover c = cover_point_set(pts, params);
  EXPECT_EQ(uncovered(pts, c.splats, 1e-12), 0u);
}

}  // namespace
}  // namespace ps
