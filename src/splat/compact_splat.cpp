// Compact splats: one Phong splat (Botsch, Spernat, Kobbelt 2004: the ellipse of Eq. 1, the normal field of
// Eq. 2, the clip lines of Sec. 4) in 32 bytes for the store's node payloads, where the paper's floats
// take 68. Byte offsets are in docs/FORMAT.md; the error bounds are derived in tests/test_splat_compact.cpp.
//
//  - centre: 16-bit fixed point per axis over the node box (65535 steps, both ends exact);
//  - plane normal n_p = U x V: octahedral map (Cigolle et al. 2014) on the symmetric lattice
//    [-32767, 32767]^2, so that the axes decode exactly; the nearest of the four codes around the
//    continuous point is kept;
//  - U: an angle about n_p from the tangent b1 that Duff et al. 2017 build from the *decoded* n_p, so
//    that encoder and decoder use the same b1 bit for bit (b1 jumps where n_p crosses z = 0, harmlessly).
//    Turning the frame by 90 degrees (U, V) -> (V, -U) while swapping r_u/r_v and alpha/beta and
//    rotating the clip lines leaves the splat unchanged, so a quarter circle suffices: 13 bits;
//  - directions without trigonometry: within a quadrant, code s in [0, 1) stands for (1 - w, w)
//    normalized, w(s) = 1/2 + x (A + B x^2), x = s - 1/2, A = 25/32, B = 4 - 4A. The angular step stays
//    within 2.5% of uniform (max d(angle)/ds = 1.6101 against pi/2) and w is exact in double;
//  - radii: an unsigned float with 5 exponent and 11 fraction bits relative to the node scale S, a
//    power of two, so decoding is an exact ldexp;
//  - n-bar: hemispherical octahedral map in the decoded (U, V, n_p) frame, 2 x 16 bits;
//  - alpha, beta: IEEE halves; colour: 3 bytes;
//  - clip line: the arc of the unit (u, v) circle that it keeps, from one of 1024 rim directions
//    counterclockwise to another, both rounded outwards, so that a decoded line never cuts away what the
//    cover kept (its samples, which sit on the line); equal ends mean no line.
// Decoding uses integers, + - * / sqrt and explicit std::fma only (every product that meets a sum is an
// fma, so no compiler contraction can change a result): the same bytes give the same floats anywhere.
#include "splat/compact_splat.h"
#include "io/little_endian.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

namespace ps {
namespace {

static_assert(std::numeric_limits<double>::is_iec559 && std::numeric_limits<float>::is_iec559);
static_assert(FLT_EVAL_METHOD == 0, "decode_splat's determinism needs plain binary32/binary64 arithmetic");

constexpr int kOct = 32767;     // octahedral lattice coordinates lie in [-kOct, kOct]
constexpr int kAngleBits = 13;  // U angle codes per quadrant: 2^13
constexpr int kRimBits = 8;     // clip line ends: 4 quadrants x 2^8 rim directions
constexpr std::uint32_t kRimCodes = 4u << kRimBits;
constexpr double kWarpA = 25.0 / 32.0;
constexpr double kWarpB = 4.0 - 4.0 * kWarpA;
constexpr double kHalfMax = 65504.0;
constexpr double kSnap = 1e-4;  // rad; decoded clip line ends sit within 2e-5 of their codes

void put16(std::uint8_t* p, std::uint32_t v) { store_le<std::uint16_t>(p, std::uint16_t(v & 0xFFFFu)); }
std::uint32_t get16(const std::uint8_t* p) { return load_le<std::uint16_t>(p); }

// ---- exact-deterministic helpers (used by the decoder; the encoder calls them to agree with it) ----

double dot3(const glm::dvec3& a, const glm::dvec3& b) {
  return std::fma(a.x, b.x, std::fma(a.y, b.y, a.z * b.z));
}

glm::dvec3 unit(const glm::dvec3& v) {
  const double len = std::sqrt(dot3(v, v));
  return {v.x / len, v.y / len, v.z / len};
}

/// a x + b y.
glm::dvec3 combine(double a, const glm::dvec3& x, double b, const glm::dvec3& y) {
  return {std::fma(a, x.x, b * y.x), std::fma(a, x.y, b * y.y), std::fma(a, x.z, b * y.z)};
}

/// a x + b y + c z.
glm::dvec3 combine(double a, const glm::dvec3& x, double b, const glm::dvec3& y, double c, const glm::dvec3& z) {
  return {std::fma(a, x.x, std::fma(b, y.x, c * z.x)), std::fma(a, x.y, std::fma(b, y.y, c * z.y)),
          std::fma(a, x.z, std::fma(b, y.z, c * z.z))};
}

/// Duff et al. 2017: b1, b2 with (b1, b2, n) orthonormal and right-handed, for unit n.
void tangent_basis(const glm::dvec3& n, glm::dvec3& b1, glm::dvec3& b2) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  const double sx = sign * n.x;
  b1 = {std::fma(sx * n.x, a, 1.0), sign * b, -sx};
  b2 = {b, std::fma(n.y * n.y, a, sign), -n.y};
}

/// The lattice point (ix, iy) of the octahedral square as an integer point of |x| + |y| + |z| = kOct.
glm::dvec3 oct_point(int ix, int iy) {
  const int z = kOct - std::abs(ix) - std::abs(iy);
  if (z >= 0) return {double(ix), double(iy), double(z)};
  return {double((kOct - std::abs(iy)) * (ix >= 0 ? 1 : -1)), double((kOct - std::abs(ix)) * (iy >= 0 ? 1 : -1)),
          double(z)};
}

/// Stored 16-bit lattice code (0..65534; 65535 reads as 65534) to a signed coordinate.
int lattice(std::uint32_t q) {
  return int(std::min(q, 65534u)) - kOct;
}

/// Rim code `code` (in [0, 4 << bits)) as the point (1 - w, w) of its quadrant turned into place: exact.
glm::dvec2 rim_point(std::uint32_t code, int bits) {
  const std::uint32_t n = 1u << bits;
  const double x = std::ldexp(double(code & (n - 1)), -bits) - 0.5;
  const double w = std::fma(x, std::fma(kWarpB, x * x, kWarpA), 0.5);
  glm::dvec2 d(1.0 - w, w);
  for (std::uint32_t k = (code >> bits) & 3u; k > 0; --k) d = {-d.y, d.x};
  return d;
}

/// Unit vector of rim code `code`, counterclockwise from +x.
glm::dvec2 rim_direction(std::uint32_t code, int bits) {
  const glm::dvec2 d = rim_point(code, bits);
  const double len = std::sqrt(std::fma(d.x, d.x, d.y * d.y));
  return {d.x / len, d.y / len};
}

struct TangentFrame {
  glm::dvec3 u, v, n;
};

TangentFrame frame_of(const glm::dvec3& n, std::uint32_t angle) {
  glm::dvec3 b1, b2;
  tangent_basis(n, b1, b2);
  const glm::dvec2 d = rim_direction(angle, kAngleBits);
  return {combine(d.x, b1, d.y, b2), combine(-d.y, b1, d.x, b2), n};
}

/// The hemispherical octahedral code (qa, qb) as an integer vector (x, y, z >= 0) in the local frame.
glm::dvec3 hemi_point(std::uint32_t qa, std::uint32_t qb) {
  const int a = lattice(qa), b = lattice(qb);
  const int x = a + b, y = a - b;
  return {double(x), double(y), double(2 * kOct - std::abs(x) - std::abs(y))};
}

double centre_of(std::uint32_t q, double lo, double hi) {
  const double extent = hi - lo;
  if (!(extent > 0.0)) return lo;
  return std::min(std::fma(double(q) / 65535.0, extent, lo), hi);
}

/// Unsigned e5m11 float in units of S: code e<<11|m is m 2^-34 for e = 0, (2048 + m) 2^(e-35) else.
double radius_of(std::uint32_t code, int scale_exp) {
  const int e = int(code >> 11);
  const double m = double(code & 2047u);
  return e == 0 ? std::ldexp(m, scale_exp - 34) : std::ldexp(m + 2048.0, scale_exp + e - 35);
}

float finite_half(std::uint32_t h) {
  if ((h & 0x7C00u) != 0x7C00u) return half_to_float(std::uint16_t(h));
  if (h & 0x3FFu) return 0.0f;                                // NaN
  return (h & 0x8000u) ? -float(kHalfMax) : float(kHalfMax);  // infinity
}

ClipLine clip_of(std::uint32_t code) {
  const std::uint32_t s = code & (kRimCodes - 1), e = (code >> 10) & (kRimCodes - 1);
  if (s == e) return {};
  const glm::dvec2 ps = rim_direction(s, kRimBits), pe = rim_direction(e, kRimBits);
  const double dx = ps.x - pe.x, dy = ps.y - pe.y;
  const double len = std::sqrt(std::fma(dx, dx, dy * dy));
  const double a = -dy / len, b = dx / len;
  return {float(a), float(b), float(-std::fma(a, ps.x, b * ps.y))};
}

// ---- encoder only ----

/// Where the direction of (x, y) falls among the rim codes in [0, codes = 4 << bits): `floor`, the code
/// at or clockwise of it, and the angles from floor's direction to it and from it to the next code's.
/// Non-finite or zero input counts as +x.
struct RimPosition {
  std::uint32_t floor, codes;
  double past_floor, to_next;
  std::uint32_t next() const { return (floor + 1) % codes; }
  std::uint32_t nearest() const { return past_floor <= to_next ? floor : next(); }
};

RimPosition rim_position(double x, double y, int bits) {
  if (!std::isfinite(x) || !std::isfinite(y) || (x == 0.0 && y == 0.0)) x = 1.0, y = 0.0;
  std::uint32_t k = 0;
  while (!(x > 0.0 && y >= 0.0)) {  // turn clockwise into the first quadrant
    const double t = x;
    x = y;
    y = -t;
    ++k;
  }
  const std::uint32_t n = 1u << bits;
  std::uint32_t lo = 0, hi = n;  // the direction of lo is at or clockwise of (x, y), that of hi beyond it
  while (hi - lo > 1) {
    const std::uint32_t mid = (lo + hi) / 2;
    const glm::dvec2 d = rim_point(mid, bits);
    if (d.x * y - d.y * x >= 0.0)
      lo = mid;
    else
      hi = mid;
  }
  const glm::dvec2 a = rim_point(lo, bits), b = rim_point(lo + 1, bits);
  return {(k * n + lo) % (4 * n), 4 * n, std::atan2(a.x * y - a.y * x, a.x * x + a.y * y),
          std::atan2(x * b.y - y * b.x, x * b.x + y * b.y)};
}

/// Nearest octahedral code of unit n, as the two stored 16-bit values.
std::pair<std::uint32_t, std::uint32_t> oct_code(const glm::dvec3& n) {
  glm::dvec3 p = n / (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
  if (p.z < 0.0)
    p = {(1.0 - std::abs(p.y)) * (p.x >= 0.0 ? 1.0 : -1.0), (1.0 - std::abs(p.x)) * (p.y >= 0.0 ? 1.0 : -1.0), p.z};
  const int fx = int(std::floor(p.x * kOct)), fy = int(std::floor(p.y * kOct));
  int bx = 0, by = 0;
  double best = -2.0;
  for (int i = 0; i < 4; ++i) {
    const int x = std::clamp(fx + (i & 1), -kOct, kOct), y = std::clamp(fy + (i >> 1), -kOct, kOct);
    const double d = glm::dot(unit(oct_point(x, y)), n);
    if (d > best) best = d, bx = x, by = y;
  }
  return {std::uint32_t(bx + kOct), std::uint32_t(by + kOct)};
}

/// Nearest hemispherical code of the local direction l (l.z >= 0, l != 0).
std::pair<std::uint32_t, std::uint32_t> hemi_code(const glm::dvec3& l) {
  const glm::dvec3 p = l / (std::abs(l.x) + std::abs(l.y) + l.z);
  const int fa = int(std::floor((p.x + p.y) * kOct)), fb = int(std::floor((p.x - p.y) * kOct));
  std::uint32_t ba = 0, bb = 0;
  double best = -2.0;
  for (int i = 0; i < 4; ++i) {
    const auto qa = std::uint32_t(std::clamp(fa + (i & 1), -kOct, kOct) + kOct);
    const auto qb = std::uint32_t(std::clamp(fb + (i >> 1), -kOct, kOct) + kOct);
    const double d = glm::dot(unit(hemi_point(qa, qb)), l);
    if (d > best) best = d, ba = qa, bb = qb;
  }
  return {ba, bb};
}

std::uint32_t centre_code(double c, double lo, double hi) {
  if (!(hi - lo > 0.0)) return 0;
  const double t = (c - lo) / (hi - lo);
  if (!(t > 0.0)) return 0;
  if (!(t < 1.0)) return 65535;
  return std::uint32_t(std::lround(t * 65535.0));
}

std::uint32_t radius_code(double r, int scale_exp) {
  if (!(r > 0.0)) return 0;
  const double x = std::ldexp(r, 34 - scale_exp);  // r / S in units of 2^-34
  if (x < 2048.0) return std::uint32_t(std::lround(x));
  if (!(x < 0x1.0p43)) return 0xFFFFu;
  int e = 0;
  std::frexp(x, &e);  // 2^(e-1) <= x < 2^e, e >= 12: binade e - 11 of the code
  const long code = long(e - 12) * 2048 + std::lround(std::ldexp(x, 12 - e));
  return std::uint32_t(std::min(code, 0xFFFFL));
}

std::uint32_t half_code(float v) {
  if (std::isnan(v)) return 0;
  return float_to_half(std::clamp(v, -float(kHalfMax), float(kHalfMax)));
}

/// The kept arc of `line` (normalized first) as start | end << 10, 0 = no line. Both ends are rounded
/// outwards, so that the decoded line keeps all that `line` keeps; an end within kSnap of a code takes that
/// code, which makes decoded lines (whose ends are off their codes by float rounding only) encode the same.
std::uint32_t clip_code(const ClipLine& line) {
  double a = line.a, b = line.b, c = line.c;
  const double len = std::hypot(a, b);
  if (!std::isfinite(len + c) || !(len > 0.0)) return 0;
  a /= len, b /= len, c /= len;
  if (c >= 1.0) return 0;
  c = std::max(c, -1.0);
  // The kept arc runs from psi - beta to psi + beta, psi the direction of (a, b), cos(beta) = -c.
  const double h = std::sqrt(std::max(0.0, 1.0 - c * c));
  const RimPosition ps = rim_position(h * b - c * a, -c * b - h * a, kRimBits);
  const RimPosition pe = rim_position(-c * a - h * b, h * a - c * b, kRimBits);
  const std::uint32_t s = ps.to_next <= kSnap ? ps.next() : ps.floor;
  const std::uint32_t e = pe.past_floor <= kSnap ? pe.floor : pe.next();
  // The clipped arc, from the end to the start, held at most one code: nothing is left to clip.
  if (c >= 0.0 && (e == s || e == (s + 1) % kRimCodes)) return 0;
  if (e == s) return ps.floor | ps.next() << 10;  // (almost) nothing kept: the one-step arc around it
  return s | e << 10;
}

struct TurnedParams {
  double ru, rv;
  float alpha, beta;
  std::array<ClipLine, 2> clip;
};

/// The same splat with its frame (U, V) turned to (V, -U): a point's parameters become (u', v') = (v, -u).
void quarter_turn(TurnedParams& p) {
  std::swap(p.ru, p.rv);
  std::swap(p.alpha, p.beta);
  for (ClipLine& l : p.clip) l = {l.b, -l.a, l.c};
}

bool finite3(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

std::uint16_t float_to_half(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const std::uint32_t sign = (x >> 16) & 0x8000u, ax = x & 0x7FFFFFFFu;
  if (ax >= 0x7F800000u) return std::uint16_t(sign | (ax > 0x7F800000u ? 0x7E00u | ((ax >> 13) & 0x3FFu) : 0x7C00u));
  if (ax >= 0x477FF000u) return std::uint16_t(sign | 0x7C00u);  // >= 65520 rounds to infinity
  if (ax < 0x38800000u) {                                       // below 2^-14: subnormal half or zero
    if (ax <= 0x33000000u) return std::uint16_t(sign);          // <= 2^-25 (the tie goes to even, 0)
    const std::uint32_t m = (ax & 0x7FFFFFu) | 0x800000u, shift = 126u - (ax >> 23);  // units of 2^-24
    std::uint32_t h = m >> shift;
    const std::uint32_t rest = m & ((1u << shift) - 1u), halfway = 1u << (shift - 1u);
    if (rest > halfway || (rest == halfway && (h & 1u))) ++h;  // may carry into the smallest normal
    return std::uint16_t(sign | h);
  }
  std::uint32_t h = (ax >> 13) - (112u << 10);  // rebias the exponent, keep 10 fraction bits
  const std::uint32_t rest = ax & 0x1FFFu;
  if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;  // a carry moves up a binade, correctly
  return std::uint16_t(sign | h);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16, e = (h >> 10) & 0x1Fu, m = h & 0x3FFu;
  if (e == 0) {
    const float v = float(m) * 0x1.0p-24f;  // exact
    return sign ? -v : v;
  }
  if (e == 31) return std::bit_cast<float>(sign | 0x7F800000u | (m ? 0x400000u | m << 13 : 0u));
  return std::bit_cast<float>(sign | (e + 112u) << 23 | m << 13);
}

int node_scale_exponent(const NodeFrame& frame) {
  const double m = std::max({frame.max.x - frame.min.x, frame.max.y - frame.min.y, frame.max.z - frame.min.z});
  if (!(m > 0.0) || !std::isfinite(m)) return 0;
  int e = 0;
  std::frexp(m, &e);
  return e;
}

CompactSplat encode_splat(const Splat& splat, const NodeFrame& frame, std::uint8_t child_octant) {
  // The input frame: plane normal np and unit U (zero when both radii are).
  const glm::dvec3 au = finite3(splat.axis_u) ? glm::dvec3(splat.axis_u) : glm::dvec3(0.0);
  const glm::dvec3 av = finite3(splat.axis_v) ? glm::dvec3(splat.axis_v) : glm::dvec3(0.0);
  TurnedParams p{glm::length(au), glm::length(av), splat.alpha, splat.beta, splat.clip};
  const double nlen = finite3(splat.normal) ? glm::length(glm::dvec3(splat.normal)) : 0.0;
  const glm::dvec3 nbar = nlen > 0.0 ? glm::dvec3(splat.normal) / nlen : glm::dvec3(0.0);
  glm::dvec3 np(0.0, 0.0, 1.0), u(0.0);
  const glm::dvec3 cr = glm::cross(au, av);
  bool degenerate = !(glm::length(cr) > 0.0);
  if (!degenerate) {
    np = glm::normalize(cr);
    u = au / p.ru;
  } else {
    if (nlen > 0.0) np = nbar;
    const glm::dvec3 axis = p.ru > 0.0 ? au / p.ru : p.rv > 0.0 ? av / p.rv : glm::dvec3(0.0);
    if (p.ru > 0.0 || p.rv > 0.0) {
      np -= glm::dot(np, axis) * axis;
      if (glm::length(np) < 1e-9) {
        glm::dvec3 b2;
        tangent_basis(axis, np, b2);
      }
      np = glm::normalize(np);
      u = p.ru > 0.0 ? axis : glm::cross(axis, np);
    }
  }

  // Plane normal, then U as an angle from the decoded normal's b1 with the frame turned into quadrant 0.
  const auto [ox, oy] = oct_code(np);
  const glm::dvec3 n = unit(oct_point(lattice(ox), lattice(oy)));
  glm::dvec3 b1, b2;
  tangent_basis(n, b1, b2);
  const std::uint32_t code = rim_position(glm::dot(u, b1), glm::dot(u, b2), kAngleBits).nearest();
  for (std::uint32_t k = (4u - (code >> kAngleBits)) & 3u; k > 0; --k) quarter_turn(p);
  std::uint32_t angle = code & ((1u << kAngleBits) - 1u);

  const int scale_exp = node_scale_exponent(frame);
  const std::uint32_t ru = radius_code(p.ru, scale_exp), rv = radius_code(p.rv, scale_exp);
  degenerate = degenerate || ru == 0 || rv == 0;
  if (ru == 0 && rv == 0) angle = 0;
  const TangentFrame f = frame_of(n, angle);

  // n-bar in the decoded frame, within the hemisphere of n; degenerate splats store n itself.
  glm::dvec3 l(0.0, 0.0, 1.0);
  if (!degenerate && nlen > 0.0) {
    l = {glm::dot(nbar, f.u), glm::dot(nbar, f.v), std::max(0.0, glm::dot(nbar, f.n))};
    if (!(glm::length(l) > 0.0)) l = {0.0, 0.0, 1.0};
  }
  const auto [ha, hb] = hemi_code(l);

  CompactSplat out{};
  std::uint8_t* b = out.bytes;
  put16(b + 0, centre_code(splat.center.x, frame.min.x, frame.max.x));
  put16(b + 2, centre_code(splat.center.y, frame.min.y, frame.max.y));
  put16(b + 4, centre_code(splat.center.z, frame.min.z, frame.max.z));
  put16(b + 6, ox);
  put16(b + 8, oy);
  put16(b + 10, angle | std::uint32_t(child_octant & 7u) << kAngleBits);
  put16(b + 12, ru);
  put16(b + 14, rv);
  put16(b + 16, ha);
  put16(b + 18, hb);
  put16(b + 20, half_code(p.alpha));
  put16(b + 22, half_code(p.beta));
  b[24] = splat.color.x;
  b[25] = splat.color.y;
  b[26] = splat.color.z;
  const std::uint64_t clips = std::uint64_t(clip_code(p.clip[0])) | std::uint64_t(clip_code(p.clip[1])) << 20;
  for (int i = 0; i < 5; ++i) b[27 + i] = std::uint8_t((clips >> (8 * i)) & 0xFFu);
  return out;
}

Splat decode_splat(const CompactSplat& compact, const NodeFrame& frame, std::uint8_t* child_octant) {
  const std::uint8_t* b = compact.bytes;
  Splat s;
  s.center = {centre_of(get16(b + 0), frame.min.x, frame.max.x), centre_of(get16(b + 2), frame.min.y, frame.max.y),
              centre_of(get16(b + 4), frame.min.z, frame.max.z)};
  const glm::dvec3 n = unit(oct_point(lattice(get16(b + 6)), lattice(get16(b + 8))));
  const std::uint32_t angle_octant = get16(b + 10);
  const TangentFrame f = frame_of(n, angle_octant & ((1u << kAngleBits) - 1u));
  const int scale_exp = node_scale_exponent(frame);
  const double ru = radius_of(get16(b + 12), scale_exp), rv = radius_of(get16(b + 14), scale_exp);
  if (ru > 0.0) s.axis_u = glm::vec3(float(f.u.x * ru), float(f.u.y * ru), float(f.u.z * ru));
  if (rv > 0.0) s.axis_v = glm::vec3(float(f.v.x * rv), float(f.v.y * rv), float(f.v.z * rv));
  const glm::dvec3 h = hemi_point(get16(b + 16), get16(b + 18));
  s.normal = glm::vec3(unit(combine(h.x, f.u, h.y, f.v, h.z, f.n)));
  s.alpha = finite_half(get16(b + 20));
  s.beta = finite_half(get16(b + 22));
  s.color = {b[24], b[25], b[26]};
  std::uint64_t clips = 0;
  for (int i = 0; i < 5; ++i) clips |= std::uint64_t(b[27 + i]) << (8 * i);
  s.clip[0] = clip_of(std::uint32_t(clips & 0xFFFFFu));
  s.clip[1] = clip_of(std::uint32_t(clips >> 20));
  if (child_octant) *child_octant = std::uint8_t(angle_octant >> kAngleBits);
  return s;
}

}  // namespace ps
