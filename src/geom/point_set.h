// Point samples as structure-of-arrays: the unit of data every stage passes on.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>

#include <cstddef>
#include <vector>

namespace ps {

/// A batch of surface samples. `positions` is always filled; `normals` and `colors` are either empty
/// (the attribute is absent) or hold exactly one entry per position.
/// A normal equal to the zero vector means "unknown for this sample" (e.g. a zero-length normal in the
/// file); readers count such samples, and normal estimation fills them in.
struct PointSet {
  std::vector<glm::dvec3> positions;  ///< object space, double precision (scans live at 1e6-1e7 m)
  std::vector<glm::vec3> normals;     ///< unit length or zero (= unknown); need not be consistently oriented
  std::vector<glm::u8vec3> colors;    ///< sRGB, 8 bits per channel

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }

  void clear() {
    positions.clear();
    normals.clear();
    colors.clear();
  }

  /// Appends all of `other`. Attributes present in only one side are filled with zero normals /
  /// mid-grey colours so that the invariant above keeps holding.
  void append(const PointSet& other);
};

/// Axis-aligned bounding box in double precision; empty when min > max.
struct Bounds {
  glm::dvec3 min{1e300};
  glm::dvec3 max{-1e300};

  bool empty() const { return min.x > max.x; }
  void extend(const glm::dvec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  /// p inside the box, faces included (false for NaN).
  bool contains(const glm::dvec3& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z && p.z <= max.z;
  }
  glm::dvec3 center() const { return 0.5 * (min + max); }
  glm::dvec3 extent() const { return max - min; }
};

Bounds bounds_of(const std::vector<glm::dvec3>& positions);

/// Drops every sample whose position equals (exactly, -0 = +0) an earlier one's, keeping the first's
/// normal and colour and the order of the rest; returns how many were dropped. Repeated positions (merged
/// scans, LAS coordinates quantized to the millimetre) fold every k-nearest-neighbour query onto fewer
/// distinct points: a sphere with each sample twice got half the automatic epsilon, twice the splats and
/// holes where the cover took the thinned graph for an edge of the data.
std::size_t drop_duplicate_positions(PointSet& points);

}  // namespace ps
