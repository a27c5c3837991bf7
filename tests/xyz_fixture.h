// Samples written as an ASCII .xyz file (x y z, and nx ny nz when the set has normals), an input like any
// user's, with every digit a double holds.
#pragma once

#include "geom/point_set.h"

#include <fstream>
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

}  // namespace ps::test
