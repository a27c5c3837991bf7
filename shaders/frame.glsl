// The per-frame uniform block (layout in shared_layout.h) and helpers shared by all passes.
#include "shared_layout.h"

layout(std140, binding = PS_UBO_FRAME) uniform Frame {
  mat4 proj;          // reversed-Z perspective, far at infinity: ndc z = near / -z_eye
  mat4 inv_proj;
  mat4 view_rot;      // camera rotation only; translation is applied in double on the CPU (origin_eye)
  vec4 viewport;      // width, height, 1/width, 1/height
  vec4 material;      // ambient, diffuse, specular, shininess
  vec4 params;        // near, gaussian sigma (in units of the radius), visibility offset (radii), light count
  vec4 background;    // linear RGB, alpha
  vec4 light_dir[PS_MAX_LIGHTS];    // eye space, towards the light, unit; w unused
  vec4 light_color[PS_MAX_LIGHTS];  // linear RGB intensity
  // x: eye-space units per world unit, y: its inverse. Eye space is the world's rotated about the eye and
  // scaled by a power of two that brings the eye-target distance into [1, 2), so that the squares and
  // fourth powers of the vertex stage's conic neither underflow nor overflow float for a scan in
  // nanometres or in light years; a power of two scales every product exactly, so the picture is the same.
  // Vertex stages multiply eye-space positions and axes by x; depths written out are divided by it.
  vec4 scale;
} frame;

vec3 srgb_to_linear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

vec3 linear_to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

// Blinn-Phong with the frame's lights (light 0 is the headlight), two-sided: the normal is turned towards
// the viewer. n: unit eye-space normal; v: unit vector from the surface to the eye; albedo linear.
vec3 shade(vec3 n, vec3 v, vec3 albedo) {
  if (dot(n, v) < 0.0) n = -n;
  vec3 c = frame.material.x * albedo;
  int count = int(frame.params.w);
  for (int i = 0; i < count; ++i) {
    vec3 l = frame.light_dir[i].xyz;
    vec3 h = normalize(l + v);
    float nl = max(dot(n, l), 0.0);
    float nh = max(dot(n, h), 0.0);
    float spec = nl > 0.0 ? pow(nh, frame.material.w) : 0.0;
    c += frame.light_color[i].rgb * (frame.material.y * nl * albedo + frame.material.z * spec);
  }
  return c;
}

// Reversed-Z depth of an eye-space point in front of the near plane (Eq. 6's depth, far at infinity).
float depth_of(vec3 q) { return frame.params.x / -q.z; }

// The eye-space point on the near plane under normalized device position `ndc` (Eq. 6's q_n).
vec3 near_plane_point_ndc(vec2 ndc) {
  vec4 q = frame.inv_proj * vec4(ndc, 1.0, 1.0);
  return q.xyz / q.w;
}

// The same under window position `frag`.
vec3 near_plane_point(vec2 frag) { return near_plane_point_ndc(frag * frame.viewport.zw * 2.0 - 1.0); }
