// Eq. 1 and Eq. 2 of Botsch, Spernat, Kobbelt 2004 evaluated on the CPU (tests, fitting, cover checks).
#include "splat/splat.h"

#include <algorithm>
#include <cmath>

namespace ps {

glm::dvec3 Splat::plane_normal() const {
  const glm::dvec3 n = glm::cross(glm::dvec3(axis_u), glm::dvec3(axis_v));
  const double len = glm::length(n);
  return len > 0.0 ? n / len : glm::dvec3(normal);
}

glm::dvec2 Splat::params(const glm::dvec3& q) const { return SplatParams(*this)(q); }

double Splat::plane_distance(const glm::dvec3& q) const { return glm::dot(plane_normal(), q - center); }

glm::dvec3 Splat::normal_at(double u, double v) const {
  const double ru = radius_u(), rv = radius_v();
  glm::dvec3 n(normal);
  if (ru > 0.0) n += u * double(alpha) * glm::dvec3(axis_u) / ru;
  if (rv > 0.0) n += v * double(beta) * glm::dvec3(axis_v) / rv;
  const double len = glm::length(n);
  return len > 0.0 ? n / len : glm::dvec3(normal);
}

bool Splat::covers(const glm::dvec3& q, double tol) const {
  const SplatParams frame(*this);
  return frame.covers(frame(q), tol);
}

std::vector<glm::dvec2> unit_disc_points(int rings, int spokes) {
  std::vector<glm::dvec2> out;
  out.reserve(std::size_t(std::max(rings, 0)) * std::size_t(std::max(spokes, 0)));
  for (int i = 0; i < rings; ++i) {
    const double r = std::sqrt((i + 0.5) / rings);
    for (int j = 0; j < spokes; ++j) {
      const double t = 2.0 * 3.14159265358979323846 * (j + 0.5 * (i & 1)) / spokes;
      out.emplace_back(r * std::cos(t), r * std::sin(t));
    }
  }
  return out;
}

}  // namespace ps
