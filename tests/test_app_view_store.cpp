// `phongsplat view STORE` under xvfb-run: it streams a store, replays a camera path with
// --screenshot-dir, and with --deterministic every saved frame equals the headless `render STORE` frame of
// the same camera and budgets (byte for byte: same driver, same passes); the HUD is drawn over the
// top-left corner only; the default (non-waiting) runtime converges to the deterministic picture at a
// still camera; and stream options are checked like render's.
#include "render/image_io.h"

#include "stream_fixture.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace ps {
namespace {

namespace fs = std::filesystem;
using render::Image;
using render::read_png;


bool have_xvfb() {
  const bool ok = std::system("command -v xvfb-run >/dev/null 2>&1 && command -v xauth >/dev/null 2>&1") == 0;
  if (!ok) ADD_FAILURE() << "xvfb-run (packages xvfb, xauth) is missing: run tools/setup.sh";
  return ok;
}

/// `phongsplat ARGS`, under xvfb-run when `window`; retries when two X servers raced for a display.
test::CommandResult ps_run(const std::string& args, bool window = false) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  test::CommandResult r;
  for (int attempt = 0; attempt < 3; ++attempt) {
    r = test::run_command((window ? test::xvfb_run() : std::string()) + PHONGSPLAT_BINARY + " " + args, "app_view_store_" + test);
    if (r.err.find("Xvfb failed to start") == std::string::npos) break;
  }
  return r;
}

std::string tmp(const std::string& name) { return test::scratch("app_view_store_" + name); }

/// Pixels (x, y from the top) where the two images differ.
std::vector<std::pair<int, int>> differing(const Image& a, const Image& b) {
  std::vector<std::pair<int, int>> out;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const std::size_t i = (std::size_t(y) * std::size_t(a.width) + std::size_t(x)) * 4;
      if (a.rgba[i] != b.rgba[i] || a.rgba[i + 1] != b.rgba[i + 1] || a.rgba[i + 2] != b.rgba[i + 2])
        out.push_back({x, y});
    }
  return out;
}

const char* kBudgets = " --sse 0.5 --budget-upload 32K --budget-gpu 200K --budget-cache 1M --size 240x180";

TEST(AppViewStore, ReplayedPathEqualsTheDeterministicRender) {
  if (!have_xvfb()) return;
  const std::string store = test::terrain_store();
  const std::string path = test::camera_path_file("app_view_store_flight.json", test::terrain_flight(12));
  const std::string rdir = tmp("render_frames"), vdir = tmp("view_frames"), csv = tmp("render.csv");
  fs::remove_all(rdir);
  fs::remove_all(vdir);
  const test::CommandResult r = ps_run("render " + store + " --camera-path " + path + " --deterministic" + kBudgets +
                                       " --frames " + rdir + " --stats " + csv);
  ASSERT_EQ(r.status, 0) << r.err;
  const test::CommandResult v = ps_run("view " + store + " --camera-path " + path + " --deterministic" + kBudgets +
                                           " --screenshot-dir " + vdir + " --no-hud --quiet",
                                       true);
  ASSERT_EQ(v.status, 0) << v.out << v.err;
  // The path streams: uploads in several frames, and the picture changes as detail arrives.
  const auto rows = test::read_csv(csv);
  int uploading = 0;
  for (const std::string& u : rows.at("upload_bytes")) uploading += std::stoull(u) > 0;
  EXPECT_GE(uploading, 4);
  for (int i = 0; i < 12; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05d.png", i);
    ASSERT_TRUE(fs::exists(vdir + name)) << name;
    const Image a = read_png(rdir + name), b = read_png(vdir + name);
    ASSERT_EQ(a.width, 240);
    ASSERT_EQ(b.width, 240);
    ASSERT_EQ(b.height, 180);
    EXPECT_EQ(differing(a, b).size(), 0u) << name << ": the window's frame is not the headless one";
  }
  EXPECT_FALSE(fs::exists(vdir + "/frame_00012.png")) << "one screenshot per camera of the path";
  EXPECT_GT(differing(read_png(rdir + "/frame_00000.png"), read_png(rdir + "/frame_00011.png")).size(), 1000u);
}

TEST(AppViewStore, HudCoversOnlyTheTopLeftCorner) {
  if (!have_xvfb()) return;
  const std::string store = test::terrain_store();
  const std::string cam = test::camera_file("app_view_store_cam.json", test::terrain_camera(100, 100, 300, 500, 500));
  const std::string with = tmp("hud.png"), without = tmp("no_hud.png");
  const std::string common = "view " + store + " --camera " + cam + " --deterministic --frames 40 --size 480x360 --quiet";
  const test::CommandResult a = ps_run(common + " --screenshot " + with, true);
  ASSERT_EQ(a.status, 0) << a.err;
  const test::CommandResult b = ps_run(common + " --no-hud --screenshot " + without, true);
  ASSERT_EQ(b.status, 0) << b.err;
  const Image hud = read_png(with), plain = read_png(without);
  const auto diff = differing(hud, plain);
  ASSERT_GT(diff.size(), 2000u) << "no HUD drawn";
  int max_x = 0, max_y = 0;
  for (auto [x, y] : diff) max_x = std::max(max_x, x), max_y = std::max(max_y, y);
  EXPECT_LT(max_x, 480 * 3 / 4);
  EXPECT_LT(max_y, 360 / 2);
  // Light text on a dark panel: both are in the HUD's box.
  int dark = 0, light = 0;
  for (int y = 0; y <= max_y; ++y)
    for (int x = 0; x <= max_x; ++x) {
      const std::size_t i = (std::size_t(y) * 480 + std::size_t(x)) * 4;
      dark += hud.rgba[i] < 110 && hud.rgba[i + 1] < 110 && hud.rgba[i + 2] < 110;
      light += hud.rgba[i] == 255 && hud.rgba[i + 1] == 255 && hud.rgba[i + 2] == 255;
    }
  EXPECT_GT(dark, 1000);
  EXPECT_GT(light, 300);
}

TEST(AppViewStore, StreamingViewConvergesToTheDeterministicPicture) {
  if (!have_xvfb()) return;
  const std::string store = test::terrain_store();
  const std::string cam = test::camera_file("app_view_store_cam2.json", test::terrain_camera(200, 150, 250, 520, 480));
  const std::string shot = tmp("live.png"), reference = tmp("reference.png");
  // The default runtime never waits for I/O; 120 frames at a still camera are far more than it needs here.
  const test::CommandResult v =
      ps_run("view " + store + " --camera " + cam + " --size 240x180 --frames 120 --no-hud --quiet --screenshot " + shot,
             true);
  ASSERT_EQ(v.status, 0) << v.err;
  const test::CommandResult r = ps_run("render " + store + " --camera " + cam + " --size 240x180 -o " + reference);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(differing(read_png(shot), read_png(reference)).size(), 0u);
}

TEST(AppViewStore, StreamOptionsAreChecked) {
  const std::string store = test::terrain_store();
  const test::CommandResult tiny = ps_run("view " + store + " --budget-splats 1 --frames 1", true);
  EXPECT_EQ(tiny.status, 2) << tiny.err;
  EXPECT_NE(tiny.err.find("at least"), std::string::npos) << tiny.err;
  EXPECT_EQ(ps_run("view some.ply --sse 2 --frames 1").status, 2);
  EXPECT_EQ(ps_run("view " + store + " --screenshot-dir d --frames 1").status, 2);
  EXPECT_EQ(ps_run("view " + store + " --mode mesh --frames 1").status, 2);
  const test::CommandResult help = ps_run("view --help");
  for (const char* s : {"STORE", "--camera-path", "--screenshot-dir", "--no-hud", "--budget-splats", "W A S D",
                        "double-click", "Tab", "[ / ]", "- / ="})
    EXPECT_NE(help.out.find(s), std::string::npos) << s;
}

}  // namespace
}  // namespace ps
