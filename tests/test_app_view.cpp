// `phongsplat view` unattended under xvfb-run: --frames/--screenshot writes the window's image, which shows
// the model and matches the headless `phongsplat render` of the same input and options; no display, bad
// input and usage errors fail the way the other commands do.
#include "render/image_io.h"

#include "test_tmp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;


std::string fandisk() {
  const std::string p = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off";
  if (!fs::exists(p)) ADD_FAILURE() << p << " is missing: run tools/fetch-data.sh";
  return p;
}

std::string tmp(const std::string& name) { return ps::test::scratch("app_view_" + name); }

bool have_xvfb() {
  const bool ok = std::system("command -v xvfb-run >/dev/null 2>&1 && command -v xauth >/dev/null 2>&1") == 0;
  if (!ok) ADD_FAILURE() << "xvfb-run (packages xvfb, xauth) is missing: run tools/setup.sh";
  return ok;
}

using ps::test::CommandResult;
using ps::test::slurp;

/// Runs `prefix phongsplat args`, capturing stdout and stderr in files named after the running test (ctest
/// runs this file's tests in parallel). Under xvfb-run, retries when two servers raced for one display
/// number (`xvfb-run -a` picks it unlocked).
CommandResult run(const std::string& prefix, const std::string& args) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  CommandResult r;
  for (int attempt = 0; attempt < 3; ++attempt) {
    r = ps::test::run_command(prefix + PHONGSPLAT_BINARY + " " + args, "app_view_" + test);
    if (r.err.find("Xvfb failed to start") == std::string::npos) break;
  }
  return r;
}

using Png = ps::render::Image;
using ps::render::psnr;
using ps::render::read_png;

/// Fraction of pixels not (nearly) the white background.
double foreground(const Png& img) {
  std::size_t fg = 0;
  for (std::size_t i = 0; i < img.rgba.size(); i += 4)
    fg += img.rgba[i] < 250 || img.rgba[i + 1] < 250 || img.rgba[i + 2] < 250;
  return double(fg) / (double(img.rgba.size()) / 4.0);
}

/// The text after the first "phongsplat COMMAND: " (the part render and view share).
std::string message(const std::string& err) {
  const auto colon = err.find(": ");
  return colon == std::string::npos ? err : err.substr(colon + 2);
}

/// What follows `key` in `text` up to the next `end` character.
std::string after(const std::string& text, const std::string& key, char end) {
  const auto at = text.find(key);
  if (at == std::string::npos) return "";
  const auto from = at + key.size();
  return text.substr(from, text.find(end, from) - from);
}

TEST(AppView, HelpListsControls) {
  const CommandResult r = run("", "view --help");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* s : {"usage: phongsplat view INPUT", "--screenshot", "--frames", "--size", "orbit", "pan", "zoom",
                        "flat / gouraud / phong", "culling", "reset", "Esc, Q"})
    EXPECT_NE(r.out.find(s), std::string::npos) << "missing '" << s << "' in\n" << r.out;
  EXPECT_NE(run("", "help").out.find("view"), std::string::npos);
}

TEST(AppView, UsageErrorsNeedNoDisplay) {
  EXPECT_EQ(run("", "view").status, 2);
  EXPECT_EQ(run("", "view a.ply b.ply").status, 2);
  EXPECT_EQ(run("", "view a.ply --frames 0").status, 2);
  EXPECT_EQ(run("", "view a.ply --bogus").status, 2);
  EXPECT_EQ(run("", "view a.ply --mode shiny").status, 2);
  EXPECT_EQ(run("", "view a.ply --size 0x5").status, 2);
}

TEST(AppView, NoDisplayIsAClearError) {
  const std::string input = fandisk();
  const CommandResult r = run("env -u DISPLAY -u WAYLAND_DISPLAY ", "view " + input + " --frames 1");
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("xvfb-run"), std::string::npos) << r.err;
}

TEST(AppView, BadInputFailsLikeRender) {
  if (!have_xvfb()) return;
  const std::string missing = tmp("does_not_exist.ply");
  const std::string garbage = tmp("garbage.ply");
  std::ofstream(garbage) << "this is not a ply file\n";
  for (const std::string& input : {missing, garbage}) {
    const CommandResult v = run(ps::test::xvfb_run(), "view " + input + " --frames 1 --quiet");
    const CommandResult r = run("", "render " + input + " -o " + tmp("unused.png") + " --quiet");
    EXPECT_EQ(v.status, 1) << v.err;
    EXPECT_EQ(v.status, r.status);
    EXPECT_EQ(v.err.rfind("phongsplat view: ", 0), 0u) << v.err;
    EXPECT_EQ(message(v.err), message(r.err)) << "view: " << v.err << "render: " << r.err;
  }
}

TEST(AppView, ScreenshotShowsTheModelAsRenderDoes) {
  const std::string input = fandisk();
  if (!fs::exists(input) || !have_xvfb()) return;
  const std::string options = " --samples 20000 --size 320x240 --quiet";
  const std::string shot = tmp("view.png"), reference = tmp("render.png"), stats = tmp("render.json");
  fs::remove(shot);
  const CommandResult v = run(ps::test::xvfb_run(), "view " + input + options + " --frames 3 --no-hud --screenshot " + shot);
  ASSERT_EQ(v.status, 0) << v.out << v.err;
  ASSERT_TRUE(fs::exists(shot));
  const Png img = read_png(shot);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  // fandisk fills about 11% of this frame at the default view 30,20
  const double fg = foreground(img);
  EXPECT_GT(fg, 0.05) << "the model is not visible";
  EXPECT_LT(fg, 0.6) << "the background is not white";

  const CommandResult r = run("", "render " + input + options + " -o " + reference + " --stats " + stats);
  ASSERT_EQ(r.status, 0) << r.err;
  const Png ref = read_png(reference);
  ASSERT_EQ(ref.width, img.width);
  ASSERT_EQ(ref.height, img.height);
  // Same passes, camera and settings. On one driver the images are identical (measured: byte-identical
  // PNGs with llvmpipe behind both GLX and EGL); for comparison, turning the camera 1 degree gives 32 dB,
  // gouraud instead of phong 52 dB, sigma 0.5 instead of 0.4 67 dB. When EGL picks another driver than
  // the X server's GLX (a GPU render node), allow driver-level rounding but still no camera change.
  const std::string view_gl = after(v.out, "OpenGL: ", '\n');
  const std::string render_gl = after(slurp(stats), "\"gl_renderer\":\"", '"');
  const bool same_driver = !view_gl.empty() && view_gl == render_gl;
  const double db = psnr(img, ref);
  std::printf("view vs render: PSNR %.2f dB, foreground %.3f, %s (%s | %s)\n", db, fg,
              same_driver ? "same driver" : "different drivers", view_gl.c_str(), render_gl.c_str());
  EXPECT_GE(db, same_driver ? 70.0 : 40.0);
}

}  // namespace
