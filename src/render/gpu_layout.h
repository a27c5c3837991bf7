// C++ mirrors of the GPU-side layouts in shaders/shared_layout.h, checked at compile time.
#pragma once

#include "shared_layout.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>

namespace ps::render {

/// One splat as the vertex stage reads it (attribute locations PS_ATTR_*). 84 bytes.
struct GpuSplat {
  float center[3];  ///< relative to the batch origin
  float axis_u[3];
  float axis_v[3];
  float normal[3];
  float tilt[2];    ///< alpha, beta
  std::uint8_t color[4];
  float clip0[3];
  float clip1[3];
};
static_assert(sizeof(GpuSplat) == 84 && offsetof(GpuSplat, color) == 56 && offsetof(GpuSplat, clip1) == 72);

/// What the vertex stage of a compact (store) draw knows of the node it draws (PS_SSBO_NODE_DRAWS).
struct GpuNodeDraw {
  float cell_min_eye[3];  ///< R (cell min - eye), computed in double
  float scale;            ///< the node scale S of the compact encoding
  float extent[3];        ///< cell max - cell min
  float weight;           ///< multiplies the splats' blending weights (1; fades: stream/fade.h)
};
static_assert(sizeof(GpuNodeDraw) == PS_NODE_DRAW_SIZE);

/// glMultiDrawArraysIndirect's command (GL 4.3 core, DrawArraysIndirectCommand).
struct DrawArraysIndirectCommand {
  std::uint32_t count;           ///< 4: the quad's strip
  std::uint32_t instance_count;  ///< splats
  std::uint32_t first;           ///< 0
  std::uint32_t base_instance;   ///< first splat of the range in the pool
};
static_assert(sizeof(DrawArraysIndirectCommand) == 16);

/// One mesh vertex (PS_ATTR_MESH_*). 28 bytes.
struct GpuMeshVertex {
  float position[3];  ///< relative to the batch origin
  float normal[3];
  std::uint8_t color[4];
};
static_assert(sizeof(GpuMeshVertex) == 28);

/// The std140 Frame block of shaders/frame.glsl.
struct alignas(16) FrameBlock {
  glm::mat4 proj;
  glm::mat4 inv_proj;
  glm::mat4 view_rot;
  glm::vec4 viewport;
  glm::vec4 material;
  glm::vec4 params;
  glm::vec4 background;
  glm::vec4 light_dir[PS_MAX_LIGHTS];
  glm::vec4 light_color[PS_MAX_LIGHTS];
  glm::vec4 scale;  ///< eye-space units per world unit, its inverse, 0, 0 (shaders/frame.glsl)
};
static_assert(offsetof(FrameBlock, proj) == PS_FRAME_PROJ && offsetof(FrameBlock, inv_proj) == PS_FRAME_INV_PROJ &&
              offsetof(FrameBlock, view_rot) == PS_FRAME_VIEW_ROT && offsetof(FrameBlock, viewport) == PS_FRAME_VIEWPORT &&
              offsetof(FrameBlock, material) == PS_FRAME_MATERIAL && offsetof(FrameBlock, params) == PS_FRAME_PARAMS &&
              offsetof(FrameBlock, background) == PS_FRAME_BACKGROUND &&
              offsetof(FrameBlock, light_dir) == PS_FRAME_LIGHT_DIR &&
              offsetof(FrameBlock, light_color) == PS_FRAME_LIGHT_COLOR && offsetof(FrameBlock, scale) == PS_FRAME_SCALE &&
              sizeof(FrameBlock) == PS_FRAME_SIZE);

}  // namespace ps::render
