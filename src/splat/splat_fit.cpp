// Phong splat generation for one cluster, Botsch, Spernat, Kobbelt 2004, Sec. 3: least-squares plane,
// tangent directions from the eigenvectors of the normal covariance sum n_i n_i^T ([Gar99]), minimum
// enclosing ellipse, and the linear normal field of Eq. 2 fitted by Eq. 3-4.
#include "splat/splat_fit.h"

#include "geom/sym_eigen3.h"
#include "splat/enclosing_ellipse.h"
#include "splat/normal_field.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace ps {
namespace {

glm::dmat3 outer(const glm::dvec3& a) { return glm::outerProduct(a, a); }

// Any unit vector orthogonal to the unit vector n.
glm::dvec3 any_orthogonal(const glm::dvec3& n) {
  const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(glm::cross(n, helper));
}

bool usable(const glm::vec3& n) {
  const float l = glm::dot(n, n);
  return l > 0.0f && std::isfinite(l);
}

// Principal curvature directions from the sample normals. The paper takes the eigenvectors of the two
// smaller eigenvalues of sum n_i n_i^T ([Gar99]); those are the directions of largest and smallest
// |normal change|, which are the principal directions except where |k1| = |k2| (a saddle's umbilic-like
// points, where that matrix is isotropic and the frame arbitrary). We fit the homogeneous normal (x, y) as
// an affine function of the tangent coordinates instead, (x, y) = (x0, y0) + J (s, t), and diagonalize the
// symmetric part of J, the least-squares shape operator: its eigenvectors are the principal directions,
// the frame in which Eq. 2's two tilts alpha and beta can represent the field (no u-v cross term).
// Returns the angle from U towards V0, or nothing when the two curvatures are too close to tell apart.
std::optional<double> principal_frame_angle(std::span<const glm::dvec3> positions, std::span<const glm::dvec3> unit,
                                            const glm::dvec3& centroid, const glm::dvec3& np, const glm::dvec3& U,
                                            const glm::dvec3& V0, double scale, const FitOptions& options) {
  glm::dmat3 m(0.0);
  glm::dvec3 rx(0.0), ry(0.0);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (unit[i] == glm::dvec3(0.0)) continue;  // unusable
    const glm::dvec3& nn = unit[i];
    const double w = glm::dot(nn, np);
    if (std::abs(w) < options.min_normal_cos) continue;
    const glm::dvec3 d = (positions[i] - centroid) / scale;
    const glm::dvec3 row(1.0, glm::dot(d, U), glm::dot(d, V0));
    m += glm::outerProduct(row, row);
    rx += row * (glm::dot(nn, U) / w);
    ry += row * (glm::dot(nn, V0) / w);
  }
  const SymEigen3 e = sym_eigen3_closed_form(m);
  if (!(e.values[2] > 1e-9 * e.values[0])) return std::nullopt;  // samples do not span the plane
  glm::dmat3 inv(0.0);
  for (int k = 0; k < 3; ++k) inv += glm::outerProduct(e.vectors[k], e.vectors[k]) / e.values[k];
  const glm::dvec3 a = inv * rx, b = inv * ry;  // x = a0 + a1 s + a2 t, y = b0 + b1 s + b2 t
  const double j00 = a.y, j01 = 0.5 * (a.z + b.y), j11 = b.z;
  const double disc = std::sqrt(0.25 * (j00 - j11) * (j00 - j11) + j01 * j01);
  const double big = std::abs(0.5 * (j00 + j11)) + disc;
  // J is per RMS radius of the cluster, so `big` is about the normal's turn (radians) across it: below
  // a milliradian the field is flat for shading, and the PCA axes give the tighter ellipse.
  if (!(big >= 1e-3) || 2.0 * disc <= options.curvature_anisotropy * big || !std::isfinite(disc)) return std::nullopt;
  return 0.5 * std::atan2(2.0 * j01, j00 - j11);  // the eigenvector of the larger eigenvalue
}

}  // namespace

SplatFit fit_splat(std::span<const glm::dvec3> positions, std::span<const glm::vec3> normals,
                   const FitOptions& options) {
  SplatFit out;
  const std::size_t n = positions.size();
  if (n == 0) return out;
  const bool has_normals = normals.size() == n;

  // 1. Centroid and position covariance (centred first: at 1e7 m the raw second moments lose all digits).
  glm::dvec3 centroid(0.0);
  for (const auto& p : positions) centroid += p - positions[0];
  centroid = positions[0] + centroid / double(n);
  glm::dmat3 cov(0.0);
  for (const auto& p : positions) cov += outer(p - centroid);
  const SymEigen3 pe = sym_eigen3_closed_form(cov);

  // The unit normals, once (zero where unusable): every step below reads them.
  thread_local std::vector<glm::dvec3> unit;
  unit.assign(has_normals ? n : 0, glm::dvec3(0.0));
  for (std::size_t i = 0; i < unit.size(); ++i)
    if (usable(normals[i])) unit[i] = glm::normalize(glm::dvec3(normals[i]));

  // Normal covariance sum n n^T: orientation-free, used for the degenerate plane and the tangent frame.
  glm::dmat3 ncov(0.0);
  glm::dvec3 some_normal(0.0);
  std::size_t normal_count = 0;
  if (has_normals)
    for (std::size_t i = 0; i < n; ++i)
      if (usable(normals[i])) {
        const glm::dvec3& u = unit[i];
        ncov += outer(u);
        some_normal = u;
        ++normal_count;
      }
  const SymEigen3 ne = sym_eigen3_closed_form(ncov);
  glm::dvec3 U(0.0);
  const glm::dvec3 mean_normal_axis = normal_count ? ne.vectors[0] : glm::dvec3(0, 0, 1);

  const double l0 = std::max(pe.values[0], 0.0);
  glm::dvec3 np;
  if (l0 <= 0.0) {  // one sample, or all coincident: only the normals know the plane
    np = mean_normal_axis;
  } else if (pe.values[1] <= 1e-10 * l0) {  // collinear: the plane contains the line; normals pick the roll
    const glm::dvec3 line = pe.vectors[0];
    glm::dvec3 t = mean_normal_axis - glm::dot(mean_normal_axis, line) * line;
    np = glm::length(t) > 1e-6 ? glm::normalize(t) : any_orthogonal(line);
  } else {
    np = pe.vectors[2];
  }

  // 2. Orientation by majority vote of the sample normals.
  if (normal_count) {
    double vote = 0.0;
    for (const auto& m : normals)
      if (usable(m)) vote += glm::dot(glm::dvec3(m), np) >= 0.0 ? 1.0 : -1.0;
    if (vote < 0.0 || (vote == 0.0 && glm::dot(some_normal, np) < 0.0)) np = -np;
  }

  // 3. Tangent frame: start from the plane's PCA axes, then turn it to the principal curvature directions
  //    when the samples' normal field defines them (see principal_frame_angle).
  {
    const glm::dvec3 t = pe.vectors[0] - glm::dot(pe.vectors[0], np) * np;
    U = (l0 > 0.0 && glm::length(t) > 1e-6) ? glm::normalize(t) : any_orthogonal(np);
  }
  if (normal_count >= 3 && l0 > 0.0) {
    const glm::dvec3 V0 = glm::cross(np, U);
    if (const auto angle = principal_frame_angle(positions, unit, centroid, np, U, V0, std::sqrt(l0 / double(n)),
                                                 options)) {
      U = std::cos(*angle) * U + std::sin(*angle) * V0;
      out.curvature_frame = true;
    }
  }
  const glm::dvec3 V = glm::normalize(glm::cross(np, U));

  // 4. Enclosing ellipse of the projections, in the (U, V) frame centred at the centroid.
  std::vector<glm::dvec2> xy(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 d = positions[i] - centroid;
    xy[i] = {glm::dot(U, d), glm::dot(V, d)};
    out.max_plane_distance = std::max(out.max_plane_distance, std::abs(glm::dot(np, d)));
  }
  const AxisEllipse e = min_enclosing_axis_ellipse(xy, options.min_radius);
  const double ru = e.radius_x + options.margin, rv = e.radius_y + options.margin;

  Splat& s = out.splat;
  s.center = centroid + e.center.x * U + e.center.y * V;
  s.axis_u = glm::vec3(U * ru);
  s.axis_v = glm::vec3(V * rv);

  // 5. Linear normal field (Eq. 3-4) at the samples' Eq. 1 parameters, normals in the (U, V, n_p) frame.
  glm::dvec3 nbar = np;
  double alpha = 0.0, beta = 0.0;
  if (normal_count && ru > 0.0 && rv > 0.0) {
    std::vector<glm::dvec2> uv;
    std::vector<glm::dvec3> local;
    uv.reserve(n);
    local.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!usable(normals[i])) continue;
      const glm::dvec3& m = unit[i];
      uv.push_back({(xy[i].x - e.center.x) / ru, (xy[i].y - e.center.y) / rv});
      local.push_back({glm::dot(m, U), glm::dot(m, V), glm::dot(m, np)});
    }
    const LinearNormalField f = fit_linear_normal_field(uv, local, options.min_normal_cos);
    out.normals_used = f.used;
    out.normals_rejected = f.rejected;
    nbar = f.x_bar * U + f.y_bar * V + np;
    alpha = f.alpha, beta = f.beta;
  }
  const double len = glm::length(nbar);  // >= 1: the n_p component is 1
  s.normal = glm::vec3(nbar / len);
  s.alpha = float(alpha / len);
  s.beta = float(beta / len);

  // Finite input gives finite output by construction; keep that a guarantee, not a hope.
  const bool finite = std::isfinite(s.center.x + s.center.y + s.center.z) &&
                      std::isfinite(glm::dot(s.axis_u, s.axis_v) + glm::length(s.axis_u) + glm::length(s.axis_v)) &&
                      std::isfinite(glm::length(s.normal) + s.alpha + s.beta);
  if (!finite) {
    s = Splat{};
    s.center = centroid;
    s.axis_u = glm::vec3(any_orthogonal(np) * std::max(options.min_radius, 0.0));
    s.axis_v = glm::vec3(glm::cross(np, glm::dvec3(s.axis_u)));
    s.normal = glm::vec3(np);
  }
  return out;
}

double normal_field_rms_angle(const Splat& splat, std::span<const glm::dvec3> positions,
                              std::span<const glm::vec3> normals, bool constant) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < positions.size() && i < normals.size(); ++i) {
    if (!usable(normals[i])) continue;
    const glm::dvec2 uv = splat.params(positions[i]);
    const glm::dvec3 f = constant ? glm::dvec3(splat.normal) : splat.normal_at(uv.x, uv.y);
    const double c = std::min(1.0, std::abs(glm::dot(f, glm::normalize(glm::dvec3(normals[i])))));
    const double a = std::acos(c);
    sum += a * a;
    ++count;
  }
  return count ? std::sqrt(sum / double(count)) : 0.0;
}

}  // namespace ps
