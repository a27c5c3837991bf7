// The planar convex hull against gift wrapping (Jarvis march), a different algorithm: same vertices, every
// point inside, counter-clockwise, each vertex once. Large sets exercise the interior prefilter.
#include "geom/convex_hull.h"
#include "geom/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

namespace ps {
namespace {

double cross(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Gift wrapping: from the lowest-leftmost point, the next vertex is the one with every other point to its
// left (farthest on ties, so collinear points are skipped).
std::set<std::pair<double, double>> jarvis(const std::vector<glm::dvec2>& p) {
  std::set<std::pair<double, double>> out;
  std::size_t start = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].x < p[start].x || (p[i].x == p[start].x && p[i].y < p[start].y)) start = i;
  std::size_t at = start;
  do {
    out.insert({p[at].x, p[at].y});
    std::size_t next = at == 0 ? 1 : 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i == at || p[i] == p[at]) continue;
      const double c = cross(p[at], p[next], p[i]);
      if (p[next] == p[at] || c < 0.0 ||
          (c == 0.0 && glm::length(p[i] - p[at]) > glm::length(p[next] - p[at])))
        next = i;
    }
    at = next;
  } while (at != start && out.size() <= p.size());
  return out;
}

TEST(ConvexHull, SameVerticesAsGiftWrappingEveryPointInside) {
  SplitMix64 rng(3);
  for (int t = 0; t < 300; ++t) {
    const int n = 3 + int(rng.next() % (t % 3 == 0 ? 2000 : 40));
    const double sy = std::exp(rng.uniform(-2.0, 2.0));
    std::vector<glm::dvec2> p;
    for (int i = 0; i < n; ++i) {
      const double a = rng.uniform(0, 6.283185307179586), r = std::sqrt(rng.uniform());
      p.push_back({r * std::cos(a), sy * r * std::sin(a)});
    }
    if (t % 4 == 1) p.insert(p.end(), p.begin(), p.begin() + n / 3);  // repeated points
    std::vector<glm::dvec2> work = p;
    const std::vector<glm::dvec2> hull = convex_hull_2d(work);
    const std::set<std::pair<double, double>> want = jarvis(p);
    std::set<std::pair<double, double>> got;
    for (const glm::dvec2& h : hull) got.insert({h.x, h.y});
    EXPECT_EQ(got.size(), hull.size()) << "a vertex twice, trial " << t;
    EXPECT_EQ(got, want) << "trial " << t << " n " << n;
    for (std::size_t k = 0; k < hull.size(); ++k) {
      const glm::dvec2 &a = hull[k], &b = hull[(k + 1) % hull.size()];
      for (const glm::dvec2& q : p) ASSERT_GE(cross(a, b, q), -1e-12) << "outside, trial " << t;
    }
  }
  std::vector<glm::dvec2> one(5, glm::dvec2(2.0, 3.0));
  EXPECT_EQ(convex_hull_2d(one).size(), 1u);
  std::vector<glm::dvec2> none;
  EXPECT_TRUE(convex_hull_2d(none).empty());
}

}  // namespace
}  // namespace ps
