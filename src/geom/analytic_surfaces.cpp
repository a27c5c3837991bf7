#include "geom/analytic_surfaces.h"

#include "geom/random.h"

#include <cmath>
#include <numbers>

namespace ps {
namespace {

constexpr double kTorusMinor = 0.35;

glm::dvec3 sample_point(AnalyticSurface s, SplitMix64& rng) {
  const double two_pi = 2.0 * std::numbers::pi;
  switch (s) {
    case AnalyticSurface::sphere: {
      const double z = rng.uniform(-1.0, 1.0), phi = rng.uniform(0.0, two_pi);
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      return {r * std::cos(phi), r * std::sin(phi), z};
    }
    case AnalyticSurface::cylinder: {
      const double phi = rng.uniform(0.0, two_pi);
      return {std::cos(phi), std::sin(phi), rng.uniform(-1.0, 1.0)};
    }
    case AnalyticSurface::saddle: {
      // Rejection against the area element sqrt(1 + x^2 + y^2) <= sqrt(3) keeps it uniform by area.
      for (;;) {
        const double x = rng.uniform(-1.0, 1.0), y = rng.uniform(-1.0, 1.0);
        if (rng.uniform() * std::sqrt(3.0) <= std::sqrt(1.0 + x * x + y * y)) return {x, y, 0.5 * (x * x - y * y)};
      }
    }
    case AnalyticSurface::cube: {
      const int face = int(rng.next() % 6);
      const double a = rng.uniform(-0.5, 0.5), b = rng.uniform(-0.5, 0.5);
      const double side = face % 2 ? 0.5 : -0.5;
      switch (face / 2) {
        case 0: return {side, a, b};
        case 1: return {a, side, b};
        default: return {a, b, side};
      }
    }
    case AnalyticSurface::torus: {
      // Rejection against the area element (1 + r cos v) <= 1 + r.
      for (;;) {
        const double u = rng.uniform(0.0, two_pi), v = rng.uniform(0.0, two_pi);
        if (rng.uniform() * (1.0 + kTorusMinor) <= 1.0 + kTorusMinor * std::cos(v)) {
          const double R = 1.0 + kTorusMinor * std::cos(v);
          return {R * std::cos(u), R * std::sin(u), kTorusMinor * std::sin(v)};
        }
      }
    }
  }
  return glm::dvec3(0.0);
}

}  // namespace

glm::dvec3 analytic_normal(AnalyticSurface s, const glm::dvec3& p) {
  switch (s) {
    case AnalyticSurface::sphere: return glm::normalize(p);
    case AnalyticSurface::cylinder: return glm::normalize(glm::dvec3(p.x, p.y, 0.0));
    case AnalyticSurface::saddle: return glm::normalize(glm::dvec3(-p.x, p.y, 1.0));
    case AnalyticSurface::cube: {
      const glm::dvec3 a = glm::abs(p);
      if (a.x >= a.y && a.x >= a.z) return {p.x > 0 ? 1.0 : -1.0, 0.0, 0.0};
      if (a.y >= a.z) return {0.0, p.y > 0 ? 1.0 : -1.0, 0.0};
      return {0.0, 0.0, p.z > 0 ? 1.0 : -1.0};
    }
    case AnalyticSurface::torus: {
      const glm::dvec3 ring = glm::normalize(glm::dvec3(p.x, p.y, 0.0));
      return glm::normalize(p - ring);
    }
  }
  return {0.0, 0.0, 1.0};
}

PointSet sample_analytic(AnalyticSurface surface, std::size_t count, std::uint64_t seed) {
  PointSet out;
  SplitMix64 rng(seed);
  out.positions.reserve(count);
  out.normals.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const glm::dvec3 p = sample_point(surface, rng);
    out.positions.push_back(p);
    out.normals.push_back(glm::vec3(analytic_normal(surface, p)));
  }
  return out;
}

}  // namespace ps
