// Least-squares linear normal field, Botsch, Spernat, Kobbelt 2004, Sec. 3, Eq. 3 and Eq. 4:
//   [ |P|      sum u_i   ] [x_bar]   [ sum x_i     ]      [ |P|      sum v_i   ] [y_bar]   [ sum y_i     ]
//   [ sum u_i  sum u_i^2 ] [alpha] = [ sum x_i u_i ]      [ sum v_i  sum v_i^2 ] [beta ] = [ sum y_i v_i ]
// with (x_i, y_i) the sample normal on the offset tangent plane (homogeneous coordinates, Fig. 1) and the
// least-norm solution for underdetermined systems, as the paper prescribes ([GL89]).
#include "splat/normal_field.h"

#include <algorithm>
#include <cmath>

namespace ps {

glm::dvec2 solve_sym2_least_norm(double m00, double m01, double m11, const glm::dvec2& r) {
  // Eigen-decomposition of the symmetric 2x2 matrix, then x = sum over non-negligible eigenpairs.
  const double tr = 0.5 * (m00 + m11);
  const double diff = 0.5 * (m00 - m11);
  const double disc = std::sqrt(diff * diff + m01 * m01);
  const double l0 = tr + disc, l1 = tr - disc;
  glm::dvec2 e0;
  if (disc == 0.0) {
    e0 = {1.0, 0.0};
  } else if (diff >= 0.0) {
    e0 = glm::normalize(glm::dvec2(diff + disc, m01));
  } else {
    e0 = glm::normalize(glm::dvec2(m01, disc - diff));
  }
  const glm::dvec2 e1(-e0.y, e0.x);
  const double cutoff = 1e-12 * std::max(std::abs(l0), std::abs(l1));
  glm::dvec2 x(0.0);
  if (std::abs(l0) > cutoff && l0 != 0.0) x += e0 * (glm::dot(e0, r) / l0);
  if (std::abs(l1) > cutoff && l1 != 0.0) x += e1 * (glm::dot(e1, r) / l1);
  return x;
}

LinearNormalField fit_linear_normal_field(std::span<const glm::dvec2> uv, std::span<const glm::dvec3> normals,
                                          double min_cos) {
  LinearNormalField f;
  double n = 0, su = 0, suu = 0, sv = 0, svv = 0, sx = 0, sxu = 0, sy = 0, syv = 0;
  const std::size_t count = std::min(uv.size(), normals.size());
  for (std::size_t i = 0; i < count; ++i) {
    const glm::dvec3& m = normals[i];
    const double w = m.z;
    const double len = glm::length(m);
    if (!(len > 0.0) || !std::isfinite(len) || std::abs(w) < min_cos * len) {
      ++f.rejected;
      continue;
    }
    const double x = m.x / w, y = m.y / w;  // homogeneous: the normal's sign cancels here
    const double u = uv[i].x, v = uv[i].y;
    n += 1, su += u, suu += u * u, sv += v, svv += v * v;
    sx += x, sxu += x * u, sy += y, syv += y * v;
    ++f.used;
  }
  if (f.used == 0) return f;
  const glm::dvec2 xa = solve_sym2_least_norm(n, su, suu, {sx, sxu});  // Eq. 3
  const glm::dvec2 yb = solve_sym2_least_norm(n, sv, svv, {sy, syv});  // Eq. 4
  f.x_bar = xa.x, f.alpha = xa.y;
  f.y_bar = yb.x, f.beta = yb.y;
  return f;
}

}  // namespace ps
