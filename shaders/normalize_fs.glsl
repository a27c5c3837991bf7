#version 450 core
// Normalization pass (Botsch & Kobbelt 2003, Sec. 4 of the paper): divide the accumulated weighted colour
// and normal by the sum of weights, encode sRGB; background where nothing was drawn.
#include "frame.glsl"

layout(binding = PS_TEX_COLOR) uniform sampler2D accum_color;
layout(binding = PS_TEX_NORMAL) uniform sampler2D accum_normal;
layout(binding = PS_TEX_COVER) uniform sampler2D accum_cover;
layout(binding = PS_TEX_BLEND) uniform sampler2D accum_blend;
layout(binding = PS_TEX_BLEND_DEPTH) uniform sampler2D blend_depth;
// Fades (stream/fade.h). The ordinary splats make the picture after the fade (normalized: M, eye depth
// zM); the blend-only fading parents, through passes of their own, make their picture before it (P, zP).
// cover.r is the largest fade weight of the ordinary splats at the pixel (1 unless only fading children
// reach it), cover.g that of the parents' splats (1 - w). The pixel shows what the two pictures would
// cross-faded: where only fading children make M, or the parent lies in front of (or within 5% of the
// depth of) the surface M shows, mix(M, P, 1 - w); where it lies behind another node's surface, M (that
// surface hid it before too). Where only the parent covers, it fades out over the background. Where only
// a fading child covers, M shows at once: what it now hides is unknown (another node's surface, or
// nothing), and a background showing through would be worse than the switch.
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
    vec3 bg = frame.background.rgb;
    vec3 parent = blend.a > 0.0 ? blend.rgb / blend.a : bg;
    if (c.a <= 0.0) {
      color = mix(bg, parent, cover.g);
    } else if (blend.a > 0.0) {
      float z_main = n.w / c.a;                                       // eye depth of the surface M shows
      float z_parent = frame.params.x * frame.scale.y / texelFetch(blend_depth, p, 0).r;  // reversed Z: near / depth
      // Only fading children at the pixel (cover.r < 1): they replace the parent there, in front or not.
      if (cover.r < 1.0 || z_parent <= z_main * 1.05) color = mix(color, parent, cover.g);
    }
  }
  out_srgb = vec4(linear_to_srgb(color), 1.0);
  float len = length(n.xyz);
  out_surface = c.a > 0.0 ? vec4(len > 0.0 ? n.xyz / len : vec3(0.0), n.w / c.a) : vec4(0.0);
}
