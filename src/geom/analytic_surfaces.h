// Samples of analytic surfaces with exact normals: test fixtures, benchmark inputs, generators.
#pragma once

#include "geom/point_set.h"

#include <cstdint>

namespace ps {

/// The surfaces with closed-form normals the tests and benchmarks use.
enum class AnalyticSurface {
  sphere,    ///< unit sphere at the origin; normals outward
  cylinder,  ///< radius 1 around z, z in [-1, 1], no caps; normals radial
  saddle,    ///< z = (x^2 - y^2) / 2 over [-1, 1]^2; normals (-x, y, 1) normalized
  cube,      ///< surface of the cube [-0.5, 0.5]^3; face normals (sharp edges)
  torus,     ///< major radius 1, minor radius 0.35, around z
};

/// `count` samples uniform by area (deterministic for `seed`), with exact unit normals, no colours.
PointSet sample_analytic(AnalyticSurface surface, std::size_t count, std::uint64_t seed);

/// The exact unit normal of `surface` at a point on (or near) it.
glm::dvec3 analytic_normal(AnalyticSurface surface, const glm::dvec3& p);

}  // namespace ps
