// The convex hull of points in the plane (Andrew's monotone chain), for the questions that only the hull
// can answer: support lines in given directions (the cover's boundary clip lines) and the smallest
// enclosing circle or ellipse (the splat fit), both far cheaper on the hull's few vertices than on every
// sample.
#pragma once

#include <glm/glm.hpp>

#include <vector>

namespace ps {

/// The hull's vertices in counter-clockwise order, each once (duplicates and collinear points on its edges
/// left out; all points at one position: that one). `points` is reordered and may lose points that lie
/// strictly inside the hull (an Akl-Toussaint pass before the n log n chain). Empty input: empty hull.
std::vector<glm::dvec2> convex_hull_2d(std::vector<glm::dvec2>& points);

}  // namespace ps
