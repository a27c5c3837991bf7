// One source of truth for what the CPU hands the GPU: attribute locations, binding points, fragment
// outputs, and the std140 frame block. Included by GLSL (through the embedder's #include) and by C++
// (src/render/gpu_layout.h, which static_asserts the C++ mirror of every block against these offsets).
#ifndef PHONGSPLAT_SHARED_LAYOUT_H
#define PHONGSPLAT_SHARED_LAYOUT_H

// Per-splat vertex attributes (one vertex per splat, see GpuSplat).
#define PS_ATTR_CENTER 0  // vec3: centre relative to the batch origin, object axes
#define PS_ATTR_AXIS_U 1  // vec3: U * r_u
#define PS_ATTR_AXIS_V 2  // vec3: V * r_v
#define PS_ATTR_NORMAL 3  // vec3: n-bar (unit)
#define PS_ATTR_TILT 4    // vec2: alpha, beta (Eq. 2)
#define PS_ATTR_COLOR 5   // vec4 from normalized RGBA8, sRGB
#define PS_ATTR_CLIP0 6   // vec3: clip line (a, b, c)
#define PS_ATTR_CLIP1 7   // vec3

// Compact splats straight from the store (COMPACT_INPUT): one instance per 32-byte record, read as two
// uvec4 (docs/FORMAT.md "Compact splat"), decoded in the vertex stage (compact_splat.glsl).
#define PS_ATTR_COMPACT0 0  // uvec4: bytes 0..15
#define PS_ATTR_COMPACT1 1  // uvec4: bytes 16..31
#define PS_COMPACT_STRIDE 32

// Mesh vertex attributes.
#define PS_ATTR_MESH_POSITION 0  // vec3 relative to the batch origin
#define PS_ATTR_MESH_NORMAL 1    // vec3
#define PS_ATTR_MESH_COLOR 2     // vec4 from normalized RGBA8, sRGB

#define PS_UBO_FRAME 0  // uniform block Frame
#define PS_SSBO_COUNTERS 0  // buffer Counters { uint drawn; }: splats that produced a quad
#define PS_SSBO_NODE_DRAWS 1  // buffer NodeDraws { NodeDraw draws[]; }: one per indirect draw (gl_DrawIDARB)

// std430 NodeDraw: vec4 cell_min_eye (xyz: R (cell min - eye), w: node scale S), vec4 extent (xyz).
#define PS_NODE_DRAW_SIZE 32

// Accumulation targets.
#define PS_OUT_COLOR 0   // rgb = sum w * lit colour (linear), a = sum w
#define PS_OUT_NORMAL 1  // rgb = sum w * eye-space normal, a = sum w * eye distance along -z
#define PS_OUT_COVER 2   // fades: r = max fade weight of ordinary splats, g = max weight of blend-only ones
#define PS_OUT_BLEND 3   // fades: the blend-only splats' rgb = sum w * lit colour, a = sum w

#define PS_TEX_COLOR 0   // normalization pass inputs
#define PS_TEX_NORMAL 1
#define PS_TEX_COVER 2
#define PS_TEX_BLEND 3
#define PS_TEX_BLEND_DEPTH 4

#define PS_MAX_LIGHTS 4

// Offsets (bytes) of the Frame block members under std140, asserted on the C++ side.
#define PS_FRAME_PROJ 0
#define PS_FRAME_INV_PROJ 64
#define PS_FRAME_VIEW_ROT 128
#define PS_FRAME_VIEWPORT 192
#define PS_FRAME_MATERIAL 208
#define PS_FRAME_PARAMS 224
#define PS_FRAME_BACKGROUND 240
#define PS_FRAME_LIGHT_DIR 256
#define PS_FRAME_LIGHT_COLOR (256 + 16 * PS_MAX_LIGHTS)
#define PS_FRAME_SCALE (256 + 32 * PS_MAX_LIGHTS)
#define PS_FRAME_SIZE (PS_FRAME_SCALE + 16)

#endif
