#version 450 core
#ifdef COMPACT_INPUT
#extension GL_ARB_shader_draw_parameters : require
#endif
// Phong splat passes, vertex stage (Botsch, Spernat, Kobbelt 2004, Sec. 4.1): one instance per splat, drawn
// as a 4-vertex strip that covers the exact screen bounding box of the splat's projected ellipse. No point
// size is involved, so a splat covering the whole viewport is fine (the paper sized point sprites by
// Eq. 5, an estimate; llvmpipe caps sprites at 255 px).
// Eye space: positions arrive relative to their batch origin; the origin's offset from the eye was
// computed in double on the CPU (origin_eye), so scans at 1e7 m lose nothing here.
// Box: with T = P [U V c] (columns: the axes as directions, the centre as a point), the ellipse is
// T (u, v, 1) with u^2 + v^2 = 1, a conic with matrix D = diag(1, 1, -1). A screen line x = X is tangent
// to it iff (X t_w - t_x) D (X t_w - t_x)^T = 0, a quadratic in X (Sigg et al. 2006, Weyrich et al. 2007).
// Every vertex of the instance computes the same box (cheaper on llvmpipe than a geometry shader).
// COMPACT_INPUT: the instance is a 32-byte compact splat of a store node, decoded here (compact_splat.glsl);
// the node's cell minimum relative to the eye (computed in double on the CPU) and its extent and scale
// come from the NodeDraws entry of this indirect draw (gl_DrawIDARB), so the GPU holds 32 bytes a splat.
#include "frame.glsl"

#ifdef COMPACT_INPUT
#include "compact_splat.glsl"
layout(location = PS_ATTR_COMPACT0) in uvec4 a_words0;
layout(location = PS_ATTR_COMPACT1) in uvec4 a_words1;
struct NodeDraw {
  vec4 cell_min_eye;  // xyz: R (cell min - eye); w: node scale S
  vec4 extent;        // xyz: cell max - cell min; w: blending weight (fades)
};
layout(std430, binding = PS_SSBO_NODE_DRAWS) readonly buffer NodeDraws { NodeDraw draws[]; } node_draws;
#else
layout(location = PS_ATTR_CENTER) in vec3 a_center;
layout(location = PS_ATTR_AXIS_U) in vec3 a_axis_u;
layout(location = PS_ATTR_AXIS_V) in vec3 a_axis_v;
layout(location = PS_ATTR_NORMAL) in vec3 a_normal;
layout(location = PS_ATTR_TILT) in vec2 a_tilt;
layout(location = PS_ATTR_COLOR) in vec4 a_color;
layout(location = PS_ATTR_CLIP0) in vec3 a_clip0;
layout(location = PS_ATTR_CLIP1) in vec3 a_clip1;
#endif

uniform vec3 origin_eye;       // batch origin - camera eye, rotated into eye space (batches only)
uniform bool cull_backfaces;

flat out vec3 f_center;
flat out vec3 f_plane;    // unit plane normal U x V
flat out vec3 f_u;        // U / r_u^2, so that u = dot(q - c, f_u) (Eq. 1 with pre-scaled tangents)
flat out vec3 f_v;        // V / r_v^2
flat out vec3 f_unit_u;   // unit U, unit V for Eq. 2
flat out vec3 f_unit_v;
flat out vec3 f_normal;
flat out vec2 f_tilt;
flat out vec4 f_color;
flat out float f_weight;  // scales the Gaussian weight (a store node's fade; 1 otherwise)
flat out vec3 f_clip0;
flat out vec3 f_clip1;
flat out float f_radius;  // larger radius, for the visibility offset

#ifdef COUNT_DRAWN
layout(std430, binding = PS_SSBO_COUNTERS) buffer Counters { uint drawn; } counters;
#endif

// Interval of screen coordinate s (x or y in NDC) covered by the conic; false when it is unbounded.
// The discriminant (ts D tw)^2 - (ts D ts)(tw D tw) equals c1^2 + c2^2 - c3^2 for c = ts x tw (the
// identity of Lagrange for D's signature). Computed as the difference of the two products it cancels
// catastrophically for a small splat far away (both ~ (x w)^2, their difference ~ r^2 x w): its sign was
// then noise, and a few thousand sub-pixel splats of a view to the horizon fell back to the whole viewport
// (measured: 2,726 of 112k splats, 94% of the frame's time). The cross product keeps r in every term.
bool extent(vec3 ts, vec3 tw, out vec2 range) {
  const vec3 D = vec3(1.0, 1.0, -1.0);
  float ww = dot(tw, D * tw), sw = dot(ts, D * tw);
  vec3 c = cross(ts, tw);
  float disc = max(dot(c, D * c), 0.0);
  if (ww >= 0.0) return false;
  float root = sqrt(disc);
  float a = (sw + root) / ww, b = (sw - root) / ww;
  range = vec2(min(a, b), max(a, b));
  return true;
}

// The same for an ellipse that crosses the eye plane, whose projection is unbounded: the interval covered
// by its part in front of the near plane (w >= near), a convex set whose projection is bounded. Its
// extremes along s lie at the ends of the chord the near plane cuts (w = t_w . (cos a, sin a, 1) = near)
// or at points of the arc where a line s = X touches the conic (the roots above; the circle touches the
// line l = X t_w - t_s at (u, v) = -(l_x, l_y) / l_z), if those lie in front. False when no part does.
bool clipped_extent(vec3 ts, vec3 tw, float near, out vec2 range) {
  float R = length(tw.xy), k = near - tw.z;
  if (!(R > abs(k))) return false;  // the near plane misses it: wholly nearer (the case above covers farther)
  float phi = atan(tw.y, tw.x), half_arc = acos(k / R);
  range = vec2(1e30, -1e30);
  for (int i = 0; i < 2; ++i) {
    float a = phi + (i == 0 ? half_arc : -half_arc);
    vec3 p = vec3(cos(a), sin(a), 1.0);
    float x = dot(ts, p) / near;  // t_w . p = near there
    range = vec2(min(range.x, x), max(range.y, x));
  }
  const vec3 D = vec3(1.0, 1.0, -1.0);
  float ww = dot(tw, D * tw), sw = dot(ts, D * tw), ss = dot(ts, D * ts);
  vec3 c = cross(ts, tw);
  float disc = dot(c, D * c);
  for (int i = 0; i < 2; ++i) {
    float X;
    if (ww != 0.0) {
      if (disc < 0.0) break;
      X = (sw + (i == 0 ? 1.0 : -1.0) * sqrt(disc)) / ww;
    } else {  // a parabola: one tangent
      if (i == 1 || sw == 0.0) break;
      X = ss / (2.0 * sw);
    }
    vec3 l = X * tw - ts;
    if (l.z == 0.0) continue;
    vec3 p = vec3(-l.xy / l.z, 1.0);
    if (dot(tw, p) >= near) range = vec2(min(range.x, X), max(range.y, X));
  }
  return true;
}

void main() {
  mat3 r = mat3(frame.view_rot);
#ifdef COMPACT_INPUT
  NodeDraw node = node_draws.draws[gl_DrawIDARB];
  CompactSplat s = decode_compact_splat(a_words0, a_words1, node.extent.xyz, node.cell_min_eye.w);
  float k = frame.scale.x;
  vec3 c = k * (r * s.center + node.cell_min_eye.xyz), U = k * (r * s.axis_u), V = k * (r * s.axis_v);
  vec3 nrm = r * s.normal;
  vec2 tilt = s.tilt;
  vec4 color = vec4(s.color, 1.0);
  vec3 clip0 = s.clip0, clip1 = s.clip1;
  float weight = node.extent.w;
#else
  float k = frame.scale.x;
  vec3 c = k * (r * a_center + origin_eye), U = k * (r * a_axis_u), V = k * (r * a_axis_v);
  vec3 nrm = r * a_normal;
  vec2 tilt = a_tilt;
  vec4 color = a_color;
  vec3 clip0 = a_clip0, clip1 = a_clip1;
  float weight = 1.0;
#endif
  float ru = length(U), rv = length(V);
  gl_Position = vec4(2.0, 2.0, 0.0, 1.0);  // all four corners off screen: the splat is culled
  if (ru <= 0.0 || rv <= 0.0) return;
  vec3 plane = cross(U, V) / (ru * rv);
  if (cull_backfaces && dot(nrm, c) > 0.0 && dot(plane, c) > 0.0) return;
  vec4 tu = frame.proj * vec4(U, 0.0), tv = frame.proj * vec4(V, 0.0), tc = frame.proj * vec4(c, 1.0);
  vec3 tw = vec3(tu.w, tv.w, tc.w);
  if (tc.w + length(tw.xy) <= 0.0) return;  // the whole ellipse is behind the eye
  vec2 lo = vec2(-1.0), hi = vec2(1.0);
  vec2 rx, ry;
  // In front of the eye plane entirely (t_w D t_w < 0, centre in front): the projection is an ellipse.
  // Otherwise the box of its part in front of the near plane (the whole viewport was 94% of a low
  // fly-through's frame time, for the few splats under and behind the camera).
  vec3 sx = vec3(tu.x, tv.x, tc.x), sy = vec3(tu.y, tv.y, tc.y);
  bool bounded = tc.w > 0.0 && extent(sx, tw, rx) && extent(sy, tw, ry);
  if (!bounded && !(clipped_extent(sx, tw, frame.params.x, rx) && clipped_extent(sy, tw, frame.params.x, ry))) return;
  vec2 pad = frame.viewport.zw;  // half a pixel (NDC spans 2): pixel centres are never lost to rounding
  lo = max(lo, vec2(rx.x, ry.x) - pad);
  hi = min(hi, vec2(rx.y, ry.y) + pad);
  if (lo.x >= hi.x || lo.y >= hi.y) return;
#ifdef COUNT_DRAWN
  if (gl_VertexID == 0) atomicAdd(counters.drawn, 1u);
#endif
  f_center = c;
  f_plane = plane;
  f_u = U / (ru * ru);
  f_v = V / (rv * rv);
  f_unit_u = U / ru;
  f_unit_v = V / rv;
  f_normal = nrm;
  f_tilt = tilt;
  f_color = color;
  f_weight = weight;  // negative: blend-only (a fading parent), weight -f_weight
  f_clip0 = clip0;
  f_clip1 = clip1;
  f_radius = max(ru, rv);
  // Depth from the rasterizer. The ray through near-plane point q_n meets the plane at t q_n, t =
  // c.n / q_n.n (Eq. 6), where the reversed-Z depth near / -z is 1 / t = q_n.n / c.n: affine in the
  // screen position, as q_n is. So the corners' values interpolate to each pixel's exact ray-plane depth,
  // the depth test runs before the fragment stage, and splats behind the surface cost no shading. Where
  // 1 / t leaves [0, 1] (behind the eye, or nearer than the near plane) depth clamping (not clipping, set
  // by the renderer) keeps the quad whole and the fragment stage discards those pixels. The visibility pass draws the plane moved back along the
  // centre's ray by `params.z` radii ([BK03]'s offset). LATE_DEPTH_TEST: z = 0 (the far end, never
  // clipped) and the fragment stage writes its depth instead (the reference the tests compare with).
  vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1);
  vec2 p = mix(lo, hi, corner);
  float z = 0.0;
#ifndef LATE_DEPTH_TEST
  vec3 cd = c;
#ifdef PASS_VISIBILITY
  cd += normalize(c) * (frame.params.z * max(ru, rv));
#endif
  float h = dot(cd, plane);
  if (h == 0.0) return;  // the plane passes through the eye: the splat is a line
  z = dot(near_plane_point_ndc(p), plane) / h;
#endif
  gl_Position = vec4(p, z, 1.0);
}
