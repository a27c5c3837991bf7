#version 450 core
// Normalization pass (Botsch & Kobbelt 2003, Sec. 4 of the paper): divide the accumulated weighted colour
// and normal by the sum of weights, encode sRGB; background where nothing was drawn.
#include "frame.glsl"

layout(binding = PS_TEX_COLOR) uniform sampler2D accum_color;
layout(binding = PS_TEX_NORMAL) uniform sampler2D accum_normal;

layout(location = 0) out vec4 out_srgb;     // RGBA8
layout(location = 1) out vec4 out_surface;  // RGBA32F: unit eye-space normal, eye depth (0 = background)

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 c = texelFetch(accum_color, p, 0);
  vec4 n = texelFetch(accum_normal, p, 0);
  if (c.a <= 0.0) {
    out_srgb = vec4(linear_to_srgb(frame.background.rgb), frame.background.a);
    out_surface = vec4(0.0);
    return;
  }
  out_srgb = vec4(linear_to_srgb(c.rgb / c.a), 1.0);
  float len = length(n.xyz);
  out_surface = vec4(len > 0.0 ? n.xyz / len : vec3(0.0), n.w / c.a);
}
