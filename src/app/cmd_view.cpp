// `phongsplat view`: a GLFW window over the renderer of `phongsplat render`, for a splat PLY, a point set
// or mesh, or a store streamed through the runtime. Each redraw renders into an offscreen RenderTarget the
// size of the framebuffer, draws the HUD over it and blits it to the window. The loop redraws continuously
// while the content settles (a store's detail arriving), a key moves the camera or a path replays, and
// otherwise sleeps in glfwWaitEvents until input asks for a redraw.
#include "app/commands.h"
#include "app/fit_pipeline.h"
#include "app/render_options.h"
#include "app/render_store.h"
#include "app/scene.h"
#include "app/store_view.h"
#include "app/stream_options.h"
#include "app/viewer_controls.h"
#include "io/store_format.h"
#include "render/camera_path.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/text_overlay.h"

#define GLFW_INCLUDE_NONE  // GL comes from libepoxy
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace ps::app {
namespace {

#define VIEW_CONTROLS_HELP                                                                            \
  "  left drag               orbit around the target (fly mode: look around)\n"                       \
  "  right drag, shift+left  pan\n"                                                                   \
  "  scroll                  zoom (dolly towards the target, never through it)\n"                     \
  "  double-click            orbit around the surface point under the cursor\n"                       \
  "  W A S D                 fly forward, left, back, right (speed: the distance to the surface/s)\n" \
  "  Tab                     toggle fly mode (left drag looks around the eye)\n"                      \
  "  F                       frame the whole model along the current view direction\n"               \
  "  1 / 2 / 3               flat / gouraud / phong shading (splats)\n"                               \
  "  [ / ]                   store: halve / double the SSE threshold\n"                               \
  "  - / =                   store: halve / double the splat budget\n"                                \
  "  L                       cycle lights: headlight, + key light, + fill light\n"                    \
  "  C                       toggle back-face culling (splats)\n"                                     \
  "  H                       toggle the heads-up display\n"                                           \
  "  R                       reset the camera\n"                                                      \
  "  P, F12                  save a screenshot (viewer-screenshot-NNN.png, or --screenshot)\n"        \
  "  Esc, Q                  quit\n"

constexpr const char* kHelp =
    "usage: phongsplat view INPUT [options]\n"
    "       phongsplat view STORE [options] [stream options]\n"
    "\n"
    "Shows INPUT in a window (GLFW, OpenGL 4.5 core; needs a display, e.g. xvfb-run) with the same Phong\n"
    "splatting passes as `phongsplat render`. INPUT is a splat PLY (from `phongsplat fit`), or a point set /\n"
    "mesh that is fitted on the fly, or with --mode mesh a mesh drawn by the ground-truth renderer.\n"
    "STORE (a directory from `phongsplat build`) streams through the runtime of `render STORE`: each frame\n"
    "draws the cut that has arrived while the loader threads read ahead; the frame never waits for I/O\n"
    "(unless --deterministic). Budgets and --sse apply as for `render STORE`.\n"
    "\n"
    "options:\n"
    "  --mode M                flat | gouraud | phong (default) | mesh\n"
    RENDER_OPTIONS_HELP
    "                          (--size is the window's; the image follows the window when resized)\n"
    "  --screenshot FILE.png   where P / F12 save (default viewer-screenshot-NNN.png in the current directory)\n"
    "  --frames N              render N frames, save the last to --screenshot if given, and exit\n"
    "  --camera-path PATH.json replay a camera path (the format of `render --camera-path`) and exit\n"
    "  --screenshot-dir DIR    with --camera-path: save every frame as DIR/frame_00000.png, ...\n"
    "  --no-hud                start with the heads-up display hidden (H toggles it)\n"
    "  --stats FILE.csv        STORE: one row per frame, the columns of `render STORE --stats` and ms_frame\n"
    "                          (the frame's wall time); --frames and --camera-path also print its median, p99\n"
    "  --epsilon E|auto        fitting tolerance for point/mesh input (default auto, as in `fit --help`)\n"
    "  --samples N             mesh input: samples to fit (default 100000)\n"
    "  --quiet                 no progress on stderr\n"
    "  --help                  this text\n"
    "\n"
    "stream options (STORE):\n"
    STREAM_OPTIONS_HELP
    "\n"
    "controls:\n"
    VIEW_CONTROLS_HELP
    "\n"
    "Screenshots hold what the window shows, the HUD included while it is shown.\n";

/// The window's interactive state. GLFW callbacks only record into it (and call the picker); the loop
/// renders and saves, so nothing throws through GLFW's C frames.
struct Viewer {
  explicit Viewer(ViewerControls c) : controls(std::move(c)) {}
  ViewerControls controls;
  render::RenderSettings settings;
  ViewContent* content = nullptr;
  bool mesh_mode = false;
  int lighting = 0;
  bool dirty = true, screenshot = false, hud = true;
  bool replaying = false;  ///< a camera path drives the camera; input changes nothing
  render::RenderTarget* target = nullptr;  ///< the last frame drawn (picking reads it)
  int window_w = 1, window_h = 1;
  std::optional<glm::dvec3> picked;
};

Viewer& viewer_of(GLFWwindow* w) { return *static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

void say(const std::string& line) {
  std::puts(line.c_str());
  std::fflush(stdout);
}

void on_char(GLFWwindow* w, unsigned codepoint) {
  Viewer& v = viewer_of(w);
  const int c = codepoint < 128 ? std::tolower(int(codepoint)) : 0;
  constexpr render::ShadingMode modes[] = {render::ShadingMode::flat, render::ShadingMode::gouraud,
                                           render::ShadingMode::phong};
  auto report = [&](const std::optional<std::string>& line) {
    say(line ? *line : "that key applies to stores");
    v.dirty = true;
  };
  switch (c) {
    case '1': case '2': case '3':
      if (v.mesh_mode) {
        say("shading: the mesh is always Phong shaded (1/2/3 apply to splats)");
        break;
      }
      v.settings.mode = modes[c - '1'];
      say(std::string("shading: ") + render::to_string(v.settings.mode));
      v.dirty = true;
      break;
    case 'l':
      v.lighting = (v.lighting + 1) % kLightingPresets;
      say(std::string("lights: ") + lighting_preset(v.lighting).name);
      v.dirty = true;
      break;
    case 'c':
      v.settings.cull_backfaces = !v.settings.cull_backfaces;
      say(std::string("back-face culling: ") + (v.settings.cull_backfaces ? "on" : "off") +
          (v.mesh_mode ? " (splats only; the mesh renderer draws both sides)" : ""));
      v.dirty = true;
      break;
    case 'r': v.controls.reset(), v.dirty = true; break;
    case 'f': v.controls.frame_all(), v.dirty = true; break;
    case 'h': v.hud = !v.hud, v.dirty = true; break;
    case '[': report(v.content->scale_sse(0.5)); break;
    case ']': report(v.content->scale_sse(2.0)); break;
    case '-': report(v.content->scale_splat_budget(0.5)); break;
    case '=': case '+': report(v.content->scale_splat_budget(2.0)); break;
    case 'p': v.screenshot = true; break;
    case 'q': glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    default: break;
  }
}

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  Viewer& v = viewer_of(w);
  if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(w, GLFW_TRUE);
  if (key == GLFW_KEY_F12) v.screenshot = true;
  if (key == GLFW_KEY_TAB) {
    v.controls.set_fly(!v.controls.flying());
    say(v.controls.flying() ? "fly mode: W A S D move, left drag looks around" : "orbit mode");
    v.dirty = true;
  }
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  Viewer& v = viewer_of(w);
  if (v.replaying) return;
  const MouseButton b = button == GLFW_MOUSE_BUTTON_LEFT    ? MouseButton::left
                        : button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::right
                                                            : MouseButton::middle;
  if (action == GLFW_PRESS) {
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(w, &x, &y);
    if (v.controls.press(b, (mods & GLFW_MOD_SHIFT) != 0, x, y, glfwGetTime())) v.dirty = true;
  } else if (action == GLFW_RELEASE) {
    v.controls.release(b);
  }
}

void on_cursor(GLFWwindow* w, double x, double y) {
  if (!viewer_of(w).replaying && viewer_of(w).controls.move(x, y)) viewer_of(w).dirty = true;
}

void on_scroll(GLFWwindow* w, double, double dy) {
  if (!viewer_of(w).replaying && viewer_of(w).controls.scroll(dy)) viewer_of(w).dirty = true;
}

void on_window_size(GLFWwindow* w, int width, int height) {
  Viewer& v = viewer_of(w);
  v.controls.set_viewport(width, height);
  v.window_w = std::max(width, 1), v.window_h = std::max(height, 1);
}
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
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glNamedFramebufferReadBuffer(target.resolve_fbo(), GL_COLOR_ATTACHMENT0);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_FRAMEBUFFER_SRGB);  // the resolved colour is already sRGB-encoded
  glBlitNamedFramebuffer(target.resolve_fbo(), 0, 0, 0, target.width(), target.height(), 0, 0, target.width(),
                         target.height(), GL_COLOR_BUFFER_BIT, GL_NEAREST);
  render::check_gl("blit to the window");
}

/// The HUD: the viewer's line, the content's lines, the picked point and a hint.
std::vector<std::string> hud_lines(const Viewer& v, double frame_ms) {
  std::vector<std::string> lines;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s | %s | frame %.1f ms (%.0f fps)",
                v.mesh_mode ? "mesh" : render::to_string(v.settings.mode), v.controls.flying() ? "fly" : "orbit",
                frame_ms, frame_ms > 0.0 ? 1000.0 / frame_ms : 0.0);
  lines.push_back(buf);
  v.content->describe(lines);
  if (v.picked) {
    std::snprintf(buf, sizeof buf, "picked %.3f, %.3f, %.3f", v.picked->x, v.picked->y, v.picked->z);
    lines.push_back(buf);
  } else {
    lines.push_back("double-click a surface to orbit around it");
  }
  lines.push_back("H hides this; view --help lists the keys");
  return lines;
}

void save_png(const std::string& path, const render::RenderTarget& target, bool unattended) {
  const render::Image image = render::image_from_gl(target.read_color(), target.width(), target.height());
  if (unattended) {
    render::write_png(path, image);  // a failure is the command's failure
    return;
  }
  try {  // interactive: report and keep viewing
    render::write_png(path, image);
    say("saved " + path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "phongsplat view: screenshot not saved: %s\n", e.what());
  }
}

}  // namespace

int cmd_view(const Arguments& args) {
  CLI::App app("phongsplat view", "view");
  setup_cli(app, kHelp);
  RenderOptions options;
  stream::StreamConfig stream_config;
  std::optional<std::string> screenshot_path, screenshot_dir, camera_path, stats_path;
  std::optional<long long> frames;
  bool no_hud = false;
  std::vector<std::string> inputs;
  add_render_options(app, options);
  const std::vector<CLI::Option*> stream_options = add_stream_options(app, stream_config);
  add_text(app, "--screenshot", screenshot_path, "FILE.png");
  add_text(app, "--screenshot-dir", screenshot_dir, "DIR");
  add_text(app, "--camera-path", camera_path, "PATH.json");
  add_whole(app, "--frames", frames, 1, 1ll << 40);
  app.add_flag("--no-hud", no_hud);
  add_text(app, "--stats", stats_path, "FILE.csv");
  add_positionals(app, inputs);
  if (!parse_cli(app, args)) return 0;
  const bool stream_given = any_given(stream_options);
  if (inputs.size() != 1) throw UsageError("expected exactly one INPUT, got " + std::to_string(inputs.size()));
  if (screenshot_dir && !camera_path) throw UsageError("--screenshot-dir DIR goes with --camera-path");
  if (camera_path && frames) throw UsageError("--camera-path replays the whole path; --frames does not apply");
  const bool store = is_store(inputs[0]);
  if (stream_given && !store) throw UsageError("stream options apply to a store (a directory from `build`)");
  if (store && options.mesh_mode) throw UsageError("--mode mesh draws meshes; a store holds splats");
  if (stats_path && !store) throw UsageError("--stats FILE.csv records a store's streaming; INPUT is not a store");
  std::vector<render::Camera> path;
  if (camera_path) path = render::read_camera_path(*camera_path);  // bad paths fail before the window opens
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

  std::unique_ptr<ViewContent> content;
  if (store)
    content = std::make_unique<StoreContent>(inputs[0], stream_config);
  else
    content = std::make_unique<SceneContent>(load_scene(inputs[0], options));
  int fb_w = 0, fb_h = 0, win_w = 0, win_h = 0;
  glfwGetFramebufferSize(window, &fb_w, &fb_h);
  glfwGetWindowSize(window, &win_w, &win_h);
  if (fb_w > 0 && fb_h > 0) options.width = fb_w, options.height = fb_h;  // the aspect the image will have
  const Bounds bounds = content->bounds();
  const render::Camera home = make_camera(options, bounds);
  Viewer viewer(ViewerControls(home, options.camera ? home.up : options.up, bounds));
  viewer.settings = options.settings;
  viewer.content = content.get();
  viewer.mesh_mode = mesh_mode;
  viewer.hud = !no_hud;
  viewer.replaying = !path.empty();
  viewer.controls.set_viewport(win_w, win_h);
  viewer.window_w = std::max(win_w, 1), viewer.window_h = std::max(win_h, 1);
  viewer.controls.set_picker([&viewer](const render::Camera& camera, double x, double y) {
    if (!viewer.target) return std::optional<glm::dvec3>();
    // Cursor (window units) to target pixels: they differ on high-density displays.
    const double sx = double(viewer.target->width()) / viewer.window_w;
    const double sy = double(viewer.target->height()) / viewer.window_h;
    viewer.picked = viewer.content->pick(camera, *viewer.target, x * sx, y * sy);
    if (viewer.picked)
      std::printf("picked %.6f %.6f %.6f\n", viewer.picked->x, viewer.picked->y, viewer.picked->z);
    else
      std::printf("picked nothing: no surface under the cursor\n");
    std::fflush(stdout);
    return viewer.picked;
  });
  if (screenshot_dir) std::filesystem::create_directories(*screenshot_dir);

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
  render::TextOverlay overlay;
  {
    // Every shader variant and GL state of a frame, drawn once before the first frame (the driver may
    // compile each on first use): the passes in every mode and fade state, the HUD and the blit.
    content->warm_up();
    render::RenderTarget scratch(8, 8);
    overlay.draw(scratch.resolve_fbo(), scratch.width(), scratch.height(), {"0"}, 1);
    blit_to_window(scratch);
    glFinish();
  }
  std::string csv = stats_path ? std::string(kStreamCsvHeader) : std::string();
  if (stats_path) csv.insert(csv.size() - 1, ",ms_frame");
  std::vector<double> frame_times;
  long long frames_done = 0;
  double frame_ms = 0.0, last_move = glfwGetTime();
  const long long frame_goal = path.empty() ? (frames ? *frames : 0) : (long long)path.size();
  while (!glfwWindowShouldClose(window)) {
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    const bool visible = fb_w > 0 && fb_h > 0;  // zero while minimized
    // W A S D: fly at the distance to the surface per second (what is in memory says how far it is).
    const double now = glfwGetTime(), dt = std::min(now - last_move, 0.1);
    last_move = now;
    const double forward = double(glfwGetKey(window, GLFW_KEY_W) == GLFW_PRESS) -
                           double(glfwGetKey(window, GLFW_KEY_S) == GLFW_PRESS);
    const double right = double(glfwGetKey(window, GLFW_KEY_D) == GLFW_PRESS) -
                         double(glfwGetKey(window, GLFW_KEY_A) == GLFW_PRESS);
    const bool flying = !viewer.replaying && (forward != 0.0 || right != 0.0);
    if (flying) {
      const render::Camera c = viewer.controls.camera();
      const glm::dvec3 dir = glm::normalize(c.target - c.eye);
      const double d = content->surface_distance(c.eye, dir).value_or(viewer.controls.distance());
      viewer.controls.fly(forward, right, std::max(d, 1e-6 * glm::length(bounds.extent())) * dt);
      viewer.dirty = true;
    }
    const bool replay = viewer.replaying && frames_done < frame_goal;
    if (visible && (viewer.dirty || frame_goal || content->settling())) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!target || target->width() != fb_w || target->height() != fb_h) {
        viewer.target = nullptr;
        target = std::make_unique<render::RenderTarget>(fb_w, fb_h);
      }
      const render::Camera camera = replay ? path[std::size_t(frames_done)] : viewer.controls.camera();
      render::RenderSettings settings = viewer.settings;
      const LightingPreset preset = lighting_preset(viewer.lighting);
      settings.headlight = preset.headlight;
      for (const EyeLight& l : preset.lights) settings.lights.push_back({eye_to_world(camera, l.direction), l.color});
      content->draw(camera, *target, settings);
      viewer.target = target.get();
      if (viewer.hud)
        overlay.draw(target->resolve_fbo(), target->width(), target->height(), hud_lines(viewer, frame_ms),
                     std::max(1, target->height() / 360));
      blit_to_window(*target);
      glfwSwapBuffers(window);
      viewer.dirty = false;
      ++frames_done;
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      frame_ms = frame_ms > 0.0 ? 0.8 * frame_ms + 0.2 * ms : ms;
      frame_times.push_back(ms);
      if (stats_path) {
        char wall[32];
        std::snprintf(wall, sizeof wall, ",%.3f\n", ms);
        csv += content->stats_row(std::size_t(frames_done - 1)).value_or("") + wall;
      }
      if (screenshot_dir) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05lld.png", frames_done - 1);
        save_png(*screenshot_dir + name, *target, true);
      }
    }
    const bool last = frame_goal && frames_done >= frame_goal;
    if ((viewer.screenshot || (last && screenshot_path)) && target) {
      save_png(screenshot_path ? *screenshot_path : next_screenshot_name(), *target, last);
      viewer.screenshot = false;
    }
    if (last) {
      std::vector<double> sorted = frame_times;
      std::sort(sorted.begin(), sorted.end());
      auto at = [&](double p) { return sorted[std::min(sorted.size() - 1, std::size_t(p * double(sorted.size() - 1) + 0.5))]; };
      if (!sorted.empty())
        std::printf("view: %zu frames, frame ms median %.2f, p99 %.2f, max %.2f\n", sorted.size(), at(0.5), at(0.99),
                    sorted.back());
      std::fflush(stdout);
      break;
    }
    if ((frame_goal && visible) || flying || content->settling())
      glfwPollEvents();
    else
      glfwWaitEvents();
  }
  if (stats_path) write_file_atomic(*stats_path, csv.data(), csv.size());
  return 0;
}

}  // namespace ps::app
