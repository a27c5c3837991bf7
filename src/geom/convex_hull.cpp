#include "geom/convex_hull.h"

#include <algorithm>

namespace ps {

namespace {

// Akl-Toussaint: the points extreme along x, y, x + y and x - y span a convex octagon (counter-clockwise);
// whatever lies strictly inside it is no hull vertex and is dropped before the sort. Most of a cluster's
// samples go, in one linear pass.
void drop_interior(std::vector<glm::dvec2>& points) {
  // ext: min x, min x - y (top left), min y, max x + y (top right), max x, max x - y (bottom right),
  // max y, min x + y (bottom left).
  glm::dvec2 ext[8];
  for (glm::dvec2& e : ext) e = points[0];
  for (const glm::dvec2& p : points) {
    if (p.x < ext[0].x) ext[0] = p;
    if (p.x - p.y < ext[1].x - ext[1].y) ext[1] = p;
    if (p.y < ext[2].y) ext[2] = p;
    if (p.x + p.y > ext[3].x + ext[3].y) ext[3] = p;
    if (p.x > ext[4].x) ext[4] = p;
    if (p.x - p.y > ext[5].x - ext[5].y) ext[5] = p;
    if (p.y > ext[6].y) ext[6] = p;
    if (p.x + p.y < ext[7].x + ext[7].y) ext[7] = p;
  }
  // Counter-clockwise: left, bottom left, bottom, bottom right, right, top right, top, top left.
  const glm::dvec2 poly[8] = {ext[0], ext[7], ext[2], ext[5], ext[4], ext[3], ext[6], ext[1]};
  auto strictly_inside = [&](const glm::dvec2& p) {
    for (int k = 0; k < 8; ++k) {
      const glm::dvec2 &a = poly[k], &b = poly[(k + 1) % 8];
      if ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) <= 0.0) return false;  // on or right of an edge
    }
    return true;
  };
  std::erase_if(points, strictly_inside);
}

}  // namespace

std::vector<glm::dvec2> convex_hull_2d(std::vector<glm::dvec2>& points) {
  std::vector<glm::dvec2> hull;
  if (points.empty()) return hull;
  if (points.size() > 16) drop_interior(points);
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
  // All points at one position (or on one line through repeated ends) leave repeats: drop them.
  hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
  while (hull.size() > 1 && hull.front() == hull.back()) hull.pop_back();
  if (hull.empty()) hull.push_back(points[0]);
  return hull;
}

}  // namespace ps
