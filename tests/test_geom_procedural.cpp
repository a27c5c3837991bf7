// Procedural surfaces (geom/procedural.h): exact counts, determinism independent of batching, points on
// the surface with its analytic normal, uniformity by area against closed forms or brute-force quadrature,
// the city's buildings and patches checked against a brute-force scan of the building list, and a
// random-access stream whose memory is the batch's.
#include "geom/analytic_surfaces.h"
#include "geom/procedural.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace ps {
namespace {

constexpr ProceduralSurface kAll[] = {ProceduralSurface::sphere, ProceduralSurface::torus, ProceduralSurface::terrain,
                                      ProceduralSurface::city};

PointSet draw(ProceduralSurface s, std::size_t n, std::uint64_t seed = 7, std::uint64_t first = 0) {
  PointSet out;
  ProceduralSampler(s, seed).sample(first, n, out, true);
  return out;
}

bool same(const PointSet& a, const PointSet& b) {
  return a.positions == b.positions && a.normals == b.normals && a.colors == b.colors;
}

TEST(Procedural, ExactCountsAndUnitNormals) {
  for (const ProceduralSurface s : kAll) {
    const PointSet p = draw(s, 5003);
    ASSERT_EQ(p.positions.size(), 5003u);
    ASSERT_EQ(p.normals.size(), 5003u);
    ASSERT_EQ(p.colors.size(), 5003u);
    PointSet no_colors;
    ProceduralSampler(s, 7).sample(0, 17, no_colors);
    EXPECT_EQ(no_colors.size(), 17u);
    EXPECT_FALSE(no_colors.has_colors());
    EXPECT_EQ(no_colors.positions, std::vector<glm::dvec3>(p.positions.begin(), p.positions.begin() + 17));
    const Bounds box = ProceduralSampler(s, 7).bounds();
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_NEAR(glm::length(p.normals[i]), 1.0f, 1e-6f) << i;
      for (int k = 0; k < 3; ++k) {
        ASSERT_GE(p.positions[i][k], box.min[k] - 1e-12);
        ASSERT_LE(p.positions[i][k], box.max[k] + 1e-12);
      }
    }
  }
}

TEST(Procedural, DeterministicForSeedAndIndependentOfBatching) {
  for (const ProceduralSurface s : kAll) {
    const PointSet whole = draw(s, 20000);  // large enough to run on the TBB pool
    EXPECT_TRUE(same(whole, draw(s, 20000)));
    PointSet pieces;
    for (const auto& [first, n] : std::vector<std::pair<std::size_t, std::size_t>>{{0, 1}, {1, 6000}, {6001, 13999}})
      pieces.append(draw(s, n, 7, first));
    EXPECT_TRUE(same(whole, pieces));
    const PointSet other = draw(s, 20000, 8);
    std::size_t equal = 0;
    for (std::size_t i = 0; i < other.size(); ++i) equal += other.positions[i] == whole.positions[i];
    EXPECT_LT(equal, 10u);
  }
}

TEST(Procedural, RandomAccessFarIntoTheStreamHoldsOnlyTheBatch) {
  // Sample 10^15 + i costs what sample i costs and is the same however it is reached: no state grows.
  const std::uint64_t far = 1'000'000'000'000'000ull;
  for (const ProceduralSurface s : kAll) {
    const ProceduralSampler sampler(s, 3);
    PointSet a, b;
    sampler.sample(far, 100, a, true);
    sampler.sample(far + 40, 60, b, true);
    EXPECT_EQ(a.positions.capacity(), 100u);
    EXPECT_EQ(a.normals.capacity(), 100u);
    EXPECT_EQ(std::vector<glm::dvec3>(a.positions.begin() + 40, a.positions.end()), b.positions);
    EXPECT_EQ(std::vector<glm::u8vec3>(a.colors.begin() + 40, a.colors.end()), b.colors);
  }
}

TEST(Procedural, SphereOnSurfaceWithAnalyticNormalsAndUniform) {
  const PointSet p = draw(ProceduralSurface::sphere, 100000);
  std::size_t cap = 0, octant = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 x = p.positions[i];
    ASSERT_NEAR(glm::length(x), 1.0, 1e-12);
    ASSERT_LT(glm::length(glm::dvec3(p.normals[i]) - analytic_normal(AnalyticSurface::sphere, x)), 1e-6);
    cap += x.z > 0.5;  // Archimedes: the cap z > 1/2 holds a quarter of the area
    octant += x.x > 0 && x.y > 0 && x.z > 0;
  }
  EXPECT_NEAR(double(cap) / double(p.size()), 0.25, 0.007);
  EXPECT_NEAR(double(octant) / double(p.size()), 0.125, 0.006);
  EXPECT_NEAR(ProceduralSampler(ProceduralSurface::sphere, 1).area(), 4.0 * std::numbers::pi, 1e-12);
}

TEST(Procedural, TorusOnSurfaceWithAnalyticNormalsAndUniform) {
  const double r = 0.35;
  const PointSet p = draw(ProceduralSurface::torus, 100000);
  std::size_t outer = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 x = p.positions[i];
    const double ring = std::hypot(x.x, x.y);
    ASSERT_NEAR(std::hypot(ring - 1.0, x.z), r, 1e-12);
    ASSERT_LT(glm::length(glm::dvec3(p.normals[i]) - analytic_normal(AnalyticSurface::torus, x)), 1e-6);
    outer += ring > 1.0;
  }
  // Area of the outer half (cos v > 0) over the whole: (pi R + 2 r) / (2 pi R) with R = 1.
  EXPECT_NEAR(double(outer) / double(p.size()), (std::numbers::pi + 2 * r) / (2 * std::numbers::pi), 0.008);
}

TEST(Procedural, TerrainOnSurfaceNormalsFromFiniteDifferences) {
  const PointSet p = draw(ProceduralSurface::terrain, 20000);
  const double h = 1e-4;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 x = p.positions[i];
    ASSERT_NEAR(x.z, terrain_height(x.x, x.y), 1e-9);
    const double fx = (terrain_height(x.x + h, x.y) - terrain_height(x.x - h, x.y)) / (2 * h);
    const double fy = (terrain_height(x.x, x.y + h) - terrain_height(x.x, x.y - h)) / (2 * h);
    ASSERT_LT(glm::length(glm::dvec3(p.normals[i]) - glm::normalize(glm::dvec3(-fx, -fy, 1.0))), 1e-6) << i;
    ASSERT_LE(std::abs(x.z), kTerrainAmplitude);
  }
}

TEST(Procedural, TerrainUniformByAreaNotByMap) {
  // The area element e = sqrt(1 + |grad z|^2) = 1 / n.z averages to sum(e^2) / sum(e) over samples
  // uniform by area, but to mean(e) over samples uniform on the map; brute-force quadrature on a 500 x 500
  // grid with finite-difference slopes gives both.
  const int grid = 500;
  const double step = 1000.0 / grid, h = 1e-3;
  double sum_e = 0.0, sum_e2 = 0.0, max_slope = 0.0;
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i) {
      const double x = (i + 0.5) * step, y = (j + 0.5) * step;
      const double fx = (terrain_height(x + h, y) - terrain_height(x - h, y)) / (2 * h);
      const double fy = (terrain_height(x, y + h) - terrain_height(x, y - h)) / (2 * h);
      const double e = std::sqrt(1 + fx * fx + fy * fy);
      sum_e += e, sum_e2 += e * e;
      max_slope = std::max(max_slope, std::hypot(fx, fy));
    }
  EXPECT_LE(max_slope, kTerrainMaxSlope);
  const double area = sum_e * step * step;
  EXPECT_NEAR(ProceduralSampler(ProceduralSurface::terrain, 1).area(), area, 1e-4 * area);
  const double by_area = sum_e2 / sum_e, by_map = sum_e / (grid * grid);
  const PointSet p = draw(ProceduralSurface::terrain, 100000);
  double mean = 0.0, mean2 = 0.0;
  for (const glm::vec3& n : p.normals) mean += 1.0 / n.z, mean2 += 1.0 / (double(n.z) * n.z);
  mean /= double(p.size()), mean2 /= double(p.size());
  const double se = std::sqrt((mean2 - mean * mean) / double(p.size()));
  ASSERT_GT(by_area - by_map, 10 * se) << "the terrain is too flat for this test to tell";
  EXPECT_NEAR(mean, by_area, 4 * se) << "by map " << by_map;
}

TEST(Procedural, CityLayoutIsDeterministicDisjointAndIndexed) {
  const CityLayout city(11);
  const std::vector<Building>& b = city.buildings();
  ASSERT_GT(b.size(), 150u);
  EXPECT_EQ(CityLayout(11).buildings().size(), b.size());
  EXPECT_NE(CityLayout(12).buildings().front().x1, b.front().x1);
  double footprint = 0.0, walls = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_GE(b[i].x0, 0.0);
    EXPECT_LE(b[i].x1, 1000.0);
    EXPECT_GE(b[i].y0, 0.0);
    EXPECT_LE(b[i].y1, 1000.0);
    EXPECT_GT(b[i].x1 - b[i].x0, 4.0);
    EXPECT_GT(b[i].y1 - b[i].y0, 4.0);
    EXPECT_GT(b[i].height, 0.0);
    footprint += (b[i].x1 - b[i].x0) * (b[i].y1 - b[i].y0);
    walls += 2 * ((b[i].x1 - b[i].x0) + (b[i].y1 - b[i].y0)) * b[i].height;
    for (std::size_t j = 0; j < i; ++j)  // at least 2 m apart: no shared or hidden walls
      EXPECT_TRUE(b[i].x0 >= b[j].x1 + 2 || b[j].x0 >= b[i].x1 + 2 || b[i].y0 >= b[j].y1 + 2 || b[j].y0 >= b[i].y1 + 2)
          << i << " " << j;
  }
  EXPECT_NEAR(city.footprint_area(), footprint, 1e-6 * footprint);
  EXPECT_NEAR(city.wall_area(), walls, 1e-6 * walls);
  ProceduralSampler sampler(ProceduralSurface::sphere, 5);  // a source of random points
  PointSet probe;
  sampler.sample(0, 20000, probe);
  for (const glm::dvec3& q : probe.positions) {
    const double x = 500.0 + 500.0 * q.x, y = 500.0 + 500.0 * q.y;
    int brute = -1;
    for (std::size_t i = 0; i < b.size(); ++i)
      if (x >= b[i].x0 && x <= b[i].x1 && y >= b[i].y0 && y <= b[i].y1) brute = int(i);
    ASSERT_EQ(city.building_at(x, y), brute) << x << " " << y;
  }
}

TEST(Procedural, CityPointsOnGroundRoofsOrWallsUniformByArea) {
  const std::uint64_t seed = 11;
  const ProceduralSampler sampler(ProceduralSurface::city, seed);
  const CityLayout layout(seed);  // an independent copy of the sampler's
  const std::vector<Building>& b = layout.buildings();
  PointSet p;
  sampler.sample(0, 100000, p, true);
  double roofs = 0.0, walls = 0.0;
  for (const Building& s : b) {
    roofs += (s.x1 - s.x0) * (s.y1 - s.y0);
    walls += 2 * ((s.x1 - s.x0) + (s.y1 - s.y0)) * s.height;
  }
  const double ground = 1e6 - roofs, total = ground + roofs + walls;
  EXPECT_NEAR(sampler.area(), total, 1e-6 * total);
  std::size_t on_ground = 0, on_roof = 0, on_wall = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 x = p.positions[i];
    const glm::vec3 n = p.normals[i];
    const int axis = n.x != 0 ? 0 : n.y != 0 ? 1 : 2;
    ASSERT_EQ(std::abs(n[axis]), 1.0f) << i;  // exactly a face axis
    bool found = false;
    if (axis == 2 && n.z == 1.0f && x.z == 0.0) {  // ground: not inside any footprint
      found = x.x >= 0 && x.x <= 1000 && x.y >= 0 && x.y <= 1000;
      for (const Building& s : b)
        if (x.x >= s.x0 && x.x <= s.x1 && x.y >= s.y0 && x.y <= s.y1) found = false;
      on_ground += found;
    } else if (axis == 2 && n.z == 1.0f) {
      for (const Building& s : b)
        found = found || (x.z == s.height && x.x >= s.x0 && x.x <= s.x1 && x.y >= s.y0 && x.y <= s.y1);
      on_roof += found;
    } else if (axis < 2) {
      const int other = 1 - axis;
      for (const Building& s : b) {
        const double lo[2] = {s.x0, s.y0}, hi[2] = {s.x1, s.y1};
        found = found || (x[axis] == (n[axis] < 0 ? lo[axis] : hi[axis]) && x[other] >= lo[other] &&
                          x[other] <= hi[other] && x.z >= 0 && x.z <= s.height);
      }
      on_wall += found;
    }
    ASSERT_TRUE(found) << "sample " << i << " at " << x.x << " " << x.y << " " << x.z << " is on no face";
  }
  const double n = double(p.size());
  EXPECT_NEAR(double(on_roof) / n, roofs / total, 0.006);
  EXPECT_NEAR(double(on_wall) / n, walls / total, 0.006);
  EXPECT_NEAR(double(on_ground) / n, ground / total, 0.006);
  EXPECT_GT(walls / total, 0.1) << "the city is too flat for this test to tell";
}

TEST(Procedural, NormalNoiseIsGaussianAlongTheNormal) {
  PointSet clean = draw(ProceduralSurface::sphere, 50000), noisy = clean, again = clean;
  add_normal_noise(noisy, 123, 0.01, 9);
  add_normal_noise(again, 123, 0.01, 9);
  EXPECT_TRUE(same(noisy, again));
  EXPECT_EQ(noisy.normals, clean.normals);
  double sum = 0.0, sum2 = 0.0, tangential = 0.0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    const glm::dvec3 d = noisy.positions[i] - clean.positions[i];
    const double along = glm::dot(d, clean.positions[i]);
    sum += along, sum2 += along * along;
    tangential = std::max(tangential, glm::length(d - along * clean.positions[i]));
  }
  const double n = double(clean.size()), mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.01, 0.0003);
  EXPECT_LT(tangential, 1e-8);  // the float normal is unit only to 1e-7
  PointSet tail = PointSet(clean);
  tail.positions.erase(tail.positions.begin(), tail.positions.begin() + 100);
  tail.normals.erase(tail.normals.begin(), tail.normals.begin() + 100);
  tail.colors.clear();
  add_normal_noise(tail, 223, 0.01, 9);
  EXPECT_EQ(tail.positions.front(), noisy.positions[100]);
  PointSet bare;
  bare.positions.resize(3);
  EXPECT_THROW(add_normal_noise(bare, 0, 0.01, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ps
