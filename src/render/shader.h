// GLSL programs built from the embedded shaders/ sources, with variants chosen by injected #defines.
#pragma once

#include <epoxy/gl.h>

#include <string>
#include <vector>

namespace ps::render {

/// A linked program. Sources are file names in shaders/ (embedded); `#include "name"` lines inside them
/// are replaced by that file's text (once per file), and each define "NAME" or "NAME VALUE" becomes a
/// `#define` after the `#version` line. Throws GlError with the compiler log on failure.
class Program {
 public:
  Program() = default;
  Program(const std::string& vertex, const std::string& geometry, const std::string& fragment,
          const std::vector<std::string>& defines = {});
  ~Program();
  Program(Program&& other) noexcept;
  Program& operator=(Program&& other) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  GLuint id() const { return id_; }
  void use() const { glUseProgram(id_); }

 private:
  GLuint id_ = 0;
};

/// Compiles one stage from finished GLSL text (a #version line first); `name` labels errors. Throws GlError
/// with the compiler log on failure. Program uses it for every stage; tests use it for stages Program lacks.
GLuint compile_shader_source(GLenum stage, const std::string& text, const std::string& name);

/// The source text of shaders/`name` with includes resolved and `defines` injected (exposed for tests).
std::string preprocess_shader(const std::string& name, const std::vector<std::string>& defines);

}  // namespace ps::render
