#include "geom/point_set.h"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace ps {

void PointSet::append(const PointSet& other) {
  const std::size_t before = size();
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  const bool want_normals = has_normals() || other.has_normals();
  const bool want_colors = has_colors() || other.has_colors();
  if (want_normals) {
    normals.resize(before, glm::vec3(0.0f));
    if (other.has_normals())
      normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    normals.resize(size(), glm::vec3(0.0f));
  }
  if (want_colors) {
    colors.resize(before, glm::u8vec3(128));
    if (other.has_colors()) colors.insert(colors.end(), other.colors.begin(), other.colors.end());
    colors.resize(size(), glm::u8vec3(128));
  }
}

Bounds bounds_of(const std::vector<glm::dvec3>& positions) {
  Bounds b;
  for (const auto& p : positions) b.extend(p);
  return b;
}

std::size_t drop_duplicate_positions(PointSet& points) {
  const std::size_t n = points.size();
  if (n < 2) return 0;
  auto key = [&](std::uint32_t i) {  // + 0.0 turns -0 into +0
    const glm::dvec3& p = points.positions[i];
    return std::tuple(p.x + 0.0, p.y + 0.0, p.z + 0.0);
  };
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const auto ka = key(a), kb = key(b);
    return ka < kb || (ka == kb && a < b);
  });
  std::vector<std::uint8_t> drop(n, 0);
  std::size_t dropped = 0;
  for (std::size_t r = 1; r < n; ++r)
    if (key(order[r]) == key(order[r - 1])) drop[order[r]] = 1, ++dropped;  // a later index of the same position
  if (!dropped) return 0;
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (drop[i]) continue;
    points.positions[w] = points.positions[i];
    if (points.has_normals()) points.normals[w] = points.normals[i];
    if (points.has_colors()) points.colors[w] = points.colors[i];
    ++w;
  }
  points.positions.resize(w);
  if (points.has_normals()) points.normals.resize(w);
  if (points.has_colors()) points.colors.resize(w);
  return dropped;
}

}  // namespace ps
