// Fitting one Phong splat (Sec. 3): the linear normal field of Eq. 2-4 against constant normals on
// analytic surfaces, the least-norm solutions, and the numerical extremes.
#include "geom/analytic_surfaces.h"
#include "geom/kdtree.h"
#include "geom/random.h"
#include "splat/field_quality.h"
#include "splat/normal_field.h"
#include "splat/splat_fit.h"

#include "splat_oracle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

namespace ps {
namespace {

bool finite(const Splat& s) {
  const double sum = s.center.x + s.center.y + s.center.z + s.axis_u.x + s.axis_u.y + s.axis_u.z + s.axis_v.x +
                     s.axis_v.y + s.axis_v.z + s.normal.x + s.normal.y + s.normal.z + s.alpha + s.beta;
  return std::isfinite(sum);
}

TEST(NormalField, LinearFieldBeatsConstantNormalsFiveTimesOnCurvedSurfaces) {
  for (auto [surface, name] : {std::pair{AnalyticSurface::sphere, "sphere"}, {AnalyticSurface::cylinder, "cylinder"},
                               {AnalyticSurface::saddle, "saddle"}}) {
    // Clusters of the 64 nearest samples around every 97th of 20000 samples with exact normals.
    const FieldErrors e = knn_cluster_field_errors(sample_analytic(surface, 20000, 11), 64, 97);
    const double deg = 180.0 / std::numbers::pi;
    std::cout << name << ": RMS normal angle linear " << e.linear * deg << " deg, constant " << e.constant * deg
              << " deg, ratio " << e.constant / e.linear << "\n";
    EXPECT_GT(e.constant, 5.0 * e.linear) << name;
    EXPECT_GT(e.constant, 0.01) << name << ": clusters too small to show curvature";
  }
}

TEST(NormalField, RecoversAnExactLinearField) {
  // Homogeneous normals x = 0.1 + 0.4 u, y = -0.2 + 0.3 v are reproduced exactly by Eq. 3-4.
  std::vector<glm::dvec2> uv;
  std::vector<glm::dvec3> n;
  SplitMix64 rng(5);
  for (int i = 0; i < 50; ++i) {
    const double u = rng.uniform(-1, 1), v = rng.uniform(-1, 1);
    uv.push_back({u, v});
    const glm::dvec3 h(0.1 + 0.4 * u, -0.2 + 0.3 * v, 1.0);
    n.push_back(glm::normalize(h) * (i % 2 ? 1.0 : -1.0));  // flipped signs cancel
  }
  const LinearNormalField f = fit_linear_normal_field(uv, n, 0.1);
  EXPECT_NEAR(f.x_bar, 0.1, 1e-12);
  EXPECT_NEAR(f.alpha, 0.4, 1e-12);
  EXPECT_NEAR(f.y_bar, -0.2, 1e-12);
  EXPECT_NEAR(f.beta, 0.3, 1e-12);
  EXPECT_EQ(f.used, 50u);
}

TEST(NormalField, SingularSystemsGetTheLeastNormSolution) {
  // One sample: [1 u; u u^2][x; a] = [x1; x1 u] has the least-norm solution x1 (1, u) / (1 + u^2).
  const std::vector<glm::dvec2> uv = {{0.5, -0.25}};
  const std::vector<glm::dvec3> n = {glm::normalize(glm::dvec3(0.2, 0.1, 1.0))};
  const LinearNormalField f = fit_linear_normal_field(uv, n, 0.1);
  EXPECT_NEAR(f.x_bar, 0.2 / 1.25, 1e-12);
  EXPECT_NEAR(f.alpha, 0.2 * 0.5 / 1.25, 1e-12);
  EXPECT_NEAR(f.y_bar, 0.1 / 1.0625, 1e-12);
  EXPECT_NEAR(f.beta, 0.1 * -0.25 / 1.0625, 1e-12);
  // All samples at the same u: alpha is undetermined, the least-norm answer splits the mean.
  const glm::dvec2 x = solve_sym2_least_norm(3, 3 * 0.5, 3 * 0.25, {3 * 0.2, 3 * 0.2 * 0.5});
  EXPECT_NEAR(x.x + 0.5 * x.y, 0.2, 1e-12);
  EXPECT_NEAR(x.x, 0.2 / 1.25, 1e-12);
}

TEST(NormalField, GrazingNormalsAreLeftOutNotDividedBy) {
  std::vector<glm::dvec2> uv = {{-0.5, 0}, {0.5, 0}, {0, 0.5}, {0.2, 0.1}};
  std::vector<glm::dvec3> n = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {1, 0, 1e-9}};
  const LinearNormalField f = fit_linear_normal_field(uv, n, 0.1);
  EXPECT_EQ(f.used, 3u);
  EXPECT_EQ(f.rejected, 1u);
  EXPECT_TRUE(std::isfinite(f.x_bar + f.alpha + f.y_bar + f.beta));
  EXPECT_NEAR(f.x_bar, 0.0, 1e-12);
  // Every normal grazing: the field falls back to the plane normal.
  n = {{1, 0, 0}, {0, 1, 0}, {1, 1, 1e-12}, {-1, 0, 0}};
  const LinearNormalField g = fit_linear_normal_field(uv, n, 0.1);
  EXPECT_EQ(g.used, 0u);
  EXPECT_EQ(g.x_bar + g.alpha + g.y_bar + g.beta, 0.0);
}

TEST(FitSplat, EnclosesItsSamplesAndLiesInTheirPlane) {
  SplitMix64 rng(2);
  std::vector<glm::dvec3> p;
  std::vector<glm::vec3> n;
  for (int i = 0; i < 200; ++i) {
    const double u = rng.uniform(-2, 2), v = rng.uniform(-0.5, 0.5);
    p.push_back({1 + u, 2 + v, 3.0});
    n.push_back({0, 0, 1});
  }
  const SplatFit f = fit_splat(p, n);
  EXPECT_NEAR(std::abs(f.splat.plane_normal().z), 1.0, 1e-12);
  EXPECT_GT(f.splat.plane_normal().z, 0.0);  // oriented like the samples
  EXPECT_LT(f.max_plane_distance, 1e-12);
  for (const auto& q : p) {
    EXPECT_TRUE(f.splat.covers(q, 1e-6));
    EXPECT_TRUE(test::oracle_covers(f.splat, q, 1e-9, 1e-6)) << "by the oracle";
  }
  EXPECT_NEAR(glm::dot(glm::dvec3(f.splat.axis_u), glm::dvec3(f.splat.axis_v)), 0.0, 1e-6);
  EXPECT_FALSE(f.curvature_frame);  // all normals equal: the plane's PCA axes, the long one first
  EXPECT_GT(f.splat.radius_u(), 3.0 * f.splat.radius_v());
  // No normal change: alpha = beta = 0, up to the eigensolver's rounding (the closed-form one is exact to
  // about 1e-15 in the plane's frame, here 2.5e-32 in beta), far below a float's resolution of anything
  // a renderer shades.
  EXPECT_NEAR(f.splat.alpha, 0.0f, 1e-12f);
  EXPECT_NEAR(f.splat.beta, 0.0f, 1e-12f);
}

TEST(FitSplat, TangentAxesFollowPrincipalCurvatureOnACylinder) {
  // On the cylinder the normal varies around z, not along it: U (largest normal change) is horizontal.
  const PointSet pts = sample_analytic(AnalyticSurface::cylinder, 20000, 4);
  const KdTree tree(pts.positions);
  std::vector<Neighbor> nb;
  tree.knn({1, 0, 0}, 100, nb);
  std::vector<glm::dvec3> p;
  std::vector<glm::vec3> n;
  for (const auto& x : nb) p.push_back(pts.positions[x.index]), n.push_back(pts.normals[x.index]);
  const SplatFit f = fit_splat(p, n);
  EXPECT_TRUE(f.curvature_frame);
  const glm::dvec3 U = glm::normalize(glm::dvec3(f.splat.axis_u));
  EXPECT_LT(std::abs(U.z), 0.05);
  EXPECT_GT(std::abs(f.splat.alpha), 0.0f);
  EXPECT_LT(std::abs(f.splat.beta), 0.1 * std::abs(f.splat.alpha));
}

std::vector<glm::dvec3> patch(SplitMix64& rng, int n, double scale, glm::dvec3 offset) {
  std::vector<glm::dvec3> p;
  for (int i = 0; i < n; ++i) {
    const double x = rng.uniform(-1, 1), y = rng.uniform(-1, 1);
    p.push_back(offset + scale * glm::dvec3(x, y, 0.1 * (x * x + 0.5 * y * y)));
  }
  return p;
}

std::vector<glm::vec3> patch_normals(const std::vector<glm::dvec3>& p, double scale, glm::dvec3 offset) {
  std::vector<glm::vec3> n;
  for (const auto& q : p) {
    const glm::dvec3 l = (q - offset) / scale;
    n.push_back(glm::vec3(glm::normalize(glm::dvec3(-0.2 * l.x, -0.1 * l.y, 1.0))));
  }
  return n;
}

TEST(FitSplat, TranslationToTenMillionMetresChangesNothingRelativeToTheCentre) {
  SplitMix64 rng(9);
  const auto p0 = patch(rng, 80, 1.0, glm::dvec3(0.0));
  const auto n0 = patch_normals(p0, 1.0, glm::dvec3(0.0));
  const glm::dvec3 far(1e7, -1e7, 1e7);
  std::vector<glm::dvec3> p1;
  for (const auto& q : p0) p1.push_back(q + far);
  const Splat a = fit_splat(p0, n0).splat, b = fit_splat(p1, n0).splat;
  EXPECT_LT(glm::length(b.center - far - a.center), 1e-8);
  EXPECT_LT(glm::length(a.axis_u - b.axis_u), 1e-5f);
  EXPECT_LT(glm::length(a.axis_v - b.axis_v), 1e-5f);
  EXPECT_LT(glm::length(a.normal - b.normal), 1e-5f);
  EXPECT_NEAR(a.alpha, b.alpha, 1e-5);
  EXPECT_NEAR(a.beta, b.beta, 1e-5);
}

TEST(FitSplat, ScaleInvariantFromMicrometresToThousandsOfKilometres) {
  SplitMix64 rng(10);
  const auto p = patch(rng, 60, 1.0, glm::dvec3(0.0));
  const auto n = patch_normals(p, 1.0, glm::dvec3(0.0));
  const Splat ref = fit_splat(p, n).splat;
  for (const double scale : {1e-6, 1e6}) {
    std::vector<glm::dvec3> q;
    for (const auto& x : p) q.push_back(x * scale);
    const Splat s = fit_splat(q, n).splat;
    ASSERT_TRUE(finite(s));
    EXPECT_NEAR(s.radius_u() / scale, ref.radius_u(), 1e-5 * ref.radius_u()) << scale;
    EXPECT_NEAR(s.radius_v() / scale, ref.radius_v(), 1e-5 * ref.radius_v()) << scale;
    EXPECT_LT(glm::length(s.normal - ref.normal), 1e-5f) << scale;
    EXPECT_NEAR(s.alpha, ref.alpha, 1e-5) << scale;  // alpha, beta are per unit (u, v): scale-free
    EXPECT_NEAR(s.beta, ref.beta, 1e-5) << scale;
  }
}

TEST(FitSplat, TinyClustersAndDegenerateConfigurationsStayFinite) {
  FitOptions opt;
  opt.min_radius = 0.01;
  const glm::vec3 up(0, 0, 1);
  // 1, 2, 3 samples.
  for (int count = 1; count <= 3; ++count) {
    std::vector<glm::dvec3> p;
    std::vector<glm::vec3> n;
    for (int i = 0; i < count; ++i) p.push_back({0.1 * i, 0.05 * i * i, 0}), n.push_back(up);
    const SplatFit f = fit_splat(p, n, opt);
    ASSERT_TRUE(finite(f.splat)) << count;
    EXPECT_GE(f.splat.radius_v(), 0.01 * 0.999) << count;
    EXPECT_NEAR(std::abs(f.splat.plane_normal().z), 1.0, 1e-9) << count;  // normals choose the plane
    for (const auto& q : p) {
      EXPECT_TRUE(f.splat.covers(q, 1e-6)) << count;
      EXPECT_TRUE(test::oracle_covers(f.splat, q, 1e-9, 1e-6)) << count << ": by the oracle";
    }
  }
  // Coincident samples with differing normals.
  {
    std::vector<glm::dvec3> p(5, glm::dvec3(3, 4, 5));
    std::vector<glm::vec3> n = {{0, 0, 1}, {0, 0.1f, 1}, {0.1f, 0, 1}, {0, 0, -1}, {0, 0, 1}};
    for (auto& m : n) m = glm::normalize(m);
    const SplatFit f = fit_splat(p, n, opt);
    ASSERT_TRUE(finite(f.splat));
    EXPECT_EQ(f.splat.center, glm::dvec3(3, 4, 5));
    EXPECT_NEAR(std::abs(f.splat.plane_normal().z), 1.0, 0.01);
  }
  // Collinear samples: the plane contains the line and follows the normals' roll.
  {
    std::vector<glm::dvec3> p;
    std::vector<glm::vec3> n;
    for (int i = 0; i < 10; ++i) p.push_back({double(i), 0, 0}), n.push_back(glm::normalize(glm::vec3(0, 1, 1)));
    const SplatFit f = fit_splat(p, n, opt);
    ASSERT_TRUE(finite(f.splat));
    EXPECT_NEAR(glm::dot(f.splat.plane_normal(), glm::normalize(glm::dvec3(0, 1, 1))), 1.0, 1e-9);
    EXPECT_LT(f.max_plane_distance, 1e-12);
    for (const auto& q : p) {
      EXPECT_TRUE(f.splat.covers(q, 1e-6));
      EXPECT_TRUE(test::oracle_covers(f.splat, q, 1e-9, 1e-6)) << "by the oracle";
    }
  }
  // No normals at all, and unknown (zero) normals.
  {
    SplitMix64 rng(1);
    const auto p = patch(rng, 30, 1.0, glm::dvec3(0.0));
    ASSERT_TRUE(finite(fit_splat(p, {}, opt).splat));
    std::vector<glm::vec3> zero(p.size(), glm::vec3(0.0f));
    ASSERT_TRUE(finite(fit_splat(p, zero, opt).splat));
  }
}

TEST(FitSplat, NoisyNormalsWithFlippedSignsGiveTheSameFieldAsCleanOnes) {
  SplitMix64 rng(12);
  const auto p = patch(rng, 200, 1.0, glm::dvec3(0.0));
  const auto clean = patch_normals(p, 1.0, glm::dvec3(0.0));
  std::vector<glm::vec3> noisy = clean;
  for (std::size_t i = 0; i < noisy.size(); ++i) {
    const glm::vec3 jitter(float(rng.uniform(-0.02, 0.02)), float(rng.uniform(-0.02, 0.02)), 0.0f);
    noisy[i] = glm::normalize(noisy[i] + jitter) * (i % 3 == 0 ? -1.0f : 1.0f);
  }
  const Splat a = fit_splat(p, clean).splat, b = fit_splat(p, noisy).splat;
  ASSERT_TRUE(finite(b));
  EXPECT_GT(glm::dot(a.normal, b.normal), std::cos(0.02f));  // the majority orients the plane
  EXPECT_NEAR(a.alpha, b.alpha, 0.02);
  EXPECT_NEAR(a.beta, b.beta, 0.02);
  // Half of the normals flipped, unequal count: still oriented by the majority, field unchanged.
  EXPECT_LT(normal_field_rms_angle(b, p, clean, false), 0.03);
}

TEST(FitSplat, NormalsNearlyPerpendicularToThePlaneDoNotPoisonTheField) {
  SplitMix64 rng(13);
  const auto p = patch(rng, 100, 1.0, glm::dvec3(0.0));
  auto n = patch_normals(p, 1.0, glm::dvec3(0.0));
  for (std::size_t i = 0; i < n.size(); i += 10) n[i] = glm::normalize(glm::vec3(1.0f, 0.0f, 1e-7f));
  const SplatFit f = fit_splat(p, n);
  ASSERT_TRUE(finite(f.splat));
  EXPECT_EQ(f.normals_rejected, 10u);
  const auto clean = patch_normals(p, 1.0, glm::dvec3(0.0));
  const Splat ref = fit_splat(p, clean).splat;
  EXPECT_NEAR(f.splat.alpha, ref.alpha, 0.05);
  EXPECT_NEAR(f.splat.beta, ref.beta, 0.05);
}

}  // namespace
}  // namespace ps
