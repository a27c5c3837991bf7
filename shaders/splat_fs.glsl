#version 450 core
// Phong splat passes, fragment stage (Botsch, Spernat, Kobbelt 2004, Sec. 4): per-pixel ray through the
// pixel intersected with the splat plane (Eq. 6), local parameters (Eq. 1), elliptical test, clip lines,
// exact per-pixel depth, then one of
//   PASS_VISIBILITY: depth only, pushed back along the view ray (visibility splatting, [BK03]);
//   PASS_ACCUMULATE: Gaussian weight times the lit colour, summed into float targets;
//   PASS_OPAQUE:     flat shading without blending (weight 1, nearest splat wins).
// Depth comes from the rasterizer (exact on the splat's plane, splat_vs.glsl), so the test runs before
// this stage; LATE_DEPTH_TEST writes gl_FragDepth here instead (the reference, RenderSettings).
// Normals: MODE_PHONG evaluates the linear normal field (Eq. 2); otherwise the constant centre normal.
#include "frame.glsl"

flat in vec3 f_center;
flat in vec3 f_plane;
flat in vec3 f_u;
flat in vec3 f_v;
flat in vec3 f_unit_u;
flat in vec3 f_unit_v;
flat in vec3 f_normal;
flat in vec2 f_tilt;
flat in vec4 f_color;
flat in float f_weight;
flat in vec3 f_clip0;
flat in vec3 f_clip1;
flat in float f_radius;

layout(location = PS_OUT_COLOR) out vec4 out_color;
layout(location = PS_OUT_NORMAL) out vec4 out_normal;
layout(location = PS_OUT_COVER) out vec2 out_cover;  // fades: (weight, 0), or (0, weight) when blend-only
layout(location = PS_OUT_BLEND) out vec4 out_blend;  // fades: what a blend-only splat accumulates

void main() {
  vec3 qn = near_plane_point(gl_FragCoord.xy);
  float denom = dot(qn, f_plane);
  if (denom == 0.0) discard;
  float t = dot(f_center, f_plane) / denom;
  if (t <= 0.0) discard;
  vec3 q = qn * t;  // Eq. 6
  if (-q.z < frame.params.x) discard;  // between the eye and the near plane
  vec3 d = q - f_center;
  float u = dot(d, f_u), v = dot(d, f_v);  // Eq. 1
  float r2 = u * u + v * v;
  if (r2 > 1.0) discard;
  vec3 uv1 = vec3(u, v, 1.0);
  if (dot(f_clip0, uv1) < 0.0 || dot(f_clip1, uv1) < 0.0) discard;

#ifdef PASS_VISIBILITY
#ifdef LATE_DEPTH_TEST
  gl_FragDepth = depth_of(q + normalize(q) * (frame.params.z * f_radius));
#endif
  out_color = vec4(0.0);
  out_normal = vec4(0.0);
  out_cover = vec2(0.0);
  out_blend = vec4(0.0);
#else
#ifdef LATE_DEPTH_TEST
  gl_FragDepth = depth_of(q);
#endif
#ifdef MODE_PHONG
  vec3 n = normalize(f_normal + u * f_tilt.x * f_unit_u + v * f_tilt.y * f_unit_v);  // Eq. 2
#else
  vec3 n = f_normal;
#endif
  vec3 view = normalize(-q);
  if (dot(n, view) < 0.0) n = -n;
  vec3 lit = shade(n, view, srgb_to_linear(f_color.rgb));
#ifdef PASS_ACCUMULATE
  float sigma = frame.params.y;
  float w = exp(-0.5 * r2 / (sigma * sigma));
#else
  float w = 1.0;
#endif
  // A node's fade weight f_weight (stream/fade.h) goes to the coverage only: the normalization pass mixes
  // the ordinary splats with the blend-only ones (negative f_weight, fading parents) by it.
  bool blend_only = f_weight < 0.0;
  out_color = blend_only ? vec4(0.0) : vec4(lit * w, w);
  out_normal = blend_only ? vec4(0.0) : vec4(n * w, -q.z * frame.scale.y * w);  // eye depth in world units
  out_blend = blend_only ? vec4(lit * w, w) : vec4(0.0);
  out_cover = blend_only ? vec2(0.0, -f_weight) : vec2(f_weight, 0.0);
#endif
}
