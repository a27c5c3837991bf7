// Samples written as an ASCII .xyz file (x y z, and nx ny nz when the set has normals), an input like any
// user's, with every digit a double holds.
#pragma once

#include "geom/analytic_surfaces.h"
#include "geom/point_set.h"

#include <cmath>
#include <fstream>
#include <random>
#include <string>

namespace ps::test {

/// Writes `pts` moved by -`shift` (exact when the shift and the coordinates share a binade's spacing).
inline void write_xyz(const std::string& path, const PointSet& pts, const glm::dvec3& shift = glm::dvec3(0.0)) {
  std::ofstream f(path);
  f.precision(17);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const glm::dvec3 p = pts.positions[i] - shift;
    f << p.x << ' ' << p.y << ' ' << p.z;
    if (pts.has_normals()) f << ' ' << pts.normals[i].x << ' ' << pts.normals[i].y << ' ' << pts.normals[i].z;
    f << '\n';
  }
}

/// A gently curved height field z = 0.5 sin(x / 3) cos(y / 4) sampled on a `side` x `side` grid of step
/// 0.1, no normals, with Gaussian noise of deviation `sigma` in z (a noisy scan whose noise is known).
inline void write_noisy_height_field(const std::string& path, int side, double sigma, unsigned seed) {
  std::ofstream f(path);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  f.precision(17);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const double x = 0.1 * i, y = 0.1 * j;
      f << x << ' ' << y << ' ' << 0.5 * std::sin(x / 3.0) * std::cos(y / 4.0) + noise(rng) << '\n';
    }
}

/// 30k samples of the unit sphere moved radially by Gaussian noise of 0.012 (about the samples' nearest
/// neighbour spacing), written without normals: a smooth surface whose estimated normals are very noisy.
inline void write_noisy_sphere(const std::string& path) {
  PointSet s = sample_analytic(AnalyticSurface::sphere, 30000, 4);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.012);
  for (glm::dvec3& p : s.positions) p *= 1.0 + noise(rng);
  s.normals.clear();
  write_xyz(path, s);
}

}  // namespace ps::test
