#version 450 core
// Ground-truth mesh renderer, fragment stage: per-pixel Phong shading of the interpolated normal with the
// same lights and material as the splat passes, written like an opaque splat (weight 1).
#include "frame.glsl"

in vec3 v_eye;
in vec3 v_normal;
in vec4 v_color;

layout(location = PS_OUT_COLOR) out vec4 out_color;
layout(location = PS_OUT_NORMAL) out vec4 out_normal;

void main() {
  float len = length(v_normal);
  vec3 view = normalize(-v_eye);
  vec3 n = len > 0.0 ? v_normal / len : view;
  if (dot(n, view) < 0.0) n = -n;
  out_color = vec4(shade(n, view, srgb_to_linear(v_color.rgb)), 1.0);
  out_normal = vec4(n, -v_eye.z * frame.scale.y);  // eye depth in world units
}
