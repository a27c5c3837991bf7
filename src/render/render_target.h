// The offscreen framebuffers one frame is rendered into, and read-back of the results.
#pragma once

#include <epoxy/gl.h>

#include <cstdint>
#include <vector>

namespace ps::render {

/// Accumulation targets (two RGBA32F colour attachments + 32-bit float depth, reversed Z), and the
/// resolved targets the normalization pass writes (RGBA8 sRGB-encoded colour + RGBA32F normal/depth).
class RenderTarget {
 public:
  RenderTarget(int width, int height);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  GLuint accum_fbo() const { return fbo_[0]; }
  GLuint resolve_fbo() const { return fbo_[1]; }
  /// Fades: the blend-only splats' passes (PS_OUT_COVER, PS_OUT_BLEND and a depth buffer of their own).
  GLuint blend_fbo() const { return fbo_[2]; }
  GLuint accum_color() const { return tex_[0]; }
  GLuint accum_normal() const { return tex_[1]; }
  GLuint accum_cover() const { return tex_[5]; }  ///< PS_OUT_COVER (fades)
  GLuint accum_blend() const { return tex_[6]; }  ///< PS_OUT_BLEND (fades)
  GLuint blend_depth() const { return tex_[7]; }  ///< the blend-only splats' visibility depth (fades)
  GLuint resolved_color() const { return tex_[3]; }

  /// Clears the accumulation targets (colour and weights 0, depth 0 = infinitely far).
  void clear_accumulation();
  /// RGBA8 pixels, rows bottom-up as OpenGL stores them.
  std::vector<std::uint8_t> read_color() const;
  /// Per pixel (nx, ny, nz, eye depth) in eye space; depth 0 where nothing was drawn. Bottom-up rows.
  std::vector<float> read_surface() const;
  /// The accumulation depth buffer (reversed Z: near / eye depth; 0 = nothing), bottom-up rows. After a
  /// blended frame it holds the visibility pass's offset depths; after flat or mesh frames the exact ones.
  std::vector<float> read_depth() const;

 private:
  int width_, height_;
  GLuint fbo_[3] = {0, 0, 0};  // accumulation, resolve, fade blend
  GLuint tex_[8] = {};  // accum colour, normal, depth; resolved colour, surface; cover, blend, blend depth
};

}  // namespace ps::render
