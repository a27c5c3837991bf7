#include "geom/surface_scale.h"

#include "geom/kdtree.h"
#include "geom/sym_eigen3.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ps {

SurfaceScale measure_surface_scale(const PointSet& points, int k, std::size_t max_probes) {
  SurfaceScale s;
  const std::size_t n = points.size();
  k = std::max(k, 4);
  if (n < std::size_t(k) || max_probes == 0) return s;
  const KdTree tree(points.positions);
  const std::size_t step = std::max<std::size_t>(1, n / max_probes);
  const std::size_t probes = (n + step - 1) / step;
  std::vector<double> noise(probes), spacing(probes), angle(points.has_normals() ? probes : 0);
  tbb::parallel_for(std::size_t(0), probes, [&](std::size_t p) {
    std::vector<Neighbor> nb;
    tree.knn(points.positions[p * step], std::size_t(k), nb);
    glm::dvec3 mean(0.0);
    for (const Neighbor& q : nb) mean += points.positions[q.index];
    mean /= double(nb.size());
    glm::dmat3 cov(0.0);
    for (const Neighbor& q : nb) {
      const glm::dvec3 d = points.positions[q.index] - mean;
      cov += glm::outerProduct(d, d);
    }
    // The smallest eigenvalue of the scatter is the sum of squared distances from the best plane.
    const SymEigen3 eig = sym_eigen3(cov);
    const double residual = std::max(eig.values[2], 0.0);
    noise[p] = std::sqrt(residual / double(nb.size() - 3));
    if (!angle.empty()) {
      const glm::dvec3 n(points.normals[p * step]);
      const double len = glm::length(n);
      const double c = len > 0.0 ? std::abs(glm::dot(n / len, eig.vectors[2])) : 1.0;
      angle[p] = std::acos(std::min(c, 1.0)) * 180.0 / 3.14159265358979323846;
    }
    spacing[p] = nb.size() > 1 ? std::sqrt(nb[1].distance_sq) : 0.0;
  });
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  s.noise = median(noise);
  s.spacing = median(spacing);
  if (!angle.empty()) s.normal_noise_deg = median(angle);
  s.probes = probes;
  return s;
}

double auto_epsilon(const SurfaceScale& scale) { return std::max(3.0 * scale.noise, 0.1 * scale.spacing); }

}  // namespace ps
