// Small OpenGL helpers shared by the renderers.
#pragma once

#include <epoxy/gl.h>

#include <cstddef>

namespace ps::render {

/// Enables attribute `location` of `vao`, reading `components` values of `type` at `offset` bytes into
/// each element of vertex buffer binding 0.
inline void vertex_attribute(GLuint vao, GLuint location, GLint components, GLenum type, GLboolean normalized,
                             std::size_t offset) {
  glEnableVertexArrayAttrib(vao, location);
  glVertexArrayAttribFormat(vao, location, components, type, normalized, GLuint(offset));
  glVertexArrayAttribBinding(vao, location, 0);
}

}  // namespace ps::render
