// Both 3x3 symmetric eigensolvers (Jacobi, closed form) against matrices built from a known spectrum:
// A = R diag(l) R^T with R a random rotation, so the truth does not come from either solver. Spectra
// cover the shapes normal estimation meets: generic, planar, exactly planar, collinear, a repeated
// pair, isotropic, zero, and extreme magnitudes.
#include "geom/random.h"
#include "geom/sym_eigen3.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ps {
namespace {

glm::dmat3 random_rotation(SplitMix64& rng) {
  glm::dvec3 a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  glm::dvec3 b(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  a = glm::normalize(a);
  b = glm::normalize(b - glm::dot(a, b) * a);
  return glm::dmat3(a, b, glm::cross(a, b));  // columns
}

struct Case {
  glm::dvec3 values;  // descending
  const char* name;
};

void check(SymEigen3 (*solve)(const glm::dmat3&), const char* solver) {
  SplitMix64 rng(3);
  const std::vector<Case> cases = {
      {{3.0, 2.0, 1.0}, "generic"},         {{1.0, 0.8, 1e-8}, "planar"},     {{1.0, 0.5, 0.0}, "exact plane"},
      {{1.0, 1e-12, 0.0}, "collinear"},     {{1.0, 1.0, 0.1}, "round plane"}, {{1.0, 0.1, 0.1}, "repeated pair"},
      {{2.0, 2.0, 2.0}, "isotropic"},       {{0.0, 0.0, 0.0}, "zero"},        {{4e250, 1e250, 2e249}, "huge"},
      {{4e-250, 1e-250, 2e-251}, "tiny"},   {{1.0, -0.5, -2.0}, "indefinite"}};
  for (const Case& c : cases)
    for (int trial = 0; trial < 200; ++trial) {
      const glm::dmat3 r = random_rotation(rng);
      const glm::dmat3 a = r * glm::dmat3(c.values.x, 0, 0, 0, c.values.y, 0, 0, 0, c.values.z) * glm::transpose(r);
      const SymEigen3 e = solve(a);
      const double big = std::max({std::abs(c.values.x), std::abs(c.values.y), std::abs(c.values.z)});
      for (int i = 0; i < 3; ++i) {
        ASSERT_NEAR(e.values[i], c.values[i], 1e-12 * big + 1e-300) << solver << " " << c.name << " value " << i;
        ASSERT_NEAR(glm::length(e.vectors[i]), 1.0, 1e-12) << solver << " " << c.name;
      }
      ASSERT_NEAR(glm::dot(glm::cross(e.vectors[0], e.vectors[1]), e.vectors[2]), 1.0, 1e-9) << solver << " " << c.name;
      // An eigenvector is determined (up to sign) where its eigenvalue is apart from the others.
      for (int i = 0; i < 3; ++i) {
        double gap = std::numeric_limits<double>::infinity();
        for (int j = 0; j < 3; ++j)
          if (j != i) gap = std::min(gap, std::abs(c.values[i] - c.values[j]));
        if (!(gap > 1e-6 * big)) continue;
        const double cosine = std::abs(glm::dot(e.vectors[i], r[i]));
        ASSERT_GT(cosine, 1.0 - 1e-12) << solver << " " << c.name << " vector " << i;
      }
    }
}

TEST(SymEigen3, JacobiRecoversKnownSpectra) { check(sym_eigen3, "jacobi"); }
TEST(SymEigen3, ClosedFormRecoversKnownSpectra) { check(sym_eigen3_closed_form, "closed form"); }

}  // namespace
}  // namespace ps
