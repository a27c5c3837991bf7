// Minimum enclosing ellipse for fixed axes, the "minimum enclosing ellipse" step of Botsch, Spernat,
// Kobbelt 2004 Sec. 3 (the splat's tangent directions fix the axes; centre and radii are free).
// Scaling y by k turns every axis-aligned ellipse of aspect rx/ry = k into a circle of radius rx, so
// area(k) = pi * R(k)^2 / k with R(k) the minimum enclosing circle of (x, k y) (Welzl 1991).
#include "splat/enclosing_ellipse.h"

#include "geom/convex_hull.h"
#include "geom/random.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace ps {
namespace {

struct Circle {
  glm::dvec2 c{0.0};
  double r2 = -1.0;  // squared radius; negative = empty
  bool contains(const glm::dvec2& p, double slack2) const {
    const glm::dvec2 d = p - c;
    return glm::dot(d, d) <= r2 + slack2;
  }
};

Circle circle2(const glm::dvec2& a, const glm::dvec2& b) {
  const glm::dvec2 c = 0.5 * (a + b);
  const glm::dvec2 d = a - c;
  return {c, glm::dot(d, d)};
}

// Circumcircle of three points; for (near-)collinear triples, the circle on the farthest pair.
Circle circle3(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  const glm::dvec2 ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x * ac.y - ab.y * ac.x);
  const double scale = std::max(glm::dot(ab, ab), glm::dot(ac, ac));
  if (std::abs(d) <= 1e-12 * scale) {
    Circle best = circle2(a, b);
    for (const Circle& cand : {circle2(a, c), circle2(b, c)})
      if (cand.r2 > best.r2) best = cand;
    return best;
  }
  const double ab2 = glm::dot(ab, ab), ac2 = glm::dot(ac, ac);
  const glm::dvec2 off((ac.y * ab2 - ab.y * ac2) / d, (ab.x * ac2 - ac.x * ab2) / d);
  return {a + off, glm::dot(off, off)};
}

Circle welzl(const std::vector<glm::dvec2>& p) {
  Circle c;
  if (p.empty()) return c;
  double extent2 = 0.0;
  for (const auto& q : p) extent2 = std::max(extent2, glm::dot(q - p[0], q - p[0]));
  const double slack2 = 1e-24 * extent2;  // relative tolerance for "inside"
  c = {p[0], 0.0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (c.contains(p[i], slack2)) continue;
    c = {p[i], 0.0};
    for (std::size_t j = 0; j < i; ++j) {
      if (c.contains(p[j], slack2)) continue;
      c = circle2(p[i], p[j]);
      for (std::size_t k = 0; k < j; ++k)
        if (!c.contains(p[k], slack2)) c = circle3(p[i], p[j], p[k]);
    }
  }
  return c;
}

// Deterministic Fisher-Yates: Welzl's expected-linear bound needs a random order, and equal inputs must
// give equal splats.
void shuffle(std::vector<glm::dvec2>& p) {
  SplitMix64 rng(0x9E3779B97F4A7C15ull ^ p.size());
  for (std::size_t i = p.size(); i > 1; --i) std::swap(p[i - 1], p[rng.next() % i]);
}

}  // namespace

double AxisEllipse::area() const { return std::numbers::pi * radius_x * radius_y; }

double AxisEllipse::level(const glm::dvec2& p) const {
  const double x = (p.x - center.x) / radius_x, y = (p.y - center.y) / radius_y;
  return x * x + y * y;
}

glm::dvec3 min_enclosing_circle(std::span<const glm::dvec2> points) {
  std::vector<glm::dvec2> all(points.begin(), points.end());
  std::vector<glm::dvec2> p = convex_hull_2d(all);  // the circle that holds the hull holds them all
  shuffle(p);
  const Circle c = welzl(p);
  return {c.c, std::sqrt(std::max(c.r2, 0.0))};
}

AxisEllipse min_enclosing_axis_ellipse(std::span<const glm::dvec2> points, double min_radius) {
  AxisEllipse e;
  if (points.empty()) return e;
  glm::dvec2 lo(points[0]), hi(points[0]);
  for (const auto& q : points) {
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  const glm::dvec2 half = 0.5 * (hi - lo);
  const double span = std::max(half.x, half.y);
  min_radius = std::max(min_radius, 0.0);

  if (span <= 0.0) {  // one point, or all coincident
    e.center = 0.5 * (lo + hi);
    e.radius_x = e.radius_y = min_radius;
    return e;
  }

  // Centre the data so that the circle fits run on well-scaled numbers; shuffle once for all fits. Only
  // the hull's vertices matter (scaling y maps the hull onto the scaled points' hull, and a disc that holds
  // the hull holds every point in it): the 20 circle fits of the search below run on a few dozen points
  // instead of the whole cluster.
  const glm::dvec2 mid = 0.5 * (lo + hi);
  std::vector<glm::dvec2> all(points.begin(), points.end());
  for (auto& q : all) q -= mid;
  std::vector<glm::dvec2> base = convex_hull_2d(all);
  shuffle(base);

  // A degenerate extent (collinear points) is floored so the aspect ratio stays finite; min_radius
  // restores a usable width afterwards.
  const double hx = std::max(half.x, 1e-9 * span), hy = std::max(half.y, 1e-9 * span);
  // The optimum has rx >= hx, ry >= hy and rx*ry <= 2*hx*hy (the ellipse through the bounding box's
  // corners), so log(rx/ry) lies within log 2 of log(hx/hy): a safe bracket for the search.
  const double t0 = std::log(hx / hy);
  std::vector<glm::dvec2> scaled(base.size());
  auto fit = [&](double t, Circle* out) {
    const double k = std::exp(t);
    for (std::size_t i = 0; i < base.size(); ++i) scaled[i] = {base[i].x, base[i].y * k};
    const Circle c = welzl(scaled);
    if (out) *out = c;
    return std::max(c.r2, 0.0) / k;  // proportional to the area
  };
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = t0 - std::log(2.0) - 1e-3, b = t0 + std::log(2.0) + 1e-3;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = fit(x1, nullptr), f2 = fit(x2, nullptr);
  while (b - a > 1e-4) {  // area is quadratic in t near the optimum: ~1e-8 relative
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - g * (b - a), f1 = fit(x1, nullptr);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + g * (b - a), f2 = fit(x2, nullptr);
    }
  }
  const double t = 0.5 * (a + b);
  Circle c;
  fit(t, &c);
  const double k = std::exp(t);
  const double r = std::sqrt(std::max(c.r2, 0.0));
  e.center = mid + glm::dvec2(c.c.x, c.c.y / k);
  e.radius_x = r;
  e.radius_y = r / k;

  // Make containment exact in double (Welzl's slack and the rescaling can leave a point a hair outside),
  // then inflate a little so that it survives the float storage of a splat.
  double worst = 0.0;
  if (e.radius_x > 0.0 && e.radius_y > 0.0)
    for (const auto& q : points) worst = std::max(worst, e.level(q));
  const double grow = (worst > 1.0 ? std::sqrt(worst) : 1.0) * (1.0 + 2e-6);
  e.radius_x = std::max(e.radius_x * grow, min_radius);
  e.radius_y = std::max(e.radius_y * grow, min_radius);
  return e;
}

}  // namespace ps
