#version 450 core
#include "frame.glsl"

in vec4 v_color;
layout(location = PS_OUT_COLOR) out vec4 out_color;
layout(location = PS_OUT_NORMAL) out vec4 out_normal;

void main() {
  out_color = vec4(srgb_to_linear(v_color.rgb), 1.0);
  out_normal = vec4(0.0, 0.0, 1.0, 1.0);
}
