#include "render/text_overlay.h"

#include "render/gl_context.h"

#include <stb_easy_font.h>

#include <algorithm>

namespace ps::render {
namespace {

constexpr float kMargin = 4.0f;  // font units around the text
constexpr int kLineHeight = 10;  // stb_easy_font's line advance, in font units

}  // namespace

TextOverlay::TextOverlay() : program_("overlay_vs.glsl", "", "overlay_fs.glsl") {
  glCreateVertexArrays(1, &vao_);
  glEnableVertexArrayAttrib(vao_, 0);
  glVertexArrayAttribFormat(vao_, 0, 2, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao_, 0, 0);
  check_gl("text overlay setup");
}

TextOverlay::~TextOverlay() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void TextOverlay::draw(unsigned fbo, int width, int height, const std::vector<std::string>& lines, int scale) {
  if (lines.empty() || width <= 0 || height <= 0) return;
  const float s = float(std::max(scale, 1));
  // The glyph quads of every line, in font units, then scaled to pixels and split into triangles.
  int columns = 0;
  std::size_t quad_count = 0;
  quads_.resize(std::max<std::size_t>(quads_.size(), 1));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string text = lines[i];
    for (char& c : text)
      if (c < 32 || c > 126) c = '?';
    columns = std::max(columns, stb_easy_font_width(text.data()));
    const std::size_t need = (quad_count + text.size() * 64 + 64) * 64;  // 64 bytes a quad, generous per glyph
    if (quads_.size() < need) quads_.resize(need);
    quad_count += std::size_t(stb_easy_font_print(kMargin, kMargin + float(i * kLineHeight), text.data(), nullptr,
                                                  quads_.data() + quad_count * 64,
                                                  int(quads_.size() - quad_count * 64)));
  }
  const float panel_w = (float(columns) + 2.0f * kMargin) * s;
  const float panel_h = (float(lines.size() * kLineHeight) + 2.0f * kMargin) * s;
  triangles_.clear();
  auto quad = [&](float x0, float y0, float x1, float y1) {
    const float q[12] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
    triangles_.insert(triangles_.end(), q, q + 12);
  };
  quad(0.0f, 0.0f, panel_w, panel_h);
  for (std::size_t q = 0; q < quad_count; ++q) {
    const char* v = quads_.data() + q * 64;  // four vertices of 16 bytes: x, y, z floats and a colour
    float x0, y0, x1, y1;
    std::copy_n(v, sizeof x0, reinterpret_cast<char*>(&x0));
    std::copy_n(v + 4, sizeof y0, reinterpret_cast<char*>(&y0));
    std::copy_n(v + 32, sizeof x1, reinterpret_cast<char*>(&x1));  // the third vertex: the opposite corner
    std::copy_n(v + 36, sizeof y1, reinterpret_cast<char*>(&y1));
    quad(x0 * s, y0 * s, x1 * s, y1 * s);
  }
  const std::size_t bytes = triangles_.size() * sizeof(float);
  if (bytes > vbo_bytes_) {
    glDeleteBuffers(1, &vbo_);
    glCreateBuffers(1, &vbo_);
    vbo_bytes_ = std::max(bytes, vbo_bytes_ * 2);
    glNamedBufferStorage(vbo_, GLsizeiptr(vbo_bytes_), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glVertexArrayVertexBuffer(vao_, 0, vbo_, 0, 2 * sizeof(float));
  }
  glNamedBufferSubData(vbo_, 0, GLsizeiptr(bytes), triangles_.data());

  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, width, height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_FRAMEBUFFER_SRGB);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  glBlendEquation(GL_FUNC_ADD);
  program_.use();
  glUniform2f(glGetUniformLocation(program_.id(), "viewport"), float(width), float(height));
  const GLint color = glGetUniformLocation(program_.id(), "color");
  glBindVertexArray(vao_);
  glUniform4f(color, 0.0f, 0.0f, 0.0f, 0.6f);
  glDrawArrays(GL_TRIANGLES, 0, 6);
  glUniform4f(color, 1.0f, 1.0f, 1.0f, 1.0f);
  glDrawArrays(GL_TRIANGLES, 6, GLsizei(triangles_.size() / 2 - 6));
  glDisable(GL_BLEND);
  glBindVertexArray(0);
  check_gl("text overlay");
}

}  // namespace ps::render
