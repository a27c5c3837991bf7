#include "render/frame.h"

#include "render/gl_context.h"
#include "render/gpu_layout.h"

#include <epoxy/gl.h>

#include <cmath>
#include <stdexcept>

namespace ps::render {

const char* to_string(ShadingMode m) {
  switch (m) {
    case ShadingMode::flat: return "flat";
    case ShadingMode::gouraud: return "gouraud";
    case ShadingMode::phong: return "phong";
  }
  return "?";
}

ShadingMode parse_shading_mode(const std::string& s) {
  if (s == "flat") return ShadingMode::flat;
  if (s == "gouraud") return ShadingMode::gouraud;
  if (s == "phong") return ShadingMode::phong;
  throw std::invalid_argument("unknown shading mode '" + s + "' (flat, gouraud, phong)");
}

PassTimer::PassTimer() { glGenQueries(1, &id_); }
PassTimer::~PassTimer() { glDeleteQueries(1, &id_); }
void PassTimer::begin() { glBeginQuery(GL_TIME_ELAPSED, id_); }
void PassTimer::end() { glEndQuery(GL_TIME_ELAPSED); }
double PassTimer::result_ms() const {
  GLuint64 ns = 0;
  glGetQueryObjectui64v(id_, GL_QUERY_RESULT, &ns);
  return double(ns) * 1e-6;
}

FrameContext::FrameContext() : normalize_("fullscreen_vs.glsl", "", "normalize_fs.glsl") {
  glCreateBuffers(1, &ubo_);
  glNamedBufferStorage(ubo_, sizeof(FrameBlock), nullptr, GL_DYNAMIC_STORAGE_BIT);
  glCreateVertexArrays(1, &empty_vao_);
  check_gl("FrameContext");
}

FrameContext::~FrameContext() {
  glDeleteBuffers(1, &ubo_);
  glDeleteVertexArrays(1, &empty_vao_);
}

void FrameContext::begin(const Camera& camera, const RenderTarget& target, const RenderSettings& s) {
  camera_ = camera;
  rotation_ = camera.rotation();
  const double aspect = double(target.width()) / double(target.height());
  // Eye space in units that bring the eye-target distance into [1, 2) (a power of two: exact).
  const int exponent = std::ilogb(glm::length(camera.eye - camera.target));
  const double scale = std::ldexp(1.0, -exponent);
  Camera scaled = camera;
  scaled.near = camera.near_plane() * scale;
  const glm::dmat4 proj = scaled.projection(aspect);
  FrameBlock b{};
  b.scale = {float(scale), float(1.0 / scale), 0.0f, 0.0f};
  b.proj = glm::mat4(proj);
  b.inv_proj = glm::mat4(glm::inverse(proj));
  b.view_rot = glm::mat4(glm::mat3(rotation_));
  b.viewport = {float(target.width()), float(target.height()), 1.0f / float(target.width()),
                1.0f / float(target.height())};
  b.material = {s.ambient, s.diffuse, s.specular, s.shininess};
  auto srgb_to_linear = [](float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  };
  b.background = {srgb_to_linear(s.background.x), srgb_to_linear(s.background.y), srgb_to_linear(s.background.z),
                  1.0f};
  int count = 0;
  b.light_dir[count] = {0.0f, 0.0f, 1.0f, 0.0f};  // headlight: towards the eye, in eye space
  b.light_color[count++] = glm::vec4(s.headlight);
  for (const DirectionalLight& l : s.lights) {
    if (count == PS_MAX_LIGHTS) break;
    b.light_dir[count] = glm::vec4(glm::vec3(glm::normalize(rotation_ * l.direction)), 0.0f);
    b.light_color[count++] = glm::vec4(l.color, 0.0f);
  }
  b.params = {float(scaled.near), s.gaussian_sigma, s.visibility_offset, float(count)};
  glNamedBufferSubData(ubo_, 0, sizeof b, &b);
  glBindBufferBase(GL_UNIFORM_BUFFER, PS_UBO_FRAME, ubo_);
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  glViewport(0, 0, target.width(), target.height());
  glDisable(GL_CULL_FACE);
}

glm::vec3 FrameContext::origin_eye(const glm::dvec3& origin) const {
  return glm::vec3(rotation_ * (origin - camera_.eye));
}

double FrameContext::resolve(RenderTarget& target, bool fade_coverage) {
  timer_.begin();
  glBindFramebuffer(GL_FRAMEBUFFER, target.resolve_fbo());
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glBindTextureUnit(PS_TEX_COLOR, target.accum_color());
  glBindTextureUnit(PS_TEX_NORMAL, target.accum_normal());
  glBindTextureUnit(PS_TEX_COVER, target.accum_cover());
  glBindTextureUnit(PS_TEX_BLEND, target.accum_blend());
  glBindTextureUnit(PS_TEX_BLEND_DEPTH, target.blend_depth());
  normalize_.use();
  glUniform1i(glGetUniformLocation(normalize_.id(), "fade_coverage"), fade_coverage ? 1 : 0);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  timer_.end();
  check_gl("normalization pass");
  return timer_.result_ms();
}

}  // namespace ps::render
