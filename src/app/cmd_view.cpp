// `phongsplat view`: the renderer of `phongsplat render` in a GLFW window with an orbit camera. Each
// redraw renders into an offscreen RenderTarget the size of the framebuffer and blits its resolved colour
// to the window; the loop sleeps in glfwWaitEvents until input, a resize or an expose asks for a redraw.
#include "app/commands.h"
#include "app/scene.h"
#include "app/fit_pipeline.h"
#include "app/render_options.h"
#include "app/viewer_controls.h"
#include "io/mesh.h"
#include "io/splat_ply.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/mesh_renderer.h"
#include "render/splat_renderer.h"

#define GLFW_INCLUDE_NONE  // GL comes from libepoxy
#include <GLFW/glfw3.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace ps::app {
namespace {

#define VIEW_CONTROLS_HELP                                                      \
  "  left drag               orbit around the target\n"                        \
  "  right drag, shift+left  pan\n"                                             \
  "  scroll                  zoom (dolly towards the target, never through it)\n" \
  "  1 / 2 / 3               flat / gouraud / phong shading (splats)\n"         \
  "  L                       cycle lights: headlight, + key light, + fill light\n" \
  "  C                       toggle back-face culling (splats)\n"               \
  "  R                       reset the camera\n"                                \
  "  S, F12                  save a screenshot (viewer-screenshot-NNN.png, or --screenshot)\n" \
  "  Esc, Q                  quit\n"

constexpr const char* kHelp =
    "usage: phongsplat view INPUT [options]\n"
    "\n"
    "Shows INPUT in a window (GLFW, OpenGL 4.5 core; needs a display, e.g. xvfb-run) with the same Phong\n"
    "splatting passes as `phongsplat render`. INPUT is a splat PLY (from `phongsplat fit`), or a point set /\n"
    "mesh that is fitted on the fly, or with --mode mesh a mesh drawn by the ground-truth renderer.\n"
    "\n"
    "options:\n"
    "  --mode M                flat | gouraud | phong (default) | mesh\n"
    RENDER_OPTIONS_HELP
    "                          (--size is the window's; the image follows the window when resized)\n"
    "  --screenshot FILE.png   where S / F12 save (default viewer-screenshot-NNN.png in the current directory)\n"
    "  --frames N              render N frames, save the last to --screenshot if given, and exit\n"
    "  --epsilon E             fitting tolerance for point/mesh input (default 0.001 x diagonal)\n"
    "  --samples N             mesh input: samples to fit (default 100000)\n"
    "  --quiet                 no progress on stderr\n"
    "  --help                  this text\n"
    "\n"
    "controls:\n"
    VIEW_CONTROLS_HELP;

/// What is drawn: splats, or with --mode mesh the mesh. Needs the window's context current.
/// The window's interactive state. GLFW callbacks only record into it; the loop renders and saves, so
/// nothing throws through GLFW's C frames.
struct Viewer {
  ViewerControls controls;
  render::RenderSettings settings;
  bool mesh_mode = false;
  int lighting = 0;
  bool dirty = true, screenshot = false;
};

Viewer& viewer_of(GLFWwindow* w) { return *static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

void on_char(GLFWwindow* w, unsigned codepoint) {
  Viewer& v = viewer_of(w);
  const int c = codepoint < 128 ? std::tolower(int(codepoint)) : 0;
  constexpr render::ShadingMode modes[] = {render::ShadingMode::flat, render::ShadingMode::gouraud,
                                           render::ShadingMode::phong};
  switch (c) {
    case '1': case '2': case '3':
      if (v.mesh_mode) {
        std::puts("shading: the mesh is always Phong shaded (1/2/3 apply to splats)");
        break;
      }
      v.settings.mode = modes[c - '1'];
      std::printf("shading: %s\n", render::to_string(v.settings.mode));
      v.dirty = true;
      break;
    case 'l':
      v.lighting = (v.lighting + 1) % kLightingPresets;
      std::printf("lights: %s\n", lighting_preset(v.lighting).name);
      v.dirty = true;
      break;
    case 'c':
      v.settings.cull_backfaces = !v.settings.cull_backfaces;
      std::printf("back-face culling: %s%s\n", v.settings.cull_backfaces ? "on" : "off",
                  v.mesh_mode ? " (splats only; the mesh renderer draws both sides)" : "");
      v.dirty = true;
      break;
    case 'r':
      v.controls.reset();
      v.dirty = true;
      break;
    case 's': v.screenshot = true; break;
    case 'q': glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    default: break;
  }
  std::fflush(stdout);
}

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(w, GLFW_TRUE);
  if (key == GLFW_KEY_F12) viewer_of(w).screenshot = true;
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  Viewer& v = viewer_of(w);
  const MouseButton b = button == GLFW_MOUSE_BUTTON_LEFT    ? MouseButton::left
                        : button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::right
                                                            : MouseButton::middle;
  if (action == GLFW_PRESS) {
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(w, &x, &y);
    v.controls.press(b, (mods & GLFW_MOD_SHIFT) != 0, x, y);
  } else if (action == GLFW_RELEASE) {
    v.controls.release(b);
  }
}

void on_cursor(GLFWwindow* w, double x, double y) {
  if (viewer_of(w).controls.move(x, y)) viewer_of(w).dirty = true;
}

void on_scroll(GLFWwindow* w, double, double dy) {
  if (viewer_of(w).controls.scroll(dy)) viewer_of(w).dirty = true;
}

void on_window_size(GLFWwindow* w, int width, int height) { viewer_of(w).controls.set_viewport(width, height); }
void on_redraw_needed(GLFWwindow* w) { viewer_of(w).dirty = true; }
void on_framebuffer_size(GLFWwindow* w, int, int) { viewer_of(w).dirty = true; }

/// The first viewer-screenshot-NNN.png in the current directory that does not exist yet.
std::string next_screenshot_name() {
  for (int i = 0;; ++i) {
    char name[48];
    std::snprintf(name, sizeof name, "viewer-screenshot-%03d.png", i);
    if (!std::filesystem::exists(name)) return name;
  }
}

void blit_to_window(const render::RenderTarget& target) {
  glNamedFramebufferReadBuffer(target.resolve_fbo(), GL_COLOR_ATTACHMENT0);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_FRAMEBUFFER_SRGB);  // the resolved colour is already sRGB-encoded
  glBlitNamedFramebuffer(target.resolve_fbo(), 0, 0, 0, target.width(), target.height(), 0, 0, target.width(),
                         target.height(), GL_COLOR_BUFFER_BIT, GL_NEAREST);
  render::check_gl("blit to the window");
}

std::string window_title(const std::string& input, const Viewer& v, const render::FrameStats& st) {
  const std::string name = std::filesystem::path(input).filename().string();
  char buf[256];
  if (v.mesh_mode)
    std::snprintf(buf, sizeof buf, "phongsplat view: %s | mesh | %.1f ms | %zu triangles", name.c_str(),
                  st.ms_total(), st.drawn);
  else
    std::snprintf(buf, sizeof buf, "phongsplat view: %s | %s%s | %.1f ms | %zu / %zu splats drawn", name.c_str(),
                  render::to_string(v.settings.mode), v.settings.cull_backfaces ? ", culled" : "", st.ms_total(),
                  st.drawn, st.submitted);
  return buf;
}

}  // namespace

int cmd_view(Args& args) {
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  RenderOptions options = parse_render_options(args);
  const auto screenshot_path = args.value("screenshot");
  const auto frames = args.integer("frames", 1, 1ll << 40);
  const auto inputs = args.finish();
  if (inputs.size() != 1) throw UsageError("expected exactly one INPUT, got " + std::to_string(inputs.size()));
  const bool mesh_mode = options.mesh_mode;

  // The window first: without a display this fails at once, not after a long fit.
  render::WindowContext context(options.width, options.height, "phongsplat view: loading " + inputs[0]);
  GLFWwindow* window = context.window();
  const glm::vec3 bg = options.settings.background;  // sRGB, as the resolve pass writes it
  glClearColor(bg.x, bg.y, bg.z, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glfwSwapBuffers(window);
  std::printf("phongsplat view: %s\nOpenGL: %s\ncontrols:\n%s", inputs[0].c_str(), context.description().c_str(),
              VIEW_CONTROLS_HELP);
  std::fflush(stdout);

  Scene scene = load_scene(inputs[0], options);
  int fb_w = 0, fb_h = 0, win_w = 0, win_h = 0;
  glfwGetFramebufferSize(window, &fb_w, &fb_h);
  glfwGetWindowSize(window, &win_w, &win_h);
  if (fb_w > 0 && fb_h > 0) options.width = fb_w, options.height = fb_h;  // the aspect the image will have
  const render::Camera home = make_camera(options, scene.bounds);
  Viewer viewer{ViewerControls(home, options.camera ? home.up : options.up, scene.bounds), options.settings,
                mesh_mode};
  viewer.controls.set_viewport(win_w, win_h);

  glfwSetWindowUserPointer(window, &viewer);
  glfwSetCharCallback(window, on_char);
  glfwSetKeyCallback(window, on_key);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetWindowSizeCallback(window, on_window_size);
  glfwSetFramebufferSizeCallback(window, on_framebuffer_size);
  glfwSetWindowRefreshCallback(window, on_redraw_needed);

  std::unique_ptr<render::RenderTarget> target;
  long long frames_done = 0;
  while (!glfwWindowShouldClose(window)) {
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    const bool visible = fb_w > 0 && fb_h > 0;  // zero while minimized
    if (visible && (viewer.dirty || frames)) {
      if (!target || target->width() != fb_w || target->height() != fb_h)
        target = std::make_unique<render::RenderTarget>(fb_w, fb_h);
      const render::Camera camera = viewer.controls.camera();
      render::RenderSettings settings = viewer.settings;
      const LightingPreset preset = lighting_preset(viewer.lighting);
      settings.headlight = preset.headlight;
      for (const EyeLight& l : preset.lights) settings.lights.push_back({eye_to_world(camera, l.direction), l.color});
      const render::FrameStats st = scene.draw(camera, *target, settings);
      blit_to_window(*target);
      glfwSwapBuffers(window);
      glfwSetWindowTitle(window, window_title(inputs[0], viewer, st).c_str());
      viewer.dirty = false;
      ++frames_done;
    }
    const bool last = frames && frames_done >= *frames;
    if ((viewer.screenshot || (last && screenshot_path)) && target) {
      const std::string path = screenshot_path ? *screenshot_path : next_screenshot_name();
      const render::Image image = render::image_from_gl(target->read_color(), target->width(), target->height());
      viewer.screenshot = false;
      if (last) {
        render::write_png(path, image);  // unattended: a failure is the command's failure
      } else {
        try {  // interactive: report and keep viewing
          render::write_png(path, image);
          std::printf("saved %s\n", path.c_str());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "phongsplat view: screenshot not saved: %s\n", e.what());
        }
      }
      std::fflush(stdout);
    }
    if (last) break;
    if (frames && visible)
      glfwPollEvents();
    else
      glfwWaitEvents();
  }
  return 0;
}

}  // namespace ps::app
