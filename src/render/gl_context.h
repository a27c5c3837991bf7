// OpenGL 4.5 core contexts: headless through EGL (tests, batch renders, servers) or a GLFW window.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

struct GLFWwindow;

namespace ps::render {

/// Thrown when no suitable OpenGL context can be created (message says which step failed).
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A current OpenGL 4.5 core context. Destroying it releases the context.
class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void make_current() = 0;
  /// "vendor | renderer | version", for reports.
  std::string description() const;
};

/// Headless context with no surface: EGL_MESA_platform_surfaceless first, then EGL device enumeration
/// (EGL_EXT_platform_device, e.g. NVIDIA without a display), then the default display. Rendering goes
/// to framebuffer objects. Throws GlError.
std::unique_ptr<GlContext> create_headless_context();

/// A window with a 4.5 core context (GLFW; needs a display, e.g. under xvfb-run). Throws GlError.
class WindowContext : public GlContext {
 public:
  WindowContext(int width, int height, const std::string& title);
  ~WindowContext() override;
  void make_current() override;
  GLFWwindow* window() const { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

/// Checks glGetError and throws GlError naming `what` when an error is pending.
void check_gl(const char* what);

}  // namespace ps::render
