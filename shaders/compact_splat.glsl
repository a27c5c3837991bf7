// The store's compact splat decoded on the GPU: a float port of ps::decode_splat
// (src/splat/compact_splat.cpp), for records kept unchanged in a buffer and decoded in the vertex stage.
// Include-only (no #version, no main): pulled in with #include "compact_splat.glsl".
//
// One Phong splat (Botsch, Spernat, Kobbelt 2004: the ellipse of Eq. 1 with centre c and axes U r_u,
// V r_v; the normal field of Eq. 2, N(u, v) = n-bar + u alpha U + v beta V; the clip lines of Sec. 4) in
// 32 bytes relative to its octree node. The byte layout and every decoding rule are in docs/FORMAT.md,
// "Compact splat (store payloads)"; the helpers below carry the names of their CPU counterparts with a
// compact_ prefix and follow them step by step:
//  - centre: u16 fixed point per axis over the node box, returned relative to the box minimum;
//  - plane normal n_p = U x V: octahedral lattice [-32767, 32767]^2 (65535 reads as 65534);
//  - U: a 13-bit angle in the first quadrant from the tangent b1 of Duff et al. 2017, the direction
//    (1 - w, w) normalized, w(s) = 1/2 + x (25/32 + 7/8 x^2), x = s - 1/2; V = n_p x U;
//  - radii: unsigned e5m11 floats in units of the node scale S (e = 0: subnormal m 2^-34 S); a zero
//    radius leaves its axis zero (a degenerate splat);
//  - n-bar: hemispherical octahedral code in the decoded (U, V, n_p) frame;
//  - alpha, beta: IEEE halves, exponent 31 reading as +-65504 (infinity) or 0 (NaN);
//  - colour: three bytes; clip lines: the kept arc of the unit (u, v) circle between two of 1024 rim
//    directions, start = end meaning no line (0, 0, 1).
// The CPU decodes in double and rounds to float once; this port computes in float throughout (a few ulps
// apart, see tests/test_render_compact_decode.cpp), the same fields in the same (possibly quarter-turned)
// frame: no turn is undone or added here.

struct CompactSplat {
  vec3 center;  // relative to the node cell's minimum corner, object axes (not absolute)
  vec3 axis_u;  // U * r_u
  vec3 axis_v;  // V * r_v
  vec3 normal;  // n-bar, unit
  vec2 tilt;    // alpha, beta
  vec3 color;   // sRGB in [0, 1] (byte / 255)
  vec3 clip0;   // clip line (a, b, c) in (u, v); (0, 0, 1) = no line
  vec3 clip1;
  uint octant;  // child octant 0..7 (bit 0 = +x half, bit 1 = +y, bit 2 = +z)
};

const int kCompactOct = 32767;      // octahedral lattice coordinates lie in [-kCompactOct, kCompactOct]
const int kCompactAngleBits = 13;   // U angle codes per quadrant
const int kCompactRimBits = 8;      // clip line ends: 4 quadrants x 2^8 rim directions
const uint kCompactRimCodes = 1024u;
const float kCompactWarpA = 25.0 / 32.0;
const float kCompactWarpB = 4.0 - 4.0 * kCompactWarpA;
const float kCompactHalfMax = 65504.0;

// The little-endian u16 at byte `offset` (even, < 24) of the record held as 8 words.
uint compact_get16(uint w[8], int offset) {
  return (w[offset >> 2] >> uint((offset & 2) * 8)) & 0xFFFFu;
}

// Duff et al. 2017: b1, b2 with (b1, b2, n) orthonormal and right-handed, for unit n; sgn(0) = +1
// (n.z comes from an integer lattice point, so it is never -0).
void compact_tangent_basis(vec3 n, out vec3 b1, out vec3 b2) {
  float sign = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (sign + n.z);
  float b = n.x * n.y * a;
  float sx = sign * n.x;
  b1 = vec3(1.0 + sx * n.x * a, sign * b, -sx);
  b2 = vec3(b, sign + n.y * n.y * a, -n.y);
}

// Stored 16-bit lattice code (0..65534; 65535 reads as 65534) to a signed coordinate.
int compact_lattice(uint q) {
  return int(min(q, 65534u)) - kCompactOct;
}

// The lattice point (ix, iy) of the octahedral square as an integer point of |x| + |y| + |z| = 32767
// (exact in float: all below 2^24).
vec3 compact_oct_point(int ix, int iy) {
  int z = kCompactOct - abs(ix) - abs(iy);
  if (z >= 0) return vec3(ix, iy, z);
  return vec3((kCompactOct - abs(iy)) * (ix >= 0 ? 1 : -1), (kCompactOct - abs(ix)) * (iy >= 0 ? 1 : -1), z);
}

// Rim code `code` (in [0, 4 << bits)) as the point (1 - w, w) of its quadrant turned into place.
vec2 compact_rim_point(uint code, int bits) {
  uint n = 1u << uint(bits);
  float x = ldexp(float(code & (n - 1u)), -bits) - 0.5;
  float w = x * (kCompactWarpB * x * x + kCompactWarpA) + 0.5;
  vec2 d = vec2(1.0 - w, w);
  for (uint k = (code >> uint(bits)) & 3u; k > 0u; --k) d = vec2(-d.y, d.x);
  return d;
}

// Unit vector of rim code `code`, counterclockwise from +x.
vec2 compact_rim_direction(uint code, int bits) {
  return normalize(compact_rim_point(code, bits));
}

// U, V from the plane normal n and the first-quadrant angle code.
void compact_frame_of(vec3 n, uint angle, out vec3 u, out vec3 v) {
  vec3 b1, b2;
  compact_tangent_basis(n, b1, b2);
  vec2 d = compact_rim_direction(angle, kCompactAngleBits);
  u = d.x * b1 + d.y * b2;
  v = -d.y * b1 + d.x * b2;
}

// The hemispherical octahedral code (qa, qb) as an integer vector (x, y, z >= 0) in the local frame.
vec3 compact_hemi_point(uint qa, uint qb) {
  int a = compact_lattice(qa), b = compact_lattice(qb);
  int x = a + b, y = a - b;
  return vec3(x, y, 2 * kCompactOct - abs(x) - abs(y));
}

// Centre coordinate relative to the box minimum: extent * q / 65535, at most extent; 0 for an empty extent.
float compact_centre_of(uint q, float extent) {
  if (!(extent > 0.0)) return 0.0;
  return min(float(q) / 65535.0 * extent, extent);
}

// Unsigned e5m11 float in units of S: code e<<11|m is m 2^-34 S for e = 0, (2048 + m) 2^(e-35) S else.
// The power of two is applied to the exact integer mantissa first (2^-34 is a normal float) and S, a power
// of two, last: exact (no subnormal or infinite product) for S in [2^-92, 2^119].
float compact_radius_of(uint code, float scale) {
  uint e = code >> 11;
  float m = float(code & 2047u);
  return e == 0u ? ldexp(m, -34) * scale : ldexp(m + 2048.0, int(e) - 35) * scale;
}

// The binary16 `h` as a float, exponent 31 reading as +-65504 (infinity) or 0 (NaN). Subnormal halves are
// decoded by hand (m 2^-24, exact), so that an implementation flushing them in unpackHalf2x16 cannot differ.
float compact_finite_half(uint h) {
  if ((h & 0x7C00u) == 0x7C00u) {
    if ((h & 0x3FFu) != 0u) return 0.0;
    return (h & 0x8000u) != 0u ? -kCompactHalfMax : kCompactHalfMax;
  }
  if ((h & 0x7C00u) == 0u) {
    float v = ldexp(float(h & 0x3FFu), -24);
    return (h & 0x8000u) != 0u ? -v : v;
  }
  return unpackHalf2x16(h).x;
}

// A clip line from its 20-bit code: the arc from rim direction `start` (bits 0-9) counterclockwise to
// `end` (bits 10-19) is kept; with D = P_start - P_end, (a, b) = (-D_y, D_x) / |D|, c = -(a, b) . P_start.
// For unit P_start, P_end, (-D_y, D_x) is parallel to M = P_start + P_end, with the sign of
// P_start x P_end (their dot product is 2 P_start x P_end). In float the shorter of D and M carries the
// larger relative error (a one-step arc's chord is only 5.6e-3 long), so the longer one gives (a, b):
// the same line as the CPU's, within a few ulps.
vec3 compact_clip_of(uint code) {
  uint s = code & (kCompactRimCodes - 1u), e = (code >> 10) & (kCompactRimCodes - 1u);
  if (s == e) return vec3(0.0, 0.0, 1.0);
  vec2 ps = compact_rim_direction(s, kCompactRimBits), pe = compact_rim_direction(e, kCompactRimBits);
  vec2 d = ps - pe, m = ps + pe;
  vec2 ab = dot(d, d) >= dot(m, m) ? vec2(-d.y, d.x) : (ps.x * pe.y - ps.y * pe.x >= 0.0 ? m : -m);
  ab = normalize(ab);
  return vec3(ab, -(ab.x * ps.x + ab.y * ps.y));
}

// words: the 32 bytes as 8 little-endian uints (w0.x = bytes 0..3, ..., w1.w = bytes 28..31).
// extent: the node box's max - min per axis (object units); scale: the node scale S, the power of two with
// S/2 <= max(extent) < S (S = 1 for an extent of 0), both computed on the CPU.
CompactSplat decode_compact_splat(uvec4 w0, uvec4 w1, vec3 extent, float scale) {
  uint w[8] = uint[8](w0.x, w0.y, w0.z, w0.w, w1.x, w1.y, w1.z, w1.w);
  CompactSplat s;
  s.center = vec3(compact_centre_of(compact_get16(w, 0), extent.x), compact_centre_of(compact_get16(w, 2), extent.y),
                  compact_centre_of(compact_get16(w, 4), extent.z));
  vec3 n = normalize(compact_oct_point(compact_lattice(compact_get16(w, 6)), compact_lattice(compact_get16(w, 8))));
  uint angle_octant = compact_get16(w, 10);
  vec3 u, v;
  compact_frame_of(n, angle_octant & ((1u << uint(kCompactAngleBits)) - 1u), u, v);
  float ru = compact_radius_of(compact_get16(w, 12), scale), rv = compact_radius_of(compact_get16(w, 14), scale);
  s.axis_u = ru > 0.0 ? u * ru : vec3(0.0);  // a zero radius leaves its axis zero
  s.axis_v = rv > 0.0 ? v * rv : vec3(0.0);
  vec3 h = compact_hemi_point(compact_get16(w, 16), compact_get16(w, 18));
  s.normal = normalize(h.x * u + h.y * v + h.z * n);
  s.tilt = vec2(compact_finite_half(compact_get16(w, 20)), compact_finite_half(compact_get16(w, 22)));
  s.color = vec3(w[6] & 0xFFu, (w[6] >> 8) & 0xFFu, (w[6] >> 16) & 0xFFu) / 255.0;
  // Bytes 27..31 hold the 40-bit clip integer L: line 0 is L bits 0-19, line 1 bits 20-39.
  s.clip0 = compact_clip_of((w[6] >> 24) | ((w[7] & 0xFFFu) << 8));
  s.clip1 = compact_clip_of(w[7] >> 12);
  s.octant = angle_octant >> uint(kCompactAngleBits);
  return s;
}
