#version 450 core
// Phong splat passes, geometry stage: one screen-space quad per splat, the exact bounding box of its
// projected ellipse. No point size is involved, so a splat covering the whole viewport is fine (the paper
// sized point sprites by Eq. 5, an estimate; llvmpipe caps sprites at 255 px).
// Box: with T = P [U V c] (columns: the axes as directions, the centre as a point), the ellipse is
// T (u, v, 1) with u^2 + v^2 = 1, a conic with matrix D = diag(1, 1, -1). A screen line x = X is tangent
// to it iff (X t_w - t_x) D (X t_w - t_x)^T = 0, a quadratic in X (Sigg et al. 2006, Weyrich et al. 2007).
#include "frame.glsl"

layout(points) in;
layout(triangle_strip, max_vertices = 4) out;

in SplatVertex {
  vec3 center;
  vec3 axis_u;
  vec3 axis_v;
  vec3 normal;
  vec2 tilt;
  vec4 color;
  vec3 clip0;
  vec3 clip1;
} gs_in[];

uniform bool cull_backfaces;

flat out vec3 f_center;
flat out vec3 f_plane;    // unit plane normal U x V
flat out vec3 f_u;        // U / r_u  (so that u = dot(q - c, f_u), Eq. 1 with pre-scaled tangents)
flat out vec3 f_v;        // V / r_v
flat out vec3 f_unit_u;   // unit U, unit V for Eq. 2
flat out vec3 f_unit_v;
flat out vec3 f_normal;
flat out vec2 f_tilt;
flat out vec4 f_color;
flat out vec3 f_clip0;
flat out vec3 f_clip1;
flat out float f_radius;  // larger radius, for the visibility offset

// Interval of screen coordinate s (x or y in NDC) covered by the conic; false when it is unbounded.
bool extent(vec3 ts, vec3 tw, out vec2 range) {
  const vec3 D = vec3(1.0, 1.0, -1.0);
  float ww = dot(tw, D * tw), sw = dot(ts, D * tw), ss = dot(ts, D * ts);
  float disc = sw * sw - ww * ss;
  if (ww >= 0.0 || disc < 0.0) return false;
  float root = sqrt(disc);
  float a = (sw + root) / ww, b = (sw - root) / ww;
  range = vec2(min(a, b), max(a, b));
  return true;
}

void main() {
  vec3 c = gs_in[0].center, U = gs_in[0].axis_u, V = gs_in[0].axis_v;
  float ru = length(U), rv = length(V);
  if (ru <= 0.0 || rv <= 0.0) return;
  vec3 plane = cross(U, V) / (ru * rv);
  if (cull_backfaces && dot(gs_in[0].normal, c) > 0.0 && dot(plane, c) > 0.0) return;

  vec4 tu = frame.proj * vec4(U, 0.0), tv = frame.proj * vec4(V, 0.0), tc = frame.proj * vec4(c, 1.0);
  vec3 tw = vec3(tu.w, tv.w, tc.w);
  // The farthest the ellipse reaches towards the eye: behind the eye entirely -> nothing to draw.
  if (tc.w + length(tw.xy) <= 0.0) return;
  vec2 lo = vec2(-1.0), hi = vec2(1.0);
  vec2 rx, ry;
  // In front of the eye plane entirely (t_w D t_w < 0, centre in front): the projection is an ellipse.
  if (tc.w > 0.0 && extent(vec3(tu.x, tv.x, tc.x), tw, rx) && extent(vec3(tu.y, tv.y, tc.y), tw, ry)) {
    vec2 pad = 2.0 * frame.viewport.zw;  // one pixel, so boundary pixels are never lost to rounding
    lo = max(lo, vec2(rx.x, ry.x) - pad);
    hi = min(hi, vec2(rx.y, ry.y) + pad);
  }
  if (lo.x >= hi.x || lo.y >= hi.y) return;

  f_center = c;
  f_plane = plane;
  f_u = U / (ru * ru);
  f_v = V / (rv * rv);
  f_unit_u = U / ru;
  f_unit_v = V / rv;
  f_normal = gs_in[0].normal;
  f_tilt = gs_in[0].tilt;
  f_color = gs_in[0].color;
  f_clip0 = gs_in[0].clip0;
  f_clip1 = gs_in[0].clip1;
  f_radius = max(ru, rv);
  // z = 0 is infinitely far in reversed Z: the quad itself is never clipped; fragments write their depth.
  gl_Position = vec4(lo.x, lo.y, 0.0, 1.0);
  EmitVertex();
  gl_Position = vec4(hi.x, lo.y, 0.0, 1.0);
  EmitVertex();
  gl_Position = vec4(lo.x, hi.y, 0.0, 1.0);
  EmitVertex();
  gl_Position = vec4(hi.x, hi.y, 0.0, 1.0);
  EmitVertex();
  EndPrimitive();
}
