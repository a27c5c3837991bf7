#include "splat/field_quality.h"

#include "geom/kdtree.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ps {

FieldErrors knn_cluster_field_errors(const PointSet& points, std::size_t cluster_size, std::size_t stride) {
  FieldErrors e;
  if (!points.has_normals() || points.empty()) return e;
  const KdTree tree(points.positions);
  std::vector<Neighbor> nb;
  std::vector<glm::dvec3> p;
  std::vector<glm::vec3> n;
  double lin2 = 0.0, con2 = 0.0;
  for (std::size_t seed = 0; seed < points.size(); seed += std::max<std::size_t>(stride, 1)) {
    tree.knn(points.positions[seed], cluster_size, nb);
    p.clear();
    n.clear();
    for (const Neighbor& x : nb) p.push_back(points.positions[x.index]), n.push_back(points.normals[x.index]);
    const Splat s = fit_splat(p, n).splat;
    const double l = normal_field_rms_angle(s, p, n, false), c = normal_field_rms_angle(s, p, n, true);
    lin2 += l * l * double(p.size());
    con2 += c * c * double(p.size());
    e.samples += p.size();
    ++e.clusters;
  }
  if (e.samples) {
    e.linear = std::sqrt(lin2 / double(e.samples));
    e.constant = std::sqrt(con2 / double(e.samples));
  }
  return e;
}

CutCoverage cut_coverage(const std::vector<Splat>& splats, const PointSet& points, double epsilon,
                         double crease_angle_deg) {
  const double cos_crease = std::cos(crease_angle_deg * 3.14159265358979323846 / 180.0);
  CutCoverage c;
  c.samples = points.size();
  if (splats.empty()) {
    c.uncovered = points.size();
    return c;
  }
  std::vector<glm::dvec3> centers;
  double reach = 0.0;
  for (const Splat& s : splats) centers.push_back(s.center), reach = std::max({reach, s.radius_u(), s.radius_v()});
  const KdTree tree(centers);
  std::vector<Neighbor> nb;
  double lin = 0.0, con = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3& p = points.positions[i];
    tree.radius(p, reach * 1.001, nb);
    // The splat the sample was fitted to, as near as the splats tell: the one with the nearest centre
    // (clusters grow around their seeds) among those that cover it within epsilon and whose plane is
    // within the crease angle of its normal (a cluster never takes a sample across a crease); near a
    // crease the splat of the other face covers a strip of samples too, within epsilon of its plane.
    // When none is compatible (a splat that gave up its creases), the nearest covering one.
    const Splat* hit = nullptr;
    const Splat* compatible = nullptr;
    const glm::dvec3 truth(points.normals[i]);
    for (const Neighbor& x : nb) {
      const Splat& s = splats[x.index];
      if (std::abs(s.plane_distance(p)) > epsilon || !s.covers(p, 1e-4)) continue;
      if (!hit) hit = &s;
      if (std::abs(glm::dot(s.plane_normal(), truth)) >= cos_crease) {
        compatible = &s;
        break;
      }
    }
    if (compatible) hit = compatible;
    if (!hit) {
      ++c.uncovered;
      continue;
    }
    const glm::dvec2 uv = hit->params(p);
    const double a = std::acos(std::min(1.0, std::abs(glm::dot(hit->normal_at(uv.x, uv.y), truth))));
    const double b = std::acos(std::min(1.0, std::abs(glm::dot(glm::dvec3(hit->normal), truth))));
    lin += a * a, con += b * b, ++n;
  }
  c.rms_linear = std::sqrt(lin / double(std::max<std::size_t>(n, 1)));
  c.rms_constant = std::sqrt(con / double(std::max<std::size_t>(n, 1)));
  return c;
}

OverhangMeter::OverhangMeter(const PointSet& points) : tree_(std::make_unique<KdTree>(points.positions)) {
  std::vector<Neighbor> nb;
  std::vector<double> nearest;
  nearest.reserve(points.size());
  for (const glm::dvec3& p : points.positions) {
    tree_->knn(p, 2, nb);
    if (nb.size() == 2) nearest.push_back(std::sqrt(nb[1].distance_sq));
  }
  if (!nearest.empty()) {
    auto at = nearest.begin() + std::ptrdiff_t(0.99 * double(nearest.size() - 1));
    std::nth_element(nearest.begin(), at, nearest.end());
    gap_ = *at;
  }
}

OverhangMeter::~OverhangMeter() = default;

Overhang splat_overhang(const std::vector<Splat>& splats, const PointSet& points, double threshold, int rings) {
  if (points.empty() || splats.empty() || rings < 1) return {};
  return OverhangMeter(points).measure(splats, threshold, rings);
}

Overhang OverhangMeter::measure(const std::vector<Splat>& splats, double threshold, int rings) const {
  Overhang o;
  o.gap = gap_;
  if (rings < 1) return o;
  std::vector<Neighbor> nb;
  const double beyond = threshold + o.gap;
  std::vector<std::pair<double, double>> weighted;  // (distance, area)
  const std::vector<glm::dvec2> pattern = unit_disc_points(rings, 4 * rings);
  for (const Splat& s : splats) {
    const double ru = s.radius_u(), rv = s.radius_v();
    if (!(ru > 0.0) || !(rv > 0.0)) continue;
    const glm::dvec3 U = glm::dvec3(s.axis_u) / ru, V = glm::dvec3(s.axis_v) / rv;
    const double share = 3.14159265358979323846 * ru * rv / double(pattern.size());
    for (const glm::dvec2& uv : pattern) {
      if (!s.kept_by_clips(uv.x, uv.y)) continue;
      const glm::dvec3 q = s.center + uv.x * ru * U + uv.y * rv * V;
      tree_->knn(q, 1, nb);
      const double d = std::sqrt(nb.front().distance_sq);
      weighted.push_back({d, share});
      o.area += share;
      if (d > beyond) o.area_beyond += share;
      o.max_distance = std::max(o.max_distance, d);
    }
  }
  std::sort(weighted.begin(), weighted.end());
  double acc = 0.0;
  for (const auto& [d, a] : weighted)
    if ((acc += a) >= 0.99 * o.area) {
      o.p99_distance = d;
      break;
    }
  return o;
}

}  // namespace ps
