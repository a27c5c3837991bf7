#include "render/mesh_renderer.h"

#include "render/gl_context.h"
#include "render/gl_util.h"
#include "render/gpu_layout.h"

#include <epoxy/gl.h>

#include <vector>

namespace ps::render {

MeshBatch::MeshBatch(const Mesh& mesh) : triangles_(mesh.triangles.size()) {
  origin_ = bounds_of(mesh.vertices).center();
  std::vector<GpuMeshVertex> v;
  v.reserve(triangles_ * 3);
  for (std::size_t t = 0; t < triangles_; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = mesh.triangles[t][std::size_t(k)];
      GpuMeshVertex g{};
      const glm::vec3 p(mesh.vertices[i] - origin_);
      const glm::vec3 n = t * 3 + std::size_t(k) < mesh.corner_normals.size() ? mesh.corner_normals[t * 3 + std::size_t(k)]
                                                                               : glm::vec3(0.0f);
      const glm::u8vec3 c = mesh.colors.empty() ? glm::u8vec3(200) : mesh.colors[i];
      for (int a = 0; a < 3; ++a) g.position[a] = p[a], g.normal[a] = n[a], g.color[a] = c[a];
      g.color[3] = 255;
      v.push_back(g);
    }
  glCreateBuffers(1, &vbo_);
  glNamedBufferStorage(vbo_, GLsizeiptr(std::max<std::size_t>(1, v.size()) * sizeof(GpuMeshVertex)),
                       v.empty() ? nullptr : v.data(), 0);
  glCreateVertexArrays(1, &vao_);
  glVertexArrayVertexBuffer(vao_, 0, vbo_, 0, sizeof(GpuMeshVertex));
  auto attr = [&](GLuint loc, GLint n, GLenum type, GLboolean normalized, std::size_t offset) {
    vertex_attribute(vao_, loc, n, type, normalized, offset);
  };
  attr(PS_ATTR_MESH_POSITION, 3, GL_FLOAT, GL_FALSE, offsetof(GpuMeshVertex, position));
  attr(PS_ATTR_MESH_NORMAL, 3, GL_FLOAT, GL_FALSE, offsetof(GpuMeshVertex, normal));
  attr(PS_ATTR_MESH_COLOR, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(GpuMeshVertex, color));
  check_gl("MeshBatch upload");
}

MeshBatch::~MeshBatch() {
  glDeleteVertexArrays(1, &vao_);
  glDeleteBuffers(1, &vbo_);
}

MeshRenderer::MeshRenderer() : program_("mesh_vs.glsl", "", "mesh_fs.glsl") {}

FrameStats MeshRenderer::render(const Camera& camera, const MeshBatch& mesh, RenderTarget& target,
                                const RenderSettings& s) {
  FrameStats stats;
  stats.submitted = stats.drawn = mesh.triangles();
  frame_.begin(camera, target, s);
  target.clear_accumulation();
  glBindFramebuffer(GL_FRAMEBUFFER, target.accum_fbo());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  if (s.cull_backfaces) glEnable(GL_CULL_FACE);  // counter-clockwise front faces, as OFF/OBJ/PLY store them
  timer_.begin();
  program_.use();
  const glm::vec3 o = frame_.origin_eye(mesh.origin());
  glUniform3f(glGetUniformLocation(program_.id(), "origin_eye"), o.x, o.y, o.z);
  glBindVertexArray(mesh.vao());
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(mesh.triangles() * 3));
  timer_.end();
  glDisable(GL_CULL_FACE);
  stats.ms_accumulate = timer_.result_ms();
  check_gl("mesh pass");
  stats.ms_normalize = frame_.resolve(target);
  return stats;
}

}  // namespace ps::render
