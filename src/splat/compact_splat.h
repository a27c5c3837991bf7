// The store's compact splat: one Phong splat (splat.h) quantized to 32 bytes relative to the bounding box
// of the octree node that holds it. The byte layout is in docs/FORMAT.md, "Compact splat (store payloads)".
#pragma once

#include "splat/splat.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>

namespace ps {

/// The box of the node a splat belongs to (double precision, object space), min <= max on every axis.
/// Centres are stored relative to it; radii relative to its scale S, the power of two with
/// S/2 <= max(max - min) < S (S = 1 for a box of extent 0).
struct NodeFrame {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
};

/// 32 bytes, little-endian fields at fixed offsets (docs/FORMAT.md); no padding, no host dependence.
struct CompactSplat {
  std::uint8_t bytes[32];
};
static_assert(sizeof(CompactSplat) == 32);

inline constexpr std::size_t kCompactSplatBytes = sizeof(CompactSplat);

/// The exponent e of the node scale S = 2^e of `frame`: S/2 <= its largest extent < S (e = 0, S = 1, for
/// an extent of 0 or a non-finite one). Radii are stored relative to S; the GPU decoder is given S.
int node_scale_exponent(const NodeFrame& frame);

/// Encodes `splat`, which lies in child cell `child_octant` of the node (bit 0 = +x half, bit 1 = +y,
/// bit 2 = +z; only the low 3 bits are kept). Never fails; what cannot be represented is saturated:
///  - a centre outside the box is clamped into it (NaN coordinates become the box minimum);
///  - radii are kept to 12 significant bits over [2^-23, 256) S, smaller ones fade to 0 through
///    subnormal codes (resolution 2^-34 S), larger ones saturate at 255.94 S; non-finite axes count as 0;
///  - alpha and beta become IEEE halves, |x| > 65504 saturating and NaN becoming 0;
///  - n-bar is kept in the hemisphere of the plane normal U x V (a normal beyond 90 degrees is moved
///    onto the equator); a missing (zero or non-finite) n-bar becomes the plane normal;
///  - a clip line is kept as the arc of the unit (u, v) circle it keeps, its ends rounded outwards to two
///    of 1024 rim directions: the decoded line keeps all the ellipse the original keeps (but for 1e-4
///    (u, v) units of snapping); a line that misses the ellipse (c >= 1, or (a, b) = 0) or whose clipped
///    arc holds at most one rim direction is stored as no line, one that keeps less than a step (c <= -1
///    included) as a one-step arc around it.
/// The frame (U, V) may come back turned by a multiple of 90 degrees about the plane normal, with
/// r_u/r_v, alpha/beta and the clip lines' coefficients exchanged to match: the same ellipse, normal
/// field and clip lines. A splat with a zero radius is degenerate: its plane normal is n-bar (as in
/// Splat::plane_normal) made orthogonal to the other axis, and n-bar is stored equal to it.
/// Errors after a round trip, each derived in tests/test_splat_compact.cpp and measured by
/// tools/bench/report_compact.cpp: centre <= (max - min) / 131070 per axis; radii relative <= 2^-12;
/// plane normal <= 6.5e-5 rad; U axis <= 1.7e-4 rad; n-bar <= 4.6e-5 rad; alpha, beta relative
/// <= 2^-11; clip line ends on the rim move out by < 6.3e-3 (u, v) units and in by <= 1e-4; colour
/// and octant exact.
CompactSplat encode_splat(const Splat& splat, const NodeFrame& frame, std::uint8_t child_octant);

/// Decodes any 32 bytes (every pattern is valid) into a splat with finite fields, for a finite `frame`.
/// Exactly deterministic: the same bytes and frame give the same floats on every IEEE-754 machine
/// (integer arithmetic, correctly rounded + - * / sqrt and explicit std::fma only; no libm
/// transcendentals, nothing a compiler may contract). Stores the child octant (0..7) in `child_octant`
/// when given. Idempotent on the encoder's output: for s' = decode(encode(s)), decode(encode(s')) gives
/// the floats of s' again, for boxes whose steps (max - min) / 65535 span many ulps of their coordinates.
Splat decode_splat(const CompactSplat& compact, const NodeFrame& frame, std::uint8_t* child_octant = nullptr);

/// IEEE-754 binary16 of `f`, rounded to nearest even, with subnormals, +-0, overflow to infinity and
/// NaN kept (as a quiet NaN).
std::uint16_t float_to_half(float f);

/// The float of the binary16 `h` (exact; NaN stays NaN, infinities stay infinite).
float half_to_float(std::uint16_t h);

}  // namespace ps
