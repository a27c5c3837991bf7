// The GLSL sources of shaders/, embedded into the binary at build time (cmake/embed_shaders.cmake).
#pragma once

#include <map>
#include <string>

namespace ps::render {

/// File name (e.g. "splat_fs.glsl") -> text, for every file in shaders/.
const std::map<std::string, std::string>& shader_sources();

}  // namespace ps::render
