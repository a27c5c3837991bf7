#version 450 core
// Phong splat passes, vertex stage (Botsch, Spernat, Kobbelt 2004, Sec. 4.1): one vertex per splat;
// moves the splat into eye space. Positions arrive relative to their batch origin; the origin's offset
// from the eye was computed in double on the CPU, so scans at 1e7 m lose nothing here.
#include "frame.glsl"

layout(location = PS_ATTR_CENTER) in vec3 a_center;
layout(location = PS_ATTR_AXIS_U) in vec3 a_axis_u;
layout(location = PS_ATTR_AXIS_V) in vec3 a_axis_v;
layout(location = PS_ATTR_NORMAL) in vec3 a_normal;
layout(location = PS_ATTR_TILT) in vec2 a_tilt;
layout(location = PS_ATTR_COLOR) in vec4 a_color;
layout(location = PS_ATTR_CLIP0) in vec3 a_clip0;
layout(location = PS_ATTR_CLIP1) in vec3 a_clip1;

uniform vec3 origin_eye;  // batch origin - camera eye, rotated into eye space

out SplatVertex {
  vec3 center;
  vec3 axis_u;
  vec3 axis_v;
  vec3 normal;
  vec2 tilt;
  vec4 color;
  vec3 clip0;
  vec3 clip1;
} vs_out;

void main() {
  mat3 r = mat3(frame.view_rot);
  vs_out.center = r * a_center + origin_eye;
  vs_out.axis_u = r * a_axis_u;
  vs_out.axis_v = r * a_axis_v;
  vs_out.normal = r * a_normal;
  vs_out.tilt = a_tilt;
  vs_out.color = a_color;
  vs_out.clip0 = a_clip0;
  vs_out.clip1 = a_clip1;
}
