#include "geom/surface_scale.h"

#include "geom/kdtree.h"
#include "geom/sym_eigen3.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ps {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

/// Eigen decomposition of the scatter of the neighbours about their mean: the least-squares plane's normal
/// is vectors[2], the sum of squared distances from it values[2].
SymEigen3 scatter(const std::vector<glm::dvec3>& positions, const std::vector<Neighbor>& nb) {
  glm::dvec3 mean(0.0);
  for (const Neighbor& r : nb) mean += positions[r.index];
  mean /= double(nb.size());
  glm::dmat3 cov(0.0);
  for (const Neighbor& r : nb) {
    const glm::dvec3 d = positions[r.index] - mean;
    cov += glm::outerProduct(d, d);
  }
  return sym_eigen3(cov);
}

/// Unit normal of the least-squares plane through the k nearest samples of q (zero when degenerate).
glm::dvec3 plane_normal(const KdTree& tree, const std::vector<glm::dvec3>& positions, const glm::dvec3& q,
                        std::size_t k) {
  thread_local std::vector<Neighbor> nb;
  tree.knn(q, k, nb);
  const SymEigen3 e = scatter(positions, nb);
  return e.values[1] > 1e-12 * e.values[0] ? e.vectors[2] : glm::dvec3(0.0);
}

}  // namespace

SurfaceScale measure_surface_scale(const PointSet& points, int k, std::size_t max_probes) {
  SurfaceScale s;
  const std::size_t n = points.size();
  // Small sets use all their samples as each probe's neighbourhood (a plane needs 4 for a residual).
  k = int(std::min<std::size_t>(std::size_t(std::max(k, 4)), n));
  if (n < 2 || max_probes == 0) return s;
  const KdTree tree(points.positions);
  const std::size_t step = std::max<std::size_t>(1, n / max_probes);
  const std::size_t probes = (n + step - 1) / step;
  std::vector<double> noise(probes), spacing(probes), angle(points.has_normals() ? probes : 0),
      neighbor_angle(probes, -1.0);
  tbb::parallel_for(std::size_t(0), probes, [&](std::size_t p) {
    std::vector<Neighbor> nb;
    tree.knn(points.positions[p * step], std::size_t(k), nb);
    // The smallest eigenvalue of the scatter is the sum of squared distances from the best plane.
    const SymEigen3 eig = scatter(points.positions, nb);
    const double residual = std::max(eig.values[2], 0.0);
    noise[p] = nb.size() > 3 ? std::sqrt(residual / double(nb.size() - 3)) : 0.0;
    if (!angle.empty()) {
      const glm::dvec3 given(points.normals[p * step]);
      const double len = glm::length(given);
      const double c = len > 0.0 ? std::abs(glm::dot(given / len, eig.vectors[2])) : 1.0;
      angle[p] = std::acos(std::min(c, 1.0)) * kDegrees;
    }
    // The probe's normal against its 8 nearest others': the given normals, or each one's own k-NN plane
    // normal where it has none (zero: unknown), which is what normal estimation gives it, orientation aside.
    auto normal_of = [&](std::uint32_t i) -> glm::dvec3 {
      if (points.has_normals()) {
        const glm::dvec3 m(points.normals[i]);
        const double l = glm::length(m);
        if (l > 0.0 && std::isfinite(l)) return m / l;
      }
      return plane_normal(tree, points.positions, points.positions[i], std::size_t(k));
    };
    const glm::dvec3 np = normal_of(std::uint32_t(p * step));
    if (np != glm::dvec3(0.0)) {
      double around[8];
      int m = 0;
      for (std::size_t r = 1; r < nb.size() && m < 8; ++r) {
        const glm::dvec3 q = normal_of(nb[r].index);
        if (q == glm::dvec3(0.0)) continue;
        around[m++] = std::acos(std::min(std::abs(glm::dot(np, q)), 1.0)) * kDegrees;
      }
      if (m > 0) {
        std::nth_element(around, around + m / 2, around + m);
        neighbor_angle[p] = around[m / 2];
      }
    }
    // The nearest sample at another position: duplicated samples do not make the spacing 0.
    spacing[p] = -1.0;
    for (std::size_t r = 1; r < nb.size(); ++r)
      if (nb[r].distance_sq > 0.0) {
        spacing[p] = std::sqrt(nb[r].distance_sq);
        break;
      }
  });
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  s.noise = median(noise);
  std::erase_if(spacing, [](double d) { return d < 0.0; });
  s.spacing = spacing.empty() ? 0.0 : median(spacing);
  if (!angle.empty()) s.normal_noise_deg = median(angle);
  std::erase_if(neighbor_angle, [](double a) { return a < 0.0; });
  if (!neighbor_angle.empty()) s.neighbor_angle_deg = median(neighbor_angle);
  s.probes = probes;
  return s;
}

double auto_epsilon(const SurfaceScale& scale) { return std::max(3.0 * scale.noise, 0.1 * scale.spacing); }

double auto_crease_angle(const SurfaceScale& scale, double floor_deg) {
  return std::clamp(6.0 * scale.neighbor_angle_deg, floor_deg, 90.0);
}

}  // namespace ps
