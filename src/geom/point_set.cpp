#include "geom/point_set.h"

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

}  // namespace ps
