#include "render/shader.h"

#include "render/gl_context.h"
#include "render/shader_sources.h"

#include <set>
#include <sstream>

namespace ps::render {
namespace {

const std::string& source_of(const std::string& name) {
  const auto& all = shader_sources();
  const auto it = all.find(name);
  if (it == all.end()) throw GlError("no embedded shader named " + name);
  return it->second;
}

void expand(const std::string& name, std::set<std::string>& seen, std::ostringstream& out) {
  if (!seen.insert(name).second) return;
  std::istringstream in(source_of(name));
  std::string line;
  while (std::getline(in, line)) {
    const auto hash = line.find_first_not_of(" \t");
    if (hash != std::string::npos && line.compare(hash, 8, "#include") == 0) {
      const auto a = line.find('"'), b = line.rfind('"');
      if (a == std::string::npos || b <= a) throw GlError(name + ": malformed #include: " + line);
      expand(line.substr(a + 1, b - a - 1), seen, out);
      continue;
    }
    out << line << '\n';
  }
}

GLuint compile(GLenum stage, const std::string& name, const std::vector<std::string>& defines) {
  return compile_shader_source(stage, preprocess_shader(name, defines), name);
}

}  // namespace

GLuint compile_shader_source(GLenum stage, const std::string& text, const std::string& name) {
  const GLuint s = glCreateShader(stage);
  const char* src = text.c_str();
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw GlError("cannot compile " + name + ":\n" + log);
  }
  return s;
}

std::string preprocess_shader(const std::string& name, const std::vector<std::string>& defines) {
  std::ostringstream body;
  std::set<std::string> seen;
  expand(name, seen, body);
  std::string text = body.str();
  // Defines go right after the #version line, which must come first.
  std::string head;
  for (const auto& d : defines) head += "#define " + d + "\n";
  const auto version = text.find("#version");
  if (version == std::string::npos) throw GlError(name + ": no #version line");
  const auto eol = text.find('\n', version);
  text.insert(eol + 1, head);
  return text;
}

Program::Program(const std::string& vertex, const std::string& geometry, const std::string& fragment,
                 const std::vector<std::string>& defines) {
  std::vector<GLuint> shaders = {compile(GL_VERTEX_SHADER, vertex, defines)};
  if (!geometry.empty()) shaders.push_back(compile(GL_GEOMETRY_SHADER, geometry, defines));
  shaders.push_back(compile(GL_FRAGMENT_SHADER, fragment, defines));
  id_ = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(id_, s);
  glLinkProgram(id_);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(id_, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(id_, len, nullptr, log.data());
    glDeleteProgram(id_);
    id_ = 0;
    throw GlError("cannot link " + vertex + " + " + fragment + ":\n" + log);
  }
}

Program::~Program() {
  if (id_) glDeleteProgram(id_);
}

Program::Program(Program&& other) noexcept : id_(other.id_) { other.id_ = 0; }

Program& Program::operator=(Program&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteProgram(id_);
    id_ = other.id_;
    other.id_ = 0;
  }
  return *this;
}

}  // namespace ps::render
