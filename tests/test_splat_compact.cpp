// The compact splat (src/splat/compact_splat.h): 32 bytes, round-trip errors within bounds derived from the
// bit budget on fitted and synthetic splats, idempotence, octants, saturation, arbitrary bytes.
#include "geom/analytic_surfaces.h"
#include "geom/random.h"
#include "splat/compact_splat.h"
#include "splat/cover.h"

#include "compact_fixture.h"
#include "splat_oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

namespace ps {
namespace {

// Bounds from the bit budget (docs/FORMAT.md, "Compact splat"):
// - Centre: 65535 steps per box axis, rounded to nearest: |dc_i| <= extent_i / 131070, plus the decoder's
//   division and fma (a few ulps of the coordinate). Hence |dc| / |diagonal| <= 1 / 131070.
// - Directions (the U angle, clip line ends): within a quadrant, code s = k / 2^bits stands for (1 - w, w)
//   normalized, w = 1/2 + x (A + B x^2), x = s - 1/2, A = 25/32, B = 7/8. The angle's slope
//   w' / ((1 - w)^2 + w^2) peaks at 1.61002 (dense evaluation at s = 1/2 +- 0.33), so neighbouring codes
//   are at most kSlope / 2^bits apart (checked through the decoder below), nearest rounding half that.
// - Plane normal, octahedral: lattice step 1/32767 on [-1, 1]^2; the best of the four corners of the
//   cell is within half its diagonal, 1 / (32767 sqrt 2). p -> p / |p| from |x| + |y| + |z| = 1
//   stretches by at most |dp| / |p| <= sqrt(3) |d(x, y)| sqrt(3) (|p| >= 1 / sqrt 3; the folds are
//   isometries of the square): angle <= 3 / (32767 sqrt 2) = 6.47e-5 rad.
// - n-bar, hemispherical octahedral: (x, y) = ((a + b) / 2, (a - b) / 2) halves the step: 1.5 / 32767.
// - U axis: moving U into the quantized plane turns it by at most the plane normal's error, then the
//   13-bit angle errs by <= kSlope / 2^14. V = n x U: <= the plane normal's error + U's.
// - Radii: 12 significant bits, relative <= 2^-12 over [2^-23, 256) S, absolute <= 2^-35 S below.
// - alpha, beta: IEEE half, relative <= 2^-11, absolute <= 2^-25 among the subnormals.
// - Clip line: each end of its kept arc is rounded outwards to one of 1024 rim directions, moving out by
//   < kSlope / 2^8 along the rim in (u, v) units, and in by at most the snap of 1e-4 (the encoder takes a
//   code within 1e-4 of an end, so that the float rounding of decoded lines, beta = acos(-c) off by
//   2^-25 / sin(beta) <= 2e-5, cannot move their ends to the next code). A line whose clipped arc holds
//   at most one rim code is dropped: half that arc is < kSlope / 2^8.
// - Normal field (Eq. 2), N = n-bar + u alpha U + v beta V: |dN| <= |d n-bar| + |u| (|d alpha| +
//   |alpha| |dU|) + |v| (|d beta| + |beta| |dV|), and N turns by at most asin(|dN| / |N|).
// - The decoded floats round each component by 2^-24 relative: 1e-6 rad of slack on angles.
constexpr double kSlope = 1.6101;
double step(int bits) {
  return kSlope / std::ldexp(1.0, bits);
}
const double kPlaneBound = 3.0 / (32767.0 * std::numbers::sqrt2) + 1e-6;
const double kNbarBound = 1.5 / 32767.0 + 1e-6;
const double kUBound = kPlaneBound + step(13) / 2 + 1e-6;
const double kVBound = kPlaneBound + kUBound;
const double kRadiusRel = std::ldexp(1.0, -12) + std::ldexp(1.0, -22);
const double kClipOut = step(8) + 3e-5, kClipIn = 1e-4 + 3e-5;  // + the float rounding of measured ends
constexpr double kPi = std::numbers::pi;

using test::angle_between;
using test::dir;
using test::scale_of;
double half_bound(double x) {
  return std::max(std::abs(x) * std::ldexp(1.0, -11), std::ldexp(1.0, -25));
}

// The same splat with its frame turned (U, V) -> (V, -U), as the encoder may return it.
Splat turned(Splat s, int quarter_turns) {
  for (int i = 0; i < quarter_turns; ++i) {
    std::swap(s.axis_u, s.axis_v);
    s.axis_v = -s.axis_v;
    std::swap(s.alpha, s.beta);
    for (ClipLine& l : s.clip) l = {l.b, -l.a, l.c};
  }
  return s;
}

int turns_between(const Splat& original, const Splat& decoded) {
  const glm::dvec3 u = dir(original.axis_u), v = dir(original.axis_v), d = dir(decoded.axis_u);
  const double dots[4] = {glm::dot(d, u), glm::dot(d, v), -glm::dot(d, u), -glm::dot(d, v)};
  return int(std::max_element(dots, dots + 4) - dots);
}

// The arc of the unit (u, v) circle a clip line keeps: centre psi, half-width beta; `full` = no clipping.
struct Arc {
  bool full = true;
  double psi = 0.0, beta = kPi;
};
Arc arc_of(const ClipLine& l) {
  const double len = std::hypot(double(l.a), double(l.b));
  if (!(len > 0.0) || l.c / len >= 1.0) return {};
  return {false, std::atan2(double(l.b), double(l.a)), std::acos(std::clamp(-l.c / len, -1.0, 1.0))};
}
double wrapped(double x) {
  return std::abs(std::remainder(x, 2.0 * kPi));
}

using test::Stat;

struct RoundTrip {
  Stat centre, radius, plane, u_axis, nbar, field, clip;
  std::size_t splats = 0, violations = 0;
  std::string first;
  void check(bool ok, const std::string& what) {
    if (ok) return;
    if (violations++ < 5) first += what + "\n";
  }
  void print(const std::string& name) const {
    const double deg = 180.0 / kPi;
    std::cout << name << ": " << splats << " splats; max centre/diag " << centre.max << ", radius rel " << radius.max
              << ", plane " << plane.max * deg << " deg, U " << u_axis.max * deg << " deg, n-bar " << nbar.max * deg
              << " deg, field " << field.max * deg << " deg, clip rim " << clip.max << " (" << clip.n << " lines)\n";
  }
};

void measure(const Splat& s, const NodeFrame& f, std::uint8_t octant, RoundTrip& rt) {
  ++rt.splats;
  std::uint8_t oct = 255;
  const Splat d = decode_splat(encode_splat(s, f, octant), f, &oct);
  rt.check(oct == (octant & 7), "octant");
  rt.check(d.color == s.color, "colour");
  const glm::dvec3 ext = f.max - f.min;
  glm::dvec3 dc(0.0);
  for (int i = 0; i < 3; ++i) {
    dc[i] = d.center[i] - std::clamp(s.center[i], f.min[i], f.max[i]);
    const double ulp = std::max(std::abs(f.min[i]), std::abs(f.max[i])) * 0x1p-52;
    rt.check(std::abs(dc[i]) <= ext[i] / 131070.0 * (1.0 + 1e-9) + 4.0 * ulp, "centre axis " + std::to_string(i));
  }
  if (glm::length(ext) > 0.0) rt.centre.add(glm::length(dc) / glm::length(ext));
  if (!(s.radius_u() > 0.0 && s.radius_v() > 0.0)) return;  // degenerate splats: own test

  const Splat e = turned(s, turns_between(s, d));
  const double S = scale_of(f);
  for (const auto& [r, rd] : {std::pair{e.radius_u(), d.radius_u()}, std::pair{e.radius_v(), d.radius_v()}}) {
    if (r / S >= 0x1p-23 && r / S < 255.9) {
      rt.radius.add(std::abs(rd - r) / r);
      rt.check(std::abs(rd - r) <= kRadiusRel * r, "radius " + std::to_string(r / S) + " S");
    } else if (r / S < 0x1p-23) {
      rt.check(std::abs(rd - r) <= 0x1p-35 * S * 1.001 + r * 0x1p-22, "tiny radius");
    }
  }
  const double plane = angle_between(e.plane_normal(), d.plane_normal());
  const double du = angle_between(dir(e.axis_u), dir(d.axis_u)), dv = angle_between(dir(e.axis_v), dir(d.axis_v));
  rt.plane.add(plane);
  rt.u_axis.add(du);
  rt.check(plane <= kPlaneBound, "plane normal " + std::to_string(plane));
  rt.check(du <= kUBound && dv <= kVBound, "U/V axis " + std::to_string(du) + " " + std::to_string(dv));
  const bool hemisphere = glm::dot(glm::dvec3(e.normal), e.plane_normal()) > 1e-3;  // else moved to the equator
  const double dn = angle_between(glm::dvec3(e.normal), glm::dvec3(d.normal));
  if (hemisphere) {
    rt.nbar.add(dn);
    rt.check(dn <= kNbarBound, "n-bar " + std::to_string(dn));
  }
  bool tilts_in_range = true;
  for (const auto& [t, td] : {std::pair{e.alpha, d.alpha}, std::pair{e.beta, d.beta}}) {
    tilts_in_range = tilts_in_range && std::abs(t) <= 65504.0f;
    rt.check(std::abs(t) > 65504.0f ? std::abs(td) == 65504.0f : std::abs(td - t) <= half_bound(t), "tilt");
  }
  if (hemisphere && tilts_in_range) {
    const glm::dvec2 at[] = {{0, 0},      {1, 0},     {-1, 0}, {0, 1}, {0, -1}, {0.70710678, 0.70710678},
                             {-0.6, 0.8}, {0.3, -0.2}};
    for (const glm::dvec2& uv : at) {
      const glm::dvec3 n =
          glm::dvec3(e.normal) + uv.x * double(e.alpha) * dir(e.axis_u) + uv.y * double(e.beta) * dir(e.axis_v);
      const double dN = kNbarBound + std::abs(uv.x) * (half_bound(e.alpha) + std::abs(e.alpha) * kUBound) +
                        std::abs(uv.y) * (half_bound(e.beta) + std::abs(e.beta) * kVBound);
      if (dN > 0.5 * glm::length(n)) continue;  // N nearly vanishes there: no useful bound
      const double err = angle_between(e.normal_at(uv.x, uv.y), d.normal_at(uv.x, uv.y));
      rt.field.add(err);
      rt.check(err <= std::asin(dN / glm::length(n)) + 1e-6, "normal field " + std::to_string(err));
    }
  }
  for (int k = 0; k < 2; ++k) {
    const Arc a = arc_of(e.clip[k]), b = arc_of(d.clip[k]);
    if (a.full) {
      rt.check(!d.clip[k].active(), "an inactive clip line came back active");
      continue;
    }
    if (b.full) {
      rt.clip.add(kPi - a.beta);
      rt.check(kPi - a.beta <= kClipOut, "dropped clip line " + std::to_string(kPi - a.beta));
      continue;
    }
    // How far each end of the kept arc moved outwards (negative: inwards).
    const double out_start = std::remainder(a.psi - a.beta - (b.psi - b.beta), 2.0 * kPi);
    const double out_end = std::remainder(b.psi + b.beta - (a.psi + a.beta), 2.0 * kPi);
    rt.clip.add(std::max(std::abs(out_start), std::abs(out_end)));
    rt.check(std::min(out_start, out_end) >= -kClipIn && std::max(out_start, out_end) <= kClipOut,
             "clip line ends moved by " + std::to_string(out_start) + ", " + std::to_string(out_end));
    // What the original keeps by a margin of 2e-4 the decoded line keeps: the middle of its arc, the
    // ends of the arc and the middle of its chord moved inwards.
    const glm::dvec2 n(std::cos(a.psi), std::sin(a.psi));
    std::vector<glm::dvec2> kept;
    if (a.beta > 4e-4) {
      kept.push_back(n);
      kept.push_back({std::cos(a.psi - a.beta + 2e-4), std::sin(a.psi - a.beta + 2e-4)});
      kept.push_back({std::cos(a.psi + a.beta - 2e-4), std::sin(a.psi + a.beta - 2e-4)});
    }
    if (std::cos(a.beta) + 2e-4 < 1.0) kept.push_back((std::cos(a.beta) + 2e-4) * n);
    for (const glm::dvec2& q : kept)
      rt.check(d.clip[k].keeps(q.x, q.y), "the decoded clip line cuts into the kept part");
  }
}

using test::place;
using test::Placed;
using test::random_unit;

Placed random_splat(SplitMix64& rng) {
  Placed p;
  const double size = std::pow(10.0, rng.uniform(-2, 3)), offset = rng.uniform(-1e6, 1e6);
  p.frame = {glm::dvec3(offset), glm::dvec3(offset) + size * glm::dvec3(1.0, rng.uniform(0.2, 1), rng.uniform(0.2, 1))};
  Splat& s = p.splat;
  for (int i = 0; i < 3; ++i) s.center[i] = p.frame.min[i] + rng.uniform() * (p.frame.max[i] - p.frame.min[i]);
  glm::dvec3 n = random_unit(rng), u = glm::normalize(glm::cross(n, random_unit(rng)));
  if (rng.next() % 4 == 0) n = {0, 0, 1}, u = {1, 0, 0};
  const glm::dvec3 v = glm::cross(n, u);
  const double ru = size * std::pow(10.0, rng.uniform(-6, 1)), rv = ru * std::pow(10.0, rng.uniform(-3, 0));
  const bool swap = rng.next() % 2;
  s.axis_u = glm::vec3(u * (swap ? rv : ru));
  s.axis_v = glm::vec3(v * (swap ? ru : rv));
  const double tilt = rng.next() % 5 == 0 ? 0.0 : rng.uniform(0, 89) * kPi / 180, az = rng.uniform(0, 2 * kPi);
  s.normal = glm::vec3(std::cos(tilt) * n + std::sin(tilt) * (std::cos(az) * u + std::sin(az) * v));
  const auto tilt_value = [&rng] {
    return rng.next() % 5 == 0 ? 0.0f : float((rng.next() % 2 ? 1 : -1) * std::pow(10.0, rng.uniform(-6, 3)));
  };
  s.alpha = tilt_value();
  s.beta = tilt_value();
  const int lines = int(rng.next() % 3);
  for (int k = 0; k < lines; ++k) {
    const double psi = rng.uniform(0, 2 * kPi), near = std::pow(10.0, rng.uniform(-5, -1));
    const double cs[] = {rng.uniform(-1, 1), 1 - near, -1 + near, 1.0, 1.5, -1.0, -1.5, 0.0};
    const double c = cs[rng.next() % 8], scale = rng.next() % 2 ? 1.0 : 3.0;  // unnormalized lines too
    s.clip[std::size_t(k)] = {float(scale * std::cos(psi)), float(scale * std::sin(psi)), float(scale * c)};
  }
  s.color = {std::uint8_t(rng.next()), std::uint8_t(rng.next()), std::uint8_t(rng.next())};
  p.octant = std::uint8_t(rng.next() % 8);
  return p;
}

bool same(const Splat& a, const Splat& b) {
  bool eq = a.center == b.center && a.axis_u == b.axis_u && a.axis_v == b.axis_v && a.normal == b.normal &&
            a.alpha == b.alpha && a.beta == b.beta && a.color == b.color;
  for (int k = 0; k < 2; ++k)
    eq = eq && a.clip[k].a == b.clip[k].a && a.clip[k].b == b.clip[k].b && a.clip[k].c == b.clip[k].c;
  return eq;
}

TEST(CompactSplat, IsThirtyTwoLittleEndianBytes) {
  static_assert(sizeof(CompactSplat) == 32 && kCompactSplatBytes == 32);
  const NodeFrame f{{-1, -1, -1}, {1, 1, 1}};
  Splat s;
  s.center = {-1, 1, 5};  // z clamps to the box
  s.axis_u = {0.5f, 0, 0};
  s.axis_v = {0, 0.25f, 0};
  s.color = {1, 2, 3};
  s.alpha = 1.0f;
  s.beta = -2.0f;
  s.clip[0] = {1, 0, 0};  // keeps u >= 0: the arc from rim code 768 (-v) to 256 (+v)
  s.clip[1] = {0, 1, 0};  // keeps v >= 0: from 0 (+u) to 512 (-u)
  const CompactSplat c = encode_splat(s, f, 5);
  const std::uint8_t expected[] = {0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF,     // centre x = min, y = z = max
                                   0xFF, 0x7F, 0xFF, 0x7F,                 // n_p = +z: lattice (0, 0)
                                   0x00, 0xA0,                             // angle 0, octant 5 in bits 13-15
                                   0x00, 0xA8, 0x00, 0xA0,                 // S = 4: 2^-3 S, 2^-4 S (e = 21, 20)
                                   0xFF, 0x7F, 0xFF, 0x7F,                 // n-bar = n_p
                                   0x00, 0x3C, 0x00, 0xC0, 1,    2,    3,  // alpha 1, beta -2, colour
                                   0x00, 0x03, 0x04, 0x00, 0x80};          // 768 | 256 << 10 | 0 | 512 << 30
  for (int i = 0; i < 32; ++i) EXPECT_EQ(int(c.bytes[i]), int(expected[i])) << "byte " << i;
}

TEST(CompactSplat, HalfConversionRoundsToNearestEven) {
  for (std::uint32_t h = 0; h < 65536; ++h) {
    const float f = half_to_float(std::uint16_t(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(half_to_float(float_to_half(f))));
      continue;
    }
    ASSERT_EQ(float_to_half(f), h);
    // The midpoint to the next half (exact in float) rounds to the even one of the two, values just off
    // it to the nearer one.
    if ((h & 0x7FFFu) >= 0x7BFFu) continue;
    const float next = half_to_float(std::uint16_t(h + 1)), mid = 0.5f * (f + next);
    EXPECT_EQ(float_to_half(mid), (h & 1u) ? h + 1 : h) << h;
    EXPECT_EQ(float_to_half(std::nextafter(mid, f)), h) << h;
    EXPECT_EQ(float_to_half(std::nextafter(mid, next)), h + 1) << h;
  }
  EXPECT_EQ(float_to_half(65519.996f), 0x7BFFu);
  EXPECT_EQ(float_to_half(65520.0f), 0x7C00u);
  EXPECT_EQ(float_to_half(-1e30f), 0xFC00u);
  EXPECT_EQ(float_to_half(0x1p-25f), 0x0000u);
  EXPECT_EQ(float_to_half(std::nextafter(0x1p-25f, 1.0f)), 0x0001u);
  EXPECT_EQ(float_to_half(-0.0f), 0x8000u);
  EXPECT_EQ(float_to_half(std::numeric_limits<float>::quiet_NaN()) & 0x7E00u, 0x7E00u);
}

TEST(CompactSplat, NeighbouringDirectionCodesAreWithinTheDerivedStep) {
  // Through the decoder: U for consecutive angle codes about n_p = +z, clip line starts for consecutive
  // rim codes.
  const NodeFrame f{{0, 0, 0}, {1, 1, 1}};
  CompactSplat c{};
  c.bytes[6] = c.bytes[8] = 0xFF, c.bytes[7] = c.bytes[9] = 0x7F;  // n_p = +z
  c.bytes[13] = c.bytes[15] = 0xA8;                                // radii 2^-3 S
  double max_u = 0.0, max_rim = 0.0, sum = 0.0;
  glm::dvec3 prev = dir(decode_splat(c, f).axis_u);
  for (std::uint32_t k = 1; k <= 8192; ++k) {
    c.bytes[10] = std::uint8_t(k & 0xFF), c.bytes[11] = std::uint8_t((k >> 8) & 0x1F);
    const glm::dvec3 u = k < 8192 ? dir(decode_splat(c, f).axis_u) : glm::dvec3(0, 1, 0);
    max_u = std::max(max_u, angle_between(prev, u));
    sum += angle_between(prev, u);
    prev = u;
  }
  EXPECT_NEAR(sum, kPi / 2, 1e-9);
  EXPECT_LE(max_u, step(13) + 1e-7);  // + the float rounding of the decoded axes
  EXPECT_GT(max_u, 0.99 * step(13)) << "the slope constant is not tight";
  double prev_start = 0.0;
  for (std::uint32_t k = 0; k <= 1024; ++k) {
    const std::uint32_t code = (k % 1024) | ((k + 512) % 1024) << 10;  // a line through the centre
    for (int i = 0; i < 3; ++i) c.bytes[27 + i] = std::uint8_t((code >> (8 * i)) & 0xFF);
    const Arc a = arc_of(decode_splat(c, f).clip[0]);
    ASSERT_FALSE(a.full);
    const double start = a.psi - a.beta;
    if (k > 0) max_rim = std::max(max_rim, wrapped(start - prev_start));
    prev_start = start;
  }
  EXPECT_LE(max_rim, step(8) + 1e-6);
  EXPECT_GT(max_rim, 0.99 * step(8));
}

TEST(CompactSplat, FittedSplatsStayWithinTheDerivedBounds) {
  const struct {
    AnalyticSurface surface;
    std::size_t samples;
    double epsilon;
    const char* name;
  } sets[] = {{AnalyticSurface::sphere, 8000, 1e-3, "sphere 1e-3"},
              {AnalyticSurface::sphere, 8000, 1e-2, "sphere 1e-2"},
              {AnalyticSurface::torus, 6000, 2e-3, "torus 2e-3"},
              {AnalyticSurface::cube, 12000, 1e-3, "cube 1e-3"}};
  for (const auto& set : sets) {
    CoverParams params;
    params.epsilon = set.epsilon;
    const Cover cover = cover_point_set(sample_analytic(set.surface, set.samples, 7), params);
    for (const int depth : {0, 3}) {
      RoundTrip rt;
      for (const Placed& p : place(cover.splats, depth, 11)) measure(p.splat, p.frame, p.octant, rt);
      rt.print(std::string(set.name) + " depth " + std::to_string(depth));
      EXPECT_EQ(rt.violations, 0u) << set.name << " depth " << depth << ":\n" << rt.first;
      EXPECT_GT(rt.field.n, rt.splats) << "the normal field went unchecked";
      if (set.surface == AnalyticSurface::cube) {
        EXPECT_GT(rt.clip.n, 100u);
      }
    }
  }
}

TEST(CompactSplat, CoversStayCompleteAfterTheRoundTrip) {
  // Every sample of a cover stays on a decoded splat: clip lines only ever keep more, the margin of the
  // radii absorbs their rounding, and the plane moves by at most the centre error plus r times the plane
  // normal's error. One node around the whole object is the coarsest case.
  for (const auto surface : {AnalyticSurface::cube, AnalyticSurface::torus}) {
    const PointSet pts = sample_analytic(surface, 20000, 3);
    CoverParams params;
    params.epsilon = 1e-3;
    const Cover cover = cover_point_set(pts, params);
    const NodeFrame f{glm::dvec3(-1.4), glm::dvec3(1.4)};
    std::vector<Splat> decoded;
    for (const Splat& s : cover.splats) decoded.push_back(decode_splat(encode_splat(s, f, 0), f));
    // Judged twice: by Splat::covers and by the independent oracle (splat_oracle.h), which reads the
    // decoded fields only.
    std::size_t uncovered = 0, uncovered_by_oracle = 0;
    for (const glm::dvec3& p : pts.positions) {
      bool ok = false, oracle = false;
      for (std::size_t i = 0; i < decoded.size() && !(ok && oracle); ++i) {
        const Splat& s = decoded[i];
        const double r = std::max(s.radius_u(), s.radius_v());
        if (glm::length(p - s.center) > r + 2e-3) continue;
        const double tol = params.epsilon + glm::length(f.max - f.min) / 131070.0 + r * kPlaneBound;
        ok = ok || (std::abs(s.plane_distance(p)) <= tol && s.covers(p));
        oracle = oracle || test::oracle_covers(s, p, tol);
      }
      uncovered += !ok;
      uncovered_by_oracle += !oracle;
    }
    EXPECT_EQ(uncovered, 0u) << (surface == AnalyticSurface::cube ? "cube" : "torus");
    EXPECT_EQ(uncovered_by_oracle, 0u) << (surface == AnalyticSurface::cube ? "cube" : "torus") << ", by the oracle";
  }
}

TEST(CompactSplat, SyntheticExtremesStayWithinTheDerivedBounds) {
  SplitMix64 rng(2024);
  RoundTrip rt;
  for (int i = 0; i < 20000; ++i) {
    const Placed p = random_splat(rng);
    measure(p.splat, p.frame, p.octant, rt);
  }
  rt.print("synthetic");
  EXPECT_EQ(rt.violations, 0u) << rt.first;
  EXPECT_GT(rt.clip.n, 10000u);
  EXPECT_GT(rt.field.n, 100000u);
}

TEST(CompactSplat, QuarterTurnedFramesDescribeTheSameSplat) {
  // The measurements above compare against turned(); check it against Eq. 1 and 2 directly: the same
  // object-space point has the same normal and the same clipping in every turned frame.
  SplitMix64 rng(8);
  for (int i = 0; i < 200; ++i) {
    // Axis-aligned axes at the origin: exactly orthogonal floats, so Eq. 1 inverts exactly.
    Splat s = random_splat(rng).splat;
    s.center = glm::dvec3(0.0);
    const int a = int(rng.next() % 3), b = (a + 1 + int(rng.next() % 2)) % 3;
    const float ru = float(s.radius_u()), rv = float(s.radius_v());
    s.axis_u = s.axis_v = glm::vec3(0.0f);
    s.axis_u[a] = rng.next() % 2 ? ru : -ru;
    s.axis_v[b] = rng.next() % 2 ? rv : -rv;
    for (int k = 1; k < 4; ++k) {
      const Splat t = turned(s, k);
      for (int j = 0; j < 20; ++j) {
        const double u = rng.uniform(-1, 1), v = rng.uniform(-1, 1);
        const glm::dvec2 uv = t.params(s.center + u * glm::dvec3(s.axis_u) + v * glm::dvec3(s.axis_v));
        EXPECT_LT(angle_between(s.normal_at(u, v), t.normal_at(uv.x, uv.y)), 1e-5);
        for (int c = 0; c < 2; ++c) {
          const double margin = s.clip[c].a * u + s.clip[c].b * v + s.clip[c].c;
          if (std::abs(margin) > 1e-5) {
            EXPECT_EQ(s.clip[c].keeps(u, v), t.clip[c].keeps(uv.x, uv.y));
          }
        }
      }
    }
  }
}

TEST(CompactSplat, RoundTripIsIdempotent) {
  std::vector<Placed> all;
  SplitMix64 rng(99);
  for (int i = 0; i < 5000; ++i) all.push_back(random_splat(rng));
  CoverParams params;
  params.epsilon = 1e-3;
  for (const Placed& p : place(cover_point_set(sample_analytic(AnalyticSurface::cube, 6000, 3), params).splats, 2, 5))
    all.push_back(p);
  std::size_t differ = 0;
  for (const Placed& p : all) {
    const Splat once = decode_splat(encode_splat(p.splat, p.frame, p.octant), p.frame);
    const Splat twice = decode_splat(encode_splat(once, p.frame, p.octant), p.frame);
    differ += !same(once, twice);
  }
  EXPECT_EQ(differ, 0u) << "of " << all.size();
}

TEST(CompactSplat, OctantsRoundTripExactly) {
  const NodeFrame f{{0, 0, 0}, {2, 2, 2}};
  Splat s;
  s.center = {1, 1, 1};
  s.axis_u = {0.1f, 0, 0};
  s.axis_v = {0, 0.1f, 0};
  for (int o = 0; o < 256; ++o) {
    std::uint8_t back = 255;
    decode_splat(encode_splat(s, f, std::uint8_t(o)), f, &back);
    EXPECT_EQ(int(back), o & 7);
  }
}

TEST(CompactSplat, DegenerateAndOutOfRangeSplatsSaturate) {
  const NodeFrame f{{10, 10, 10}, {14, 12, 11}};  // S = 8
  const double S = 8.0;
  Splat s;
  s.center = {12, 11, 10.5};
  s.axis_u = {0, 0, 0};
  s.axis_v = {0, 0.5f, 0};
  s.normal = glm::normalize(glm::vec3(0.3f, 0.2f, 1.0f));
  Splat d = decode_splat(encode_splat(s, f, 0), f);
  EXPECT_EQ(d.axis_u, glm::vec3(0.0f));
  EXPECT_NEAR(d.radius_v(), 0.5, 0.5 * kRadiusRel);
  EXPECT_NEAR(glm::dot(glm::dvec3(d.normal), dir(d.axis_v)), 0.0, 1e-6) << "n-bar is the plane normal";
  EXPECT_LE(angle_between(glm::dvec3(d.normal), glm::normalize(glm::dvec3(0.3, 0.0, 1.0))), kPlaneBound);
  s.axis_v = {0, 0, 0};
  d = decode_splat(encode_splat(s, f, 0), f);
  EXPECT_EQ(d.axis_u, glm::vec3(0.0f));
  EXPECT_EQ(d.axis_v, glm::vec3(0.0f));
  EXPECT_LE(angle_between(glm::dvec3(d.normal), glm::dvec3(s.normal)), kPlaneBound);

  // Huge and vanishing radii, tilts beyond the half range, NaN, a centre outside the box.
  s.axis_u = {1e6f, 0, 0};
  s.axis_v = {0, float(0x1p-40 * S), 0};
  s.alpha = std::numeric_limits<float>::infinity();
  s.beta = std::numeric_limits<float>::quiet_NaN();
  s.center = {100, -100, std::numeric_limits<double>::quiet_NaN()};
  d = decode_splat(encode_splat(s, f, 0), f);
  EXPECT_NEAR(std::max(d.radius_u(), d.radius_v()), 255.9375 * S, 1e-4);
  EXPECT_EQ(std::min(d.radius_u(), d.radius_v()), 0.0);
  EXPECT_EQ(std::max(std::abs(d.alpha), std::abs(d.beta)), 65504.0f);
  EXPECT_EQ(std::min(std::abs(d.alpha), std::abs(d.beta)), 0.0f);
  EXPECT_EQ(d.center, glm::dvec3(14, 10, 10));
  s.axis_v = {0, float(0x1p-30 * S), 0};
  s.alpha = 1e-30f;
  d = decode_splat(encode_splat(s, f, 0), f);
  EXPECT_NEAR(std::min(d.radius_u(), d.radius_v()), 0x1p-30 * S, 0x1p-35 * S);
  EXPECT_EQ(std::min(std::abs(d.alpha), std::abs(d.beta)), 0.0f);

  // n-bar beyond 90 degrees from the plane normal lands on the equator; a zero n-bar becomes n_p.
  s.axis_u = {0.5f, 0, 0};
  s.axis_v = {0, 0.5f, 0};
  s.normal = glm::normalize(glm::vec3(1.0f, 0.0f, -0.5f));
  d = decode_splat(encode_splat(s, f, 0), f);
  EXPECT_LE(angle_between(glm::dvec3(d.normal), glm::dvec3(1, 0, 0)), kNbarBound);
  s.normal = {0, 0, 0};
  d = decode_splat(encode_splat(s, f, 0), f);
  EXPECT_EQ(d.normal, glm::vec3(0, 0, 1));
  EXPECT_EQ(d.axis_u, glm::vec3(0.5f, 0, 0)) << "axis-aligned frames decode exactly";
  EXPECT_EQ(d.axis_v, glm::vec3(0, 0.5f, 0));
}

TEST(CompactSplat, ArbitraryBytesDecodeToFiniteValidSplats) {
  const NodeFrame f{{6.4e6, -3.0, 100.0}, {6.4e6 + 16.0, 13.0, 108.0}};
  SplitMix64 rng(17);
  std::size_t bad = 0;
  for (int i = 0; i < 100000; ++i) {
    CompactSplat c;
    for (std::uint8_t& b : c.bytes) b = std::uint8_t(i == 0 ? 0x00 : i == 1 ? 0xFF : rng.next());
    std::uint8_t oct = 255;
    const Splat s = decode_splat(c, f, &oct);
    bool ok = oct < 8 && std::isfinite(s.alpha) && std::isfinite(s.beta);
    for (int k = 0; k < 3; ++k)
      ok = ok && s.center[k] >= f.min[k] && s.center[k] <= f.max[k] && std::isfinite(s.axis_u[k]) &&
           std::isfinite(s.axis_v[k]) && std::isfinite(s.normal[k]);
    ok = ok && std::abs(glm::length(glm::dvec3(s.normal)) - 1.0) < 1e-6 && s.radius_u() <= 256 * scale_of(f) &&
         s.radius_v() <= 256 * scale_of(f);
    ok = ok && std::abs(glm::dot(glm::dvec3(s.axis_u), glm::dvec3(s.axis_v))) <= 1e-6 * s.radius_u() * s.radius_v();
    ok = ok && glm::dot(glm::dvec3(s.normal), s.plane_normal()) >= -1e-6;
    for (const ClipLine& l : s.clip)
      ok = ok && std::isfinite(l.a + l.b + l.c) && std::abs(l.c) <= 1.0f &&
           (!l.active() || std::abs(std::hypot(l.a, l.b) - 1.0f) < 1e-6f);
    bad += !ok;
  }
  EXPECT_EQ(bad, 0u);
}

TEST(CompactSplat, DecodingIsBitExactlyReproducible) {
  // FNV-1a over every decoded value's bits for fixed pseudo-random bytes: the decoder promises the same
  // floats on every IEEE-754 machine, so this golden value holds everywhere.
  const NodeFrame f{{-2.5, 1e5, 3.0}, {1.5, 1e5 + 2.0, 7.0}};
  SplitMix64 rng(5);
  std::uint64_t hash = 0xcbf29ce484222325ull;
  const auto mix = [&hash](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) hash = (hash ^ ((v >> (8 * i)) & 0xFF)) * 0x100000001b3ull;
  };
  for (int i = 0; i < 1000; ++i) {
    CompactSplat c;
    for (std::uint8_t& b : c.bytes) b = std::uint8_t(rng.next());
    const Splat s = decode_splat(c, f);
    for (int k = 0; k < 3; ++k) {
      mix(std::bit_cast<std::uint64_t>(s.center[k]));
      mix(std::bit_cast<std::uint32_t>(s.axis_u[k]) | std::uint64_t(std::bit_cast<std::uint32_t>(s.axis_v[k])) << 32);
      mix(std::bit_cast<std::uint32_t>(s.normal[k]));
    }
    mix(std::bit_cast<std::uint32_t>(s.alpha) | std::uint64_t(std::bit_cast<std::uint32_t>(s.beta)) << 32);
    for (const ClipLine& l : s.clip)
      mix(std::bit_cast<std::uint32_t>(l.a) ^ std::uint64_t(std::bit_cast<std::uint32_t>(l.b)) << 16 ^
          std::uint64_t(std::bit_cast<std::uint32_t>(l.c)) << 32);
  }
  EXPECT_EQ(hash, 0xa6aa161ba7bc36c7ull) << std::hex << hash;
}

}  // namespace
}  // namespace ps
