// Context creation. EGL: Khronos EGL 1.5 with EGL_KHR_surfaceless_context and the platform extensions
// EGL_MESA_platform_surfaceless / EGL_EXT_platform_device; GL entry points through libepoxy.
#include "render/gl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <string>
#include <vector>

namespace ps::render {
namespace {

// GLFW reports why something failed only through its error callback.
thread_local std::string glfw_last_error;

std::string egl_error_text() {
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04x", unsigned(eglGetError()));
  return buf;
}

class EglContext : public GlContext {
 public:
  EglContext() {
    for (EGLDisplay candidate : candidate_displays()) {
      EGLint major = 0, minor = 0;
      if (candidate == EGL_NO_DISPLAY || !eglInitialize(candidate, &major, &minor)) continue;
      if (try_context(candidate)) {
        display_ = candidate;
        return;
      }
      eglTerminate(candidate);
    }
    throw GlError("no EGL display offers an OpenGL 4.5 core context without a surface (" + egl_error_text() + ")");
  }
  ~EglContext() override {
    if (display_ != EGL_NO_DISPLAY) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      eglTerminate(display_);
    }
  }
  void make_current() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw GlError("eglMakeCurrent failed: " + egl_error_text());
  }

 private:
  static std::vector<EGLDisplay> candidate_displays() {
    std::vector<EGLDisplay> out;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::string ext = client ? client : "";
    if (ext.find("EGL_MESA_platform_surfaceless") != std::string::npos)
      out.push_back(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr));
    if (ext.find("EGL_EXT_platform_device") != std::string::npos) {
      EGLDeviceEXT devices[16];
      EGLint count = 0;
      if (eglQueryDevicesEXT(16, devices, &count))
        for (EGLint i = 0; i < count; ++i)
          out.push_back(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr));
    }
    out.push_back(eglGetDisplay(EGL_DEFAULT_DISPLAY));
    return out;
  }

  bool try_context(EGLDisplay display) {
    if (!eglBindAPI(EGL_OPENGL_API)) return false;
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(display, config_attribs, &config, 1, &count) || count == 0) config = EGL_NO_CONFIG_KHR;
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display, config, EGL_NO_CONTEXT, attribs);
    if (context_ == EGL_NO_CONTEXT) return false;
    display_ = display;
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      eglDestroyContext(display, context_);
      context_ = EGL_NO_CONTEXT;
      display_ = EGL_NO_DISPLAY;
      return false;
    }
    return true;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::string GlContext::description() const {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_VENDOR) + " | " + str(GL_RENDERER) + " | " + str(GL_VERSION);
}

std::unique_ptr<GlContext> create_headless_context() { return std::make_unique<EglContext>(); }

WindowContext::WindowContext(int width, int height, const std::string& title) {
  glfwSetErrorCallback([](int, const char* description) { glfw_last_error = description ? description : "?"; });
  if (!glfwInit()) throw GlError("glfwInit failed (no display? run under xvfb-run): " + glfw_last_error);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw GlError("cannot open a window with an OpenGL 4.5 core context: " + glfw_last_error);
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
}

WindowContext::~WindowContext() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

void WindowContext::make_current() { glfwMakeContextCurrent(window_); }

void check_gl(const char* what) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "OpenGL error 0x%04x in %s", unsigned(e), what);
    throw GlError(buf);
  }
}

}  // namespace ps::render
