#version 450 core
// Baseline for the benchmarks: one-pixel GL_POINTS at the splat centres, no shading.
#include "frame.glsl"

layout(location = PS_ATTR_CENTER) in vec3 a_center;
layout(location = PS_ATTR_COLOR) in vec4 a_color;

uniform vec3 origin_eye;
out vec4 v_color;

void main() {
  vec3 c = frame.scale.x * (mat3(frame.view_rot) * a_center + origin_eye);
  v_color = a_color;
  gl_Position = frame.proj * vec4(c, 1.0);
  gl_PointSize = 1.0;
}
