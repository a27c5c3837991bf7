#include "geom/convex_hull.h"

#include <algorithm>

namespace ps {

std::vector<glm::dvec2> convex_hull_2d(std::vector<glm::dvec2>& points) {
  std::vector<glm::dvec2> hull;
  if (points.empty()) return hull;
  std::sort(points.begin(), points.end(),
            [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  hull.reserve(2 * points.size());
  auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  // Lower chain left to right, then upper chain right to left; each chain's last vertex is the next one's
  // first, so it is dropped (no vertex twice: Welzl's smallest circle needs distinct boundary points).
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t base = hull.size();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const glm::dvec2& p = pass == 0 ? points[i] : points[points.size() - 1 - i];
      while (hull.size() >= base + 2 && cross(hull[hull.size() - 2], hull.back(), p) <= 0.0) hull.pop_back();
      hull.push_back(p);
    }
    hull.pop_back();
  }
  if (hull.empty()) hull.push_back(points[0]);  // all points at one position
  return hull;
}

}  // namespace ps
