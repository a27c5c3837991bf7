#include "render/render_target.h"

#include "render/gl_context.h"

namespace ps::render {
namespace {

GLuint make_texture(GLenum format, int w, int h) {
  GLuint t = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &t);
  glTextureStorage2D(t, 1, format, w, h);
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

void require_complete(GLuint fbo, const char* what) {
  if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw GlError(std::string("incomplete framebuffer: ") + what);
}

}  // namespace

RenderTarget::RenderTarget(int width, int height) : width_(width), height_(height) {
  tex_[0] = make_texture(GL_RGBA32F, width, height);
  tex_[1] = make_texture(GL_RGBA32F, width, height);
  tex_[2] = make_texture(GL_DEPTH_COMPONENT32F, width, height);
  tex_[3] = make_texture(GL_RGBA8, width, height);
  tex_[4] = make_texture(GL_RGBA32F, width, height);
  tex_[5] = make_texture(GL_RG16F, width, height);
  tex_[6] = make_texture(GL_RGBA32F, width, height);
  tex_[7] = make_texture(GL_DEPTH_COMPONENT32F, width, height);
  glCreateFramebuffers(3, fbo_);
  glNamedFramebufferTexture(fbo_[0], GL_COLOR_ATTACHMENT0, tex_[0], 0);
  glNamedFramebufferTexture(fbo_[0], GL_COLOR_ATTACHMENT1, tex_[1], 0);
  glNamedFramebufferTexture(fbo_[0], GL_COLOR_ATTACHMENT2, tex_[5], 0);
  glNamedFramebufferTexture(fbo_[0], GL_DEPTH_ATTACHMENT, tex_[2], 0);
  const GLenum all[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_NONE};
  glNamedFramebufferDrawBuffers(fbo_[0], 4, all);
  // Fading parents (blend-only splats) get a depth buffer of their own: their picture is the one they
  // made before the fade, whatever the children in front of them.
  glNamedFramebufferTexture(fbo_[2], GL_COLOR_ATTACHMENT2, tex_[5], 0);
  glNamedFramebufferTexture(fbo_[2], GL_COLOR_ATTACHMENT3, tex_[6], 0);
  glNamedFramebufferTexture(fbo_[2], GL_DEPTH_ATTACHMENT, tex_[7], 0);
  const GLenum blend[4] = {GL_NONE, GL_NONE, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
  glNamedFramebufferDrawBuffers(fbo_[2], 4, blend);
  glNamedFramebufferTexture(fbo_[1], GL_COLOR_ATTACHMENT0, tex_[3], 0);
  glNamedFramebufferTexture(fbo_[1], GL_COLOR_ATTACHMENT1, tex_[4], 0);
  glNamedFramebufferDrawBuffers(fbo_[1], 2, all);
  require_complete(fbo_[0], "accumulation");
  require_complete(fbo_[1], "resolve");
  require_complete(fbo_[2], "fade blend");
  check_gl("RenderTarget");
}

RenderTarget::~RenderTarget() {
  glDeleteFramebuffers(3, fbo_);
  glDeleteTextures(8, tex_);
}

void RenderTarget::clear_accumulation() {
  const float zero[4] = {0, 0, 0, 0};
  glClearNamedFramebufferfv(fbo_[0], GL_COLOR, 0, zero);
  glClearNamedFramebufferfv(fbo_[0], GL_COLOR, 1, zero);
  glClearNamedFramebufferfv(fbo_[0], GL_COLOR, 2, zero);
  glClearNamedFramebufferfv(fbo_[2], GL_COLOR, 3, zero);
  const float far_depth = 0.0f;  // reversed Z
  glClearNamedFramebufferfv(fbo_[0], GL_DEPTH, 0, &far_depth);
  glClearNamedFramebufferfv(fbo_[2], GL_DEPTH, 0, &far_depth);
}

std::vector<std::uint8_t> RenderTarget::read_color() const {
  std::vector<std::uint8_t> px(std::size_t(width_) * std::size_t(height_) * 4);
  glGetTextureImage(tex_[3], 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(px.size()), px.data());
  return px;
}

std::vector<float> RenderTarget::read_surface() const {
  std::vector<float> px(std::size_t(width_) * std::size_t(height_) * 4);
  glGetTextureImage(tex_[4], 0, GL_RGBA, GL_FLOAT, GLsizei(px.size() * sizeof(float)), px.data());
  return px;
}

std::vector<float> RenderTarget::read_depth() const {
  std::vector<float> px(std::size_t(width_) * std::size_t(height_));
  glGetTextureImage(tex_[2], 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(px.size() * sizeof(float)), px.data());
  return px;
}

}  // namespace ps::render
