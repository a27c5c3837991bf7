// Cyclic Jacobi rotations (Golub & Van Loan, Matrix Computations, Sec. 8.5): slow per step, but exact
// enough and unconditionally stable, which is what the fitter's degenerate clusters need.
#include "geom/sym_eigen3.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace ps {

namespace {

// The symmetric part of `m` into `a`, divided by a power of two near its largest |entry|, which it
// returns: the division is exact (the same bits, scaled), and keeps the squares the solvers form from
// overflowing (a matrix of 1e250 gave garbage) or underflowing.
double symmetric_scaled(const glm::dmat3& m, double a[3][3]) {
  double big = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      a[r][c] = 0.5 * (m[c][r] + m[r][c]);
      big = std::max(big, std::abs(a[r][c]));
    }
  if (!(big > 0.0) || !std::isfinite(big)) return 1.0;
  int exponent = 0;
  std::frexp(big, &exponent);
  const double scale = std::ldexp(1.0, exponent);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] /= scale;
  return scale;
}

}  // namespace

SymEigen3 sym_eigen3(const glm::dmat3& m) {
  double a[3][3];
  const double scale = symmetric_scaled(m, a);
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0);
        const double s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // V <- V J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }

  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return a[i][i] > a[j][j]; });
  SymEigen3 out;
  for (int i = 0; i < 3; ++i) {
    out.values[i] = a[order[i]][order[i]] * scale;
    out.vectors[i] = glm::normalize(glm::dvec3(v[0][order[i]], v[1][order[i]], v[2][order[i]]));
  }
  out.vectors[2] = glm::normalize(glm::cross(out.vectors[0], out.vectors[1]));  // right-handed
  return out;
}

namespace {

// Unit eigenvector of the symmetric `a` for its simple eigenvalue `lambda`: the longest cross product of
// two rows of a - lambda I (which span the plane the vector is normal to).
glm::dvec3 eigenvector_for(const double a[3][3], double lambda) {
  const glm::dvec3 r0(a[0][0] - lambda, a[0][1], a[0][2]), r1(a[1][0], a[1][1] - lambda, a[1][2]),
      r2(a[2][0], a[2][1], a[2][2] - lambda);
  const glm::dvec3 c[3] = {glm::cross(r0, r1), glm::cross(r0, r2), glm::cross(r1, r2)};
  int best = 0;
  double len2 = glm::dot(c[0], c[0]);
  for (int i = 1; i < 3; ++i)
    if (const double l = glm::dot(c[i], c[i]); l > len2) best = i, len2 = l;
  return len2 > 0.0 ? c[best] / std::sqrt(len2) : glm::dvec3(0, 0, 1);
}

glm::dvec3 times(const double a[3][3], const glm::dvec3& v) {
  return {a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z, a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
          a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z};
}

}  // namespace

SymEigen3 sym_eigen3_closed_form(const glm::dmat3& m) {
  double a[3][3];
  const double scale = symmetric_scaled(m, a);  // entries in [-1, 1]: no overflow or underflow below
  SymEigen3 out;
  out.vectors = glm::dmat3(1.0);
  out.values = glm::dvec3(0.0);

  const double q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
  const double b00 = a[0][0] - q, b11 = a[1][1] - q, b22 = a[2][2] - q;
  const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2])) / 6.0;
  if (!(p2 > 0.0)) {  // a multiple of the identity
    out.values = glm::dvec3(q * scale);
    return out;
  }
  const double p = std::sqrt(p2);
  // det((A - qI) / p) / 2 = cos(3 phi)
  const double c00 = b00 / p, c11 = b11 / p, c22 = b22 / p, c01 = a[0][1] / p, c02 = a[0][2] / p, c12 = a[1][2] / p;
  const double det = c00 * (c11 * c22 - c12 * c12) - c01 * (c01 * c22 - c12 * c02) + c02 * (c01 * c12 - c11 * c02);
  const double phi = std::acos(std::clamp(0.5 * det, -1.0, 1.0)) / 3.0;
  const double l1 = q + 2.0 * p * std::cos(phi), l3 = q + 2.0 * p * std::cos(phi + 2.0 * std::numbers::pi / 3.0);
  const double l2 = 3.0 * q - l1 - l3;

  // The extreme eigenvalue farther from the middle one has a well-conditioned vector; the other two
  // are the 2x2 problem orthogonal to it.
  const bool first_largest = l1 - l2 >= l2 - l3;
  const glm::dvec3 e = eigenvector_for(a, first_largest ? l1 : l3);
  const glm::dvec3 helper = std::abs(e.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(e, helper)), w = glm::cross(e, u);
  const glm::dvec3 au = times(a, u), aw = times(a, w);
  const double auu = glm::dot(u, au), auw = glm::dot(u, aw), aww = glm::dot(w, aw);
  const double theta = 0.5 * std::atan2(2.0 * auw, auu - aww);  // rotation to the 2x2 eigenvectors
  const glm::dvec3 big = std::cos(theta) * u + std::sin(theta) * w, small = -std::sin(theta) * u + std::cos(theta) * w;
  glm::dvec3 v[3] = {e, big, small};
  if (!first_largest) v[0] = big, v[1] = small, v[2] = e;
  double values[3];
  for (int i = 0; i < 3; ++i) values[i] = glm::dot(v[i], times(a, v[i]));
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return values[i] > values[j]; });
  for (int i = 0; i < 3; ++i) {
    out.values[i] = values[order[i]] * scale;
    out.vectors[i] = v[order[i]];
  }
  out.vectors[2] = glm::normalize(glm::cross(out.vectors[0], out.vectors[1]));  // right-handed
  return out;
}

}  // namespace ps
