// Lines of text over a finished image: the viewer's heads-up display. The glyphs are stb_easy_font's
// quads (no texture, no font file), white on a translucent dark panel in the top-left corner.
#pragma once

#include "render/shader.h"

#include <string>
#include <vector>

namespace ps::render {

class TextOverlay {
 public:
  TextOverlay();  ///< needs a current context
  ~TextOverlay();
  TextOverlay(const TextOverlay&) = delete;
  TextOverlay& operator=(const TextOverlay&) = delete;

  /// Draws `lines` into framebuffer `fbo` (width x height pixels) at `scale` pixels per font unit (a
  /// line is 10 units high). Leaves blending, depth and scissor tests off and the viewport at the
  /// framebuffer. Lines are ASCII; other characters show as '?'.
  void draw(unsigned fbo, int width, int height, const std::vector<std::string>& lines, int scale);

 private:
  Program program_;
  unsigned vao_ = 0, vbo_ = 0;
  std::size_t vbo_bytes_ = 0;
  std::vector<char> quads_;      ///< stb_easy_font's output (kept: no allocation per frame once grown)
  std::vector<float> triangles_; ///< panel and glyphs as triangles (x, y pixels)
};

}  // namespace ps::render
