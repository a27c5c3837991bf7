// The noise and spacing that `fit --epsilon auto` reads from the samples: known answers on synthetic sets.
#include "geom/analytic_surfaces.h"
#include "geom/surface_scale.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ps {
namespace {

// A 200 x 200 grid of step h on the plane z = 0.3 x + 0.1 y (tilted: the estimate must not depend on the
// axes), each point moved along the plane's normal by Gaussian noise of deviation sigma.
PointSet noisy_plane(double h, double sigma) {
  PointSet p;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  const glm::dvec3 n = glm::normalize(glm::dvec3(-0.3, -0.1, 1.0));
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i < 200; ++i) {
      const double x = i * h, y = j * h;
      p.positions.push_back(glm::dvec3(x, y, 0.3 * x + 0.1 * y) + (sigma > 0.0 ? noise(rng) : 0.0) * n);
    }
  return p;
}

TEST(SurfaceScale, ReadsGaussianNoiseOnAPlane) {
  for (const double sigma : {0.002, 0.01, 0.03}) {
    const SurfaceScale s = measure_surface_scale(noisy_plane(0.1, sigma));
    EXPECT_NEAR(s.noise, sigma, 0.1 * sigma) << "sigma " << sigma;
    EXPECT_GT(s.probes, 10000u);
    // The tolerance: 3 sigma, or a tenth of the grid's nearest-neighbour step where that is larger.
    const double expected = std::max(3.0 * sigma, 0.01 * std::sqrt(1.01));
    EXPECT_NEAR(auto_epsilon(s), expected, 0.1 * expected) << "sigma " << sigma;
  }
}

TEST(SurfaceScale, ReadsTheSpacingOfAGrid) {
  // On the tilted plane the grid step is 0.1 in x, sqrt(0.1^2 + 0.03^2) along it: the nearest neighbour is
  // the y step, 0.1 x sqrt(1 + 0.1^2).
  const SurfaceScale s = measure_surface_scale(noisy_plane(0.1, 0.0));
  EXPECT_NEAR(s.spacing, 0.1 * std::sqrt(1.01), 1e-9);
  EXPECT_LT(s.noise, 1e-9);
  EXPECT_NEAR(auto_epsilon(s), 0.01 * std::sqrt(1.01), 1e-9);
}

TEST(SurfaceScale, CleanCurvedSurfaceReadsItsSagittaNotNoise) {
  // 100k exact samples of the unit sphere: spacing about sqrt(4 pi / 1e5) = 0.011; the 16 nearest lie
  // within r = 0.025 or so, whose sagitta r^2 / 2 is 3e-4: the noise reads far below the spacing.
  const SurfaceScale s = measure_surface_scale(sample_analytic(AnalyticSurface::sphere, 100000, 3));
  EXPECT_GT(s.spacing, 0.002);
  EXPECT_LT(s.spacing, 0.02);
  EXPECT_LT(s.noise, 0.05 * s.spacing);
}

TEST(SurfaceScale, ReadsTheNormalsOwnNoise) {
  // Exact normals read 0; each normal tilted by exactly 5 degrees (random azimuth) reads 5; no normals, 0.
  PointSet p = noisy_plane(0.1, 0.0);
  EXPECT_EQ(measure_surface_scale(p).normal_noise_deg, 0.0);
  const glm::dvec3 n = glm::normalize(glm::dvec3(-0.3, -0.1, 1.0));
  const glm::dvec3 t = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0))), b = glm::cross(n, t);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> azimuth(0.0, 6.283185307179586);
  const double tilt = 5.0 * 3.141592653589793 / 180.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = azimuth(rng);
    p.normals.push_back(glm::vec3(std::cos(tilt) * n + std::sin(tilt) * (std::cos(a) * t + std::sin(a) * b)));
  }
  EXPECT_NEAR(measure_surface_scale(p).normal_noise_deg, 5.0, 1e-3);
  p.normals.clear();
  p.normals.assign(p.size(), glm::vec3(glm::normalize(n)));
  EXPECT_LT(measure_surface_scale(p).normal_noise_deg, 1e-3);
}

TEST(SurfaceScale, TinySetsUseAllTheirSamples) {
  PointSet p;
  p.positions = {{0, 0, 0}};
  EXPECT_EQ(measure_surface_scale(p).probes, 0u);
  p.positions = {{0, 0, 0}, {1, 0, 0}};
  SurfaceScale s = measure_surface_scale(p);
  EXPECT_EQ(s.noise, 0.0);  // two points lie on every plane through them
  EXPECT_DOUBLE_EQ(s.spacing, 1.0);
  // The 8 corners of a unit cube: each corner's nearest other sample is 1 away.
  p.positions.clear();
  for (int i = 0; i < 8; ++i) p.positions.push_back(glm::dvec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  EXPECT_DOUBLE_EQ(measure_surface_scale(p).spacing, 1.0);
  // Duplicates do not make the spacing 0; a single position does.
  p.positions.insert(p.positions.end(), p.positions.begin(), p.positions.end());
  EXPECT_DOUBLE_EQ(measure_surface_scale(p).spacing, 1.0);
  p.positions.assign(20, glm::dvec3(3.0));
  EXPECT_EQ(measure_surface_scale(p).spacing, 0.0);
}

// Normals of the tilted plane turned by Gaussian tangent components of sigma radians per axis: the angle
// between two independent ones is Rayleigh-distributed with scale sigma * sqrt(2), median
// sigma * sqrt(2) * sqrt(2 ln 2) = 1.665 sigma.
TEST(SurfaceScale, NeighborAngleReadsTheNormalsNoise) {
  const glm::dvec3 n = glm::normalize(glm::dvec3(-0.3, -0.1, 1.0));
  const glm::dvec3 t1 = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0))), t2 = glm::cross(n, t1);
  for (const double sigma : {0.02, 0.1}) {
    PointSet p = noisy_plane(0.1, 0.0);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, sigma);
    for (std::size_t i = 0; i < p.size(); ++i) p.normals.push_back(glm::vec3(glm::normalize(n + g(rng) * t1 + g(rng) * t2)));
    const double expected = 1.6651 * sigma * 180.0 / 3.14159265358979323846;
    EXPECT_NEAR(measure_surface_scale(p).neighbor_angle_deg, expected, 0.1 * expected) << "sigma " << sigma;
  }
  // No normals: each sample's own k-NN plane, which on a clean plane is the plane.
  EXPECT_LT(measure_surface_scale(noisy_plane(0.1, 0.0)).neighbor_angle_deg, 0.01);
  // Position noise makes those planes' normals noisy too.
  EXPECT_GT(measure_surface_scale(noisy_plane(0.1, 0.03)).neighbor_angle_deg, 5.0);
}

TEST(SurfaceScale, AutoCreaseAngleIsSixNeighborAnglesBetween40And90) {
  SurfaceScale s;
  s.neighbor_angle_deg = 2.0;
  EXPECT_EQ(auto_crease_angle(s), 40.0);
  s.neighbor_angle_deg = 10.0;
  EXPECT_EQ(auto_crease_angle(s), 60.0);
  s.neighbor_angle_deg = 20.0;
  EXPECT_EQ(auto_crease_angle(s), 90.0);
  EXPECT_EQ(auto_crease_angle(SurfaceScale{}, 25.0), 25.0);
}

}  // namespace
}  // namespace ps
