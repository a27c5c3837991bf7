#version 450 core
// Normalization pass (Botsch & Kobbelt 2003, Sec. 4 of the paper): divide the accumulated weighted colour
// and normal by the sum of weights, encode sRGB; background where nothing was drawn.
#include "frame.glsl"

layout(binding = PS_TEX_COLOR) uniform sampler2D accum_color;
layout(binding = PS_TEX_NORMAL) uniform sampler2D accum_normal;
layout(binding = PS_TEX_COVER) uniform sampler2D accum_cover;
layout(binding = PS_TEX_BLEND) uniform sampler2D accum_blend;
// Fades (stream/fade.h): the ordinary splats (normalized: M) and the blend-only fading parents
// (normalized: P) are mixed by their coverages, a = the largest fade weight of the ordinary splats at the
// pixel (1 unless only fading children reach it) and b = the largest weight of the parents' splats:
// (a M + b P) / max(a + b, 1), shown over the background by min(a + b, 1). Where both cover, that is the
// cross-fade w M + (1 - w) P; where only one does, it cross-fades with the background, as the two
// pictures would.
uniform bool fade_coverage;

layout(location = 0) out vec4 out_srgb;     // RGBA8
layout(location = 1) out vec4 out_surface;  // RGBA32F: unit eye-space normal, eye depth (0 = background)

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 c = texelFetch(accum_color, p, 0);
  vec4 n = texelFetch(accum_normal, p, 0);
  vec4 blend = fade_coverage ? texelFetch(accum_blend, p, 0) : vec4(0.0);
  if (c.a <= 0.0 && blend.a <= 0.0) {
    out_srgb = vec4(linear_to_srgb(frame.background.rgb), frame.background.a);
    out_surface = vec4(0.0);
    return;
  }
  vec3 color = c.a > 0.0 ? c.rgb / c.a : vec3(0.0);
  if (fade_coverage) {
    vec2 cover = texelFetch(accum_cover, p, 0).rg;
    float a = c.a > 0.0 ? cover.r : 0.0, b = blend.a > 0.0 ? cover.g : 0.0;
    vec3 parent = blend.a > 0.0 ? blend.rgb / blend.a : vec3(0.0);
    color = (a * color + b * parent) / max(a + b, 1.0) + (1.0 - min(a + b, 1.0)) * frame.background.rgb;
  }
  out_srgb = vec4(linear_to_srgb(color), 1.0);
  float len = length(n.xyz);
  out_surface = c.a > 0.0 ? vec4(len > 0.0 ? n.xyz / len : vec3(0.0), n.w / c.a) : vec4(0.0);
}
