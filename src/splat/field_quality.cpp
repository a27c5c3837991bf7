#include "splat/field_quality.h"

#include "geom/kdtree.h"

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

}  // namespace ps
