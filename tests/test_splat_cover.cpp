// Covering whole point sets with splats: every sample within epsilon, creases clipped, determinism.
#include "geom/analytic_surfaces.h"
#include "geom/kdtree.h"
#include "geom/random.h"
#include "splat/clip_lines.h"
#include "splat/cover.h"

#include "splat_oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <stdexcept>

namespace ps {
namespace {

// Brute force over all splats with Splat::covers, the function the cover itself grows and stops by: is
// sample p inside some splat's (clipped) ellipse within eps of its plane?
std::size_t uncovered_by_covers(const PointSet& pts, const std::vector<Splat>& splats, double eps) {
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

// Every sample covered within eps, by both judges: the independent oracle (splat_oracle.h: the paper's
// ellipse and clip lines from the splat's fields, sharing no code with src/splat) and Splat::covers. The
// oracle also needs the frame it assumes: orthogonal axes.
void expect_all_covered(const PointSet& pts, const std::vector<Splat>& splats, double eps) {
  ASSERT_FALSE(splats.empty());
  std::size_t skewed = 0;
  for (const Splat& s : splats) skewed += !(test::oracle_axes_cosine(s) < 1e-5);
  EXPECT_EQ(skewed, 0u) << "splats whose axes are not orthogonal";
  EXPECT_EQ(test::oracle_uncovered(pts.positions, splats, eps), 0u) << "eps " << eps << ", by the oracle";
  EXPECT_EQ(uncovered_by_covers(pts, splats, eps), 0u) << "eps " << eps << ", by Splat::covers";
}

TEST(Cover, SphereEverySampleWithinEpsilon) {
  const PointSet pts = sample_analytic(AnalyticSurface::sphere, 8000, 21);
  for (const double eps : {1e-3, 1e-2}) {
    CoverParams params;
    params.epsilon = eps;
    const Cover c = cover_point_set(pts, params);
    std::cout << "sphere eps " << eps << ": " << c.splats.size() << " splats, "
              << c.stats.mean_cluster_size << " samples per cluster\n";
    expect_all_covered(pts, c.splats, eps);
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
  expect_all_covered(pts, c.splats, 1e-4);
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
  expect_all_covered(pts, c.splats, 1e-4);
  EXPECT_GT(c.stats.boundary_clip_lines, 0u);
  EXPECT_EQ(c.stats.clip_lines, c.stats.boundary_clip_lines) << "no creases on a plane";
  // Unclipped, the ellipses spill 19% of their area over the edges (measured with these lines disabled);
  // two lines per splat cannot cut three edges, nor a corner's wedge exactly.
  EXPECT_LT(outside, 0.05);
}

// A set whose surface goes on past its own samples, in the context, but ends there inside the reach of its
// splats (a side face running on past its node's cell up to a crease, a chunk's surface past its halo):
// the boundary lines stand past the context's samples, where the data ends, not past the set's own (that
// would cut into surface the context shows) and not nowhere (which let the splats hang over the end).
TEST(Cover, LinesStandWhereTheContextsSamplesEnd) {
  const PointSet square = flat_square(6);
  constexpr double kBand = 0.03;
  PointSet own;  // x <= 0; the context adds the band 0 < x <= kBand and nothing beyond
  std::vector<glm::dvec3> around;
  for (std::size_t i = 0; i < square.size(); ++i) {
    const glm::dvec3& p = square.positions[i];
    if (p.x <= 0.0) own.positions.push_back(p), own.normals.push_back(square.normals[i]);
  }
  around = own.positions;
  for (const glm::dvec3& p : square.positions)
    if (p.x > 0.0 && p.x <= kBand) around.push_back(p);
  const KdTree tree(around);
  CoverParams params;
  params.epsilon = 1e-4;
  params.max_radius = 0.5;  // splats of a curved surface's size, not the whole half square
  const Cover c = cover_point_set(own, params, {}, CoverContext{&around, &tree});
  expect_all_covered(own, c.splats, 1e-4);
  const double spacing = 2.0 / 100.0;  // 10000 samples over 2 x 2
  std::size_t cut_the_context = 0;
  double past = 0.0, total = 0.0, farthest = -1.0;  // kept area beyond the end (as area_outside_square)
  for (const Splat& s : c.splats) {
    for (const glm::dvec3& q : kept_points(s)) {
      total += s.radius_u() * s.radius_v();
      if (std::abs(q.y) > 0.5) continue;  // not the corners (two lines cannot cut three edges)
      farthest = std::max(farthest, q.x);
      if (q.x > kBand + spacing) past += s.radius_u() * s.radius_v();
    }
    // Every sample of the band under a splat's ellipse is kept by its lines (judged by splat_oracle.h).
    for (std::size_t i = own.size(); i < around.size(); ++i) {
      const test::OracleFootprint f = test::oracle_footprint(s, around[i]);
      cut_the_context += f.valid && f.level <= 1.0 && f.clipped;
    }
  }
  std::cout << c.splats.size() << " splats, " << c.stats.boundary_clip_lines << " boundary lines; kept area past x = "
            << kBand + spacing << ": " << 100.0 * past / total << "%, farthest " << farthest
            << ", band samples cut: " << cut_the_context << "\n";
  // With a line dropped wherever anything lay beyond it (the rule before): 2.1% past, farthest 0.187;
  // with the context ignored, lines past the set's own samples: 67 band samples cut.
  EXPECT_LT(past / total, 0.01);
  EXPECT_LT(farthest, kBand + 5.0 * spacing);
  EXPECT_EQ(cut_the_context, 0u);
}

// CoverContext's packed normals: within 0.01 degrees of the unit normal, any direction (the octahedral
// map's fold included), and (0, 0, 0) stays unknown.
TEST(Cover, PackedNormalsKeepTheirDirection) {
  SplitMix64 rng(5);
  double worst = 0.0;
  std::vector<glm::dvec3> cases = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {1, 1, -1}, {-1, -1, -1}};
  for (int i = 0; i < 20000; ++i) cases.push_back({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
  for (const glm::dvec3& c : cases) {
    if (glm::length(c) < 1e-3) continue;
    const glm::dvec3 n = glm::normalize(c);
    const glm::dvec3 back = unpack_normal(pack_normal(glm::vec3(n)));
    EXPECT_NEAR(glm::length(back), 1.0, 1e-12);
    worst = std::max(worst, std::acos(std::clamp(glm::dot(n, back), -1.0, 1.0)) * 180.0 / std::numbers::pi);
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(pack_normal(glm::vec3(0.0f)), kUnknownNormal);
  EXPECT_EQ(unpack_normal(kUnknownNormal), glm::dvec3(0.0));
  EXPECT_EQ(pack_normal(glm::vec3(NAN, 0.0f, 1.0f)), kUnknownNormal);
}

// A convex crease along the set's border (a store node's face): the set is the floor z = 0, x <= 0; the
// face beyond, folded down by 60 degrees (past the 40-degree crease angle), is only in the context. Its
// samples with their normals witness the crease, and no floor splat keeps anything past it; with the
// context's positions alone (no normals) the floor's splats reach over the fold, as a store's did
// wherever a crease ran along a node face (libcgal-demo's octahedron, whose eight faces are the eight
// octants: 25% of its silhouette pixels wrong).
TEST(Cover, CreasesAlongTheSetsBorderAreWitnessedByTheContext) {
  const double fold = 60.0 * std::numbers::pi / 180.0;
  const glm::dvec3 down(std::cos(fold), 0.0, -std::sin(fold)), beyond_normal(std::sin(fold), 0.0, std::cos(fold));
  SplitMix64 rng(11);
  PointSet own;
  std::vector<glm::dvec3> around;
  std::vector<std::uint32_t> normals;
  for (int i = 0; i < 6000; ++i) {
    own.positions.push_back({rng.uniform(-1, 0), rng.uniform(-1, 1), 0.0});
    own.normals.push_back({0, 0, 1});
    around.push_back(own.positions.back());
    normals.push_back(pack_normal(own.normals.back()));
  }
  for (int i = 0; i < 6000; ++i) {
    around.push_back(rng.uniform(1e-6, 1.0) * down + glm::dvec3(0.0, rng.uniform(-1, 1), 0.0));
    normals.push_back(pack_normal(glm::vec3(beyond_normal)));
  }
  const KdTree tree(around);
  CoverParams params;
  params.epsilon = 1e-4;
  params.max_radius = 0.5;
  // Splats whose kept part reaches past the fold (x > 1e-3), and the farthest x kept: judged on a grid over
  // each ellipse by splat_oracle.h, which shares no code with the cover.
  auto past_the_fold = [](const Cover& c, double& farthest) {
    std::size_t poking = 0;
    farthest = -1.0;
    for (const Splat& s : c.splats) {
      bool pokes = false;
      for (int a = -20; a <= 20; ++a)
        for (int b = -20; b <= 20; ++b) {
          const glm::dvec3 q = s.center + a / 20.0 * glm::dvec3(s.axis_u) + b / 20.0 * glm::dvec3(s.axis_v);
          const test::OracleFootprint f = test::oracle_footprint(s, q);
          if (!f.valid || f.level > 1.0 || f.clipped || std::abs(q.y) > 0.9) continue;
          farthest = std::max(farthest, q.x);
          pokes |= q.x > 1e-3;
        }
      poking += pokes;
    }
    return poking;
  };
  const Cover with = cover_point_set(own, params, {}, CoverContext{&around, &tree, nullptr, 0, &normals});
  const Cover without = cover_point_set(own, params, {}, CoverContext{&around, &tree});
  expect_all_covered(own, with.splats, 1e-4);
  double far_with = 0.0, far_without = 0.0;
  const std::size_t poking_with = past_the_fold(with, far_with), poking_without = past_the_fold(without, far_without);
  std::cout << with.splats.size() << " splats, " << poking_with << " past the fold (farthest x " << far_with
            << "); without the context's normals " << without.splats.size() << ", " << poking_without << " (" << far_without
            << ")\n";
  EXPECT_EQ(poking_with, 0u);
  EXPECT_LT(far_with, 1e-3);
  EXPECT_GT(poking_without, 0u) << "the case must need the context's witnesses";
}

// A crease angle of 0 makes every other normal a witness of another side: the grouping of witnesses
// into sides once never ended there (|n . n| rounds below cos 0 = 1 for a tilted face's normal, so the
// first witness did not join its own side). A cube turned off the axes, one exact normal a face.
TEST(Cover, ACreaseAngleOfZeroFinishesAndCoversEverySample) {
  PointSet pts = sample_analytic(AnalyticSurface::cube, 3000, 4);
  const double a = 0.3, b = 0.7;
  const glm::dmat3 rz(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  const glm::dmat3 rx(1, 0, 0, 0, std::cos(b), std::sin(b), 0, -std::sin(b), std::cos(b));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts.positions[i] = rx * rz * pts.positions[i];
    pts.normals[i] = glm::vec3(rx * rz * glm::dvec3(pts.normals[i]));
  }
  CoverParams params;
  params.epsilon = 1e-2;
  params.crease_angle_deg = 0.0;
  const Cover c = cover_point_set(pts, params);
  expect_all_covered(pts, c.splats, 1e-2);
}

TEST(Cover, CubeCreasesAreClippedAndNothingPokesPastAnEdge) {
  const PointSet pts = sample_analytic(AnalyticSurface::cube, 24000, 8);
  CoverParams params;
  params.epsilon = 1e-3;
  const Cover c = cover_point_set(pts, params);
  std::cout << "cube: " << c.splats.size() << " splats, " << c.stats.clipped_splats << " clipped, "
            << c.stats.clip_lines << " clip lines\n";
  expect_all_covered(pts, c.splats, 1e-3);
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

// Two slots a splat: a line that cuts the side one already cuts (within 5 degrees) shares its slot, the
// deeper of the two kept, so the other slot stays free for another crease or a boundary.
TEST(ClipLines, OneSlotASide) {
  auto line = [](double deg, double c) {
    const double t = deg * std::numbers::pi / 180.0;
    return ClipLine{float(std::cos(t)), float(std::sin(t)), float(c)};
  };
  Splat s;
  EXPECT_TRUE(add_clip_line(s, line(0, 0.5)));
  EXPECT_TRUE(add_clip_line(s, line(2, 0.3)));   // deeper, 2 degrees off: takes the slot
  EXPECT_TRUE(add_clip_line(s, line(-3, 0.6)));  // shallower, same side: nothing changes
  EXPECT_EQ(s.clip_count(), 1);
  EXPECT_FLOAT_EQ(s.clip[0].c, 0.3f);
  EXPECT_FLOAT_EQ(s.clip[0].b, float(std::sin(2 * std::numbers::pi / 180.0)));
  EXPECT_TRUE(add_clip_line(s, line(12, 0.1)));  // 10 degrees from it: another line
  EXPECT_EQ(s.clip_count(), 2);
  EXPECT_FALSE(add_clip_line(s, line(90, 0.2)));  // a third side: the shallowest of the three goes
  EXPECT_FLOAT_EQ(s.clip[0].c, 0.2f);
  EXPECT_FLOAT_EQ(s.clip[1].c, 0.1f);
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
  expect_all_covered(pts, n.splats, 2e-3);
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
      expect_all_covered(pts, shared.splats, eps);
    }
  CoverParams params;
  params.epsilon = 1e-3;
  const PointSet other = sample_analytic(AnalyticSurface::cube, 6000, 10);
  EXPECT_THROW(cover_point_set(other, params, {}, {}, &index), std::invalid_argument);
  params.neighbors = 12;
  EXPECT_THROW(cover_point_set(pts, params, {}, {}, &index), std::invalid_argument);
}

// The k nearest others of positions[i] among positions[lo, hi), nearest first, by brute force (no tree).
std::vector<std::uint32_t> brute_knn(const std::vector<glm::dvec3>& positions, std::size_t i, std::size_t lo,
                                     std::size_t hi, std::size_t k) {
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::size_t j = lo; j < hi; ++j)
    if (j != i) all.push_back({glm::dot(positions[j] - positions[i], positions[j] - positions[i]), std::uint32_t(j)});
  std::sort(all.begin(), all.end());
  std::vector<std::uint32_t> out;
  for (std::size_t r = 0; r < std::min(k, all.size()); ++r) out.push_back(all[r].second);
  return out;
}

TEST(Cover, BorrowedIndexIsTheRangesOwnNeighbourhood) {
  // A store chunk's leaf borrows the chunk's tree and k-NN lists (CoverIndex's shared form). Judged by
  // brute force: each sample's graph row must be its 8 nearest others within the leaf's range, the
  // k-th distance theirs, and radius queries exactly the range's samples within the radius; with the
  // lists, without them (inputs with normals), and with lists too short to hold 8 of the range (samples
  // on the range's border, where the widened searches take over).
  PointSet all = sample_analytic(AnalyticSurface::sphere, 3000, 21);
  // Three ranges: the samples with x < 0.1 (a leaf), a thin slab 0.1 <= x < 0.13 (whose nearest others
  // mostly lie outside it: the searches widen, then the range's own tree answers) and the rest.
  auto slab = [](const glm::dvec3& p) { return p.x < 0.1 ? 0 : p.x < 0.13 ? 1 : 2; };
  std::stable_sort(all.positions.begin(), all.positions.end(),
                   [&](const glm::dvec3& a, const glm::dvec3& b) { return slab(a) < slab(b); });
  std::size_t ends[3] = {0, 0, 0};
  for (const glm::dvec3& p : all.positions) ++ends[slab(p)];
  ends[1] += ends[0];
  ends[2] += ends[1];
  ASSERT_GT(ends[0], 1000u);
  ASSERT_GT(ends[1] - ends[0], 20u);
  const KdTree tree(all.positions);
  std::vector<std::uint32_t> lists16(all.size() * 16);
  for (std::size_t i = 0; i < all.size(); ++i) {
    std::vector<std::uint32_t> row = brute_knn(all.positions, i, 0, all.size(), 15);
    lists16[i * 16] = std::uint32_t(i);
    std::copy(row.begin(), row.end(), lists16.begin() + std::ptrdiff_t(i * 16 + 1));
  }
  std::vector<std::uint32_t> lists9(all.size() * 9);  // too short for many border samples
  for (std::size_t i = 0; i < all.size(); ++i) std::copy_n(lists16.begin() + std::ptrdiff_t(i * 16), 9, lists9.begin() + std::ptrdiff_t(i * 9));
  const std::vector<std::uint32_t> none;
  struct Case {
    const std::vector<std::uint32_t>* lists;
    int k;
  };
  for (const Case c : {Case{&lists16, 16}, Case{&lists9, 9}, Case{&none, 0}, Case{nullptr, 0}})
    for (const auto& [lo, hi] : {std::pair<std::size_t, std::size_t>{0, ends[0]}, {ends[0], ends[1]}, {ends[1], ends[2]}}) {
      const std::vector<glm::dvec3> range(all.positions.begin() + std::ptrdiff_t(lo), all.positions.begin() + std::ptrdiff_t(hi));
      const CoverContext context{&all.positions, &tree, c.lists, c.k};
      const CoverIndex index(range, 8, context, lo);
      ASSERT_EQ(index.graph().k, 8);
      for (std::size_t i = 0; i < range.size(); ++i) {
        const std::vector<std::uint32_t> want = brute_knn(all.positions, lo + i, lo, hi, 8);
        ASSERT_EQ(want.size(), 8u);
        const auto row = index.graph().row(i);
        for (std::size_t j = 0; j < 8; ++j) ASSERT_EQ(row[j] + lo, want[j]) << "list k " << c.k << " sample " << i;
        EXPECT_FLOAT_EQ(index.graph().kth_distance[i], float(glm::length(all.positions[want[7]] - range[i])));
      }
      for (std::size_t i = 0; i < range.size(); i += 97) {
        std::vector<Neighbor> got;
        index.radius(range[i], 0.15, got);
        std::vector<std::uint32_t> ids;
        for (const Neighbor& nb : got) ids.push_back(nb.index);
        std::sort(ids.begin(), ids.end());
        std::vector<std::uint32_t> expect;
        for (std::size_t j = 0; j < range.size(); ++j)
          if (glm::length(range[j] - range[i]) <= 0.15) expect.push_back(std::uint32_t(j));
        EXPECT_EQ(ids, expect) << "sample " << i;
      }
    }
  std::vector<glm::dvec3> too_long(all.positions.begin(), all.positions.begin() + 10);
  EXPECT_THROW(CoverIndex(too_long, 8, CoverContext{&all.positions, &tree}, all.size() - 5), std::invalid_argument);
}

TEST(Cover, EpsilonZeroStillCoversEverything) {
  const PointSet pts = sample_analytic(AnalyticSurface::sphere, 500, 5);
  CoverParams params;
  params.epsilon = 0.0;
  const Cover c = cover_point_set(pts, params);
  expect_all_covered(pts, c.splats, 1e-12);
}


// The oracle itself, on splats whose geometry is known by hand, so that "0 uncovered" means something:
// an ellipse of radii 2 and 0.5 in the plane z = 3, then the same turned by 45 degrees about z and tilted.
TEST(CoverOracle, JudgesHandMadeSplats) {
  Splat s;
  s.center = {1.0, 2.0, 3.0};
  s.axis_u = {2.0f, 0.0f, 0.0f};
  s.axis_v = {0.0f, 0.5f, 0.0f};
  const double eps = 1e-3;
  EXPECT_TRUE(test::oracle_covers(s, {1.0 + 1.9, 2.0, 3.0}, eps));
  EXPECT_FALSE(test::oracle_covers(s, {1.0 + 2.1, 2.0, 3.0}, eps)) << "beyond the long radius";
  EXPECT_TRUE(test::oracle_covers(s, {1.0, 2.0 + 0.49, 3.0 + 0.0009}, eps));
  EXPECT_FALSE(test::oracle_covers(s, {1.0, 2.0 + 0.51, 3.0}, eps)) << "beyond the short radius";
  EXPECT_FALSE(test::oracle_covers(s, {1.0, 2.0, 3.0 + 0.0011}, eps)) << "off the plane";
  EXPECT_TRUE(test::oracle_covers(s, {1.0 + 1.2, 2.0 + 0.35, 3.0}, eps));    // 0.36 + 0.49 = 0.85
  EXPECT_FALSE(test::oracle_covers(s, {1.0 + 1.5, 2.0 + 0.35, 3.0}, eps));   // 0.5625 + 0.49 > 1
  s.clip[0] = {1.0f, 0.0f, 0.0f};  // keeps u >= 0
  EXPECT_TRUE(test::oracle_covers(s, {1.0 + 0.5, 2.0, 3.0}, eps));
  EXPECT_FALSE(test::oracle_covers(s, {1.0 - 0.5, 2.0, 3.0}, eps)) << "clipped";
  s.clip[1] = {0.0f, -1.0f, 0.5f};  // keeps v <= 0.5, v in units of the 0.5 radius
  EXPECT_TRUE(test::oracle_covers(s, {1.0 + 0.5, 2.0 + 0.2, 3.0}, eps));
  EXPECT_FALSE(test::oracle_covers(s, {1.0 + 0.5, 2.0 + 0.3, 3.0}, eps)) << "clipped by the second line";

  Splat t;  // u along (1, 1, 0) / sqrt2 with radius 2, v along (-1, 1, 1) / sqrt3 with radius 0.5
  t.center = {-4.0, 0.5, 10.0};
  const glm::dvec3 eu = glm::dvec3(1, 1, 0) / std::sqrt(2.0), ev = glm::dvec3(-1, 1, 1) / std::sqrt(3.0);
  t.axis_u = glm::vec3(2.0 * eu);
  t.axis_v = glm::vec3(0.5 * ev);
  const glm::dvec3 n = glm::normalize(glm::cross(eu, ev));
  EXPECT_LT(test::oracle_axes_cosine(t), 1e-7);
  for (const double along : {0.0, 0.5, 0.9})
    for (const double off : {0.0, 0.9e-3, -0.9e-3}) {
      const glm::dvec3 q = t.center + along * 2.0 * eu + 0.3 * 0.5 * ev + off * n;
      EXPECT_TRUE(test::oracle_covers(t, q, eps)) << along << " " << off;  // level along^2 + 0.09 < 1
      EXPECT_FALSE(test::oracle_covers(t, q + 2.5e-3 * n, eps)) << along << " " << off;
    }
  EXPECT_FALSE(test::oracle_covers(t, t.center + 1.0 * 2.0 * eu + 0.3 * 0.5 * ev, eps));  // 1.09
  EXPECT_FALSE(test::oracle_covers(t, t.center + 2.0 * ev, eps)) << "the long radius along the short axis";
  Splat zero = t;
  zero.axis_v = glm::vec3(0.0f);
  EXPECT_FALSE(test::oracle_covers(zero, zero.center, eps)) << "no ellipse without a radius";
}

// The oracle catches covers that are not: the same splats shrunk by 20%, moved off their planes by twice
// epsilon, or with their clip lines turned around, leave samples uncovered (and Splat::covers agrees).
TEST(CoverOracle, FindsTheSamplesOfBrokenCovers) {
  const PointSet pts = sample_analytic(AnalyticSurface::cube, 6000, 12);
  CoverParams params;
  params.epsilon = 1e-3;
  const Cover c = cover_point_set(pts, params);
  expect_all_covered(pts, c.splats, 1e-3);
  ASSERT_GT(c.stats.clipped_splats, 0u);
  std::vector<Splat> shrunk = c.splats, moved = c.splats, flipped = c.splats;
  for (Splat& s : shrunk) s.axis_u *= 0.8f, s.axis_v *= 0.8f;
  for (Splat& s : moved) s.center += 2e-3 * glm::normalize(glm::cross(glm::dvec3(s.axis_u), glm::dvec3(s.axis_v)));
  for (Splat& s : flipped)
    for (ClipLine& l : s.clip)
      if (l.active()) l = {-l.a, -l.b, -l.c};
  for (const auto& [name, splats] :
       {std::pair{"shrunk", &shrunk}, std::pair{"moved", &moved}, std::pair{"flipped", &flipped}}) {
    const std::size_t oracle = test::oracle_uncovered(pts.positions, *splats, 1e-3);
    const std::size_t covers = uncovered_by_covers(pts, *splats, 1e-3);
    std::cout << name << ": " << oracle << " uncovered by the oracle, " << covers << " by Splat::covers\n";
    EXPECT_GT(oracle, 0u) << name;
    EXPECT_EQ(oracle, covers) << name;
  }
  EXPECT_GT(test::oracle_uncovered(pts.positions, moved, 1e-3), pts.size() / 2) << "off every plane";
}

}  // namespace
}  // namespace ps
