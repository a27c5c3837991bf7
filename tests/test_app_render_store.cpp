// `phongsplat render STORE` end to end: camera paths under tight budgets (every CSV row within every
// budget), reproducible frames, the speed/accuracy trade on a fixed view, LOD boundaries without holes,
// damaged stores, far-from-origin coordinates, and budgets refused at start.
#include "render/image_io.h"

#include "io/point_source.h"
#include "io/store_reader.h"
#include "stream_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace ps {
namespace {

namespace fs = std::filesystem;

test::CommandResult ps_run(const std::string& args) {
  return test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "app_render_store");
}

using test::camera_file;
using test::camera_path_file;
using test::read_csv;


const char* kBackground = " --background 1,0,1";  // magenta: a pixel is covered when it is not exactly that

bool covered(const render::Image& img, std::size_t p) {
  return !(img.rgba[4 * p] == 255 && img.rgba[4 * p + 1] == 0 && img.rgba[4 * p + 2] == 255);
}

/// Shading and silhouettes apart: RMS colour difference over the pixels both images cover, and the
/// pixels exactly one of them covers as a fraction of those `reference` covers.
struct ImageError {
  double shading = 0.0;
  double silhouette = 0.0;
};
ImageError shading_and_silhouette(const render::Image& reference, const render::Image& img) {
  double sum = 0.0;
  std::size_t both = 0, one = 0, ref = 0;
  for (std::size_t p = 0; p < std::size_t(reference.width) * std::size_t(reference.height); ++p) {
    const bool a = covered(reference, p), b = covered(img, p);
    ref += a;
    one += a != b;
    if (!(a && b)) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(reference.rgba[4 * p + std::size_t(c)]) - double(img.rgba[4 * p + std::size_t(c)]);
      sum += d * d;
    }
    ++both;
  }
  return {both ? std::sqrt(sum / double(3 * both)) : 0.0, ref ? double(one) / double(ref) : 0.0};
}

TEST(RenderStore, CameraPathStaysWithinEveryBudgetInEveryRow) {
  const std::string store = test::terrain_store();
  const std::string path = camera_path_file("flight.json", test::terrain_flight(24));
  const std::string csv = test::scratch_for_test("stats.csv"), frames = test::scratch_for_test("frames");
  const std::uint64_t splats = 5000, gpu = 256 * 1024, upload = 48 * 1024, cache = 160 * 1024;
  const auto r = ps_run("render " + store + " --camera-path " + path + " --frames " + frames + " --stats " + csv +
                        " --size 160x120 --sse 0.5 --deterministic --budget-splats " + std::to_string(splats) +
                        " --budget-gpu " + std::to_string(gpu) + " --budget-upload " + std::to_string(upload) +
                        " --budget-cache " + std::to_string(cache));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.at("frame").size(), 24u);
  std::uint64_t max_splats = 0, max_up = 0;
  for (std::size_t i = 0; i < 24; ++i) {
    const std::uint64_t s = std::stoull(rows.at("splats_drawn")[i]), u = std::stoull(rows.at("upload_bytes")[i]);
    EXPECT_LE(s, splats) << "frame " << i;
    EXPECT_LE(std::stoull(rows.at("gpu_bytes")[i]), gpu) << "frame " << i;
    EXPECT_LE(u, upload) << "frame " << i;
    EXPECT_LE(std::stoull(rows.at("cache_bytes")[i]), cache) << "frame " << i;
    max_splats = std::max(max_splats, s), max_up = std::max(max_up, u);
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05zu.png", i);
    EXPECT_TRUE(fs::exists(frames + name)) << name;
  }
  EXPECT_GT(max_splats, splats / 2);  // the budgets bind
  EXPECT_EQ(max_up, upload);
}

TEST(RenderStore, DeterministicFramesAndStatsAreIdenticalAcrossRunsAndThreads) {
  const std::string store = test::terrain_store();
  const std::string path = camera_path_file("flight.json", test::terrain_flight(12));
  auto run = [&](int k, int threads) {
    const std::string dir = test::scratch_for_test("run" + std::to_string(k));
    const auto r = ps_run("render " + store + " --camera-path " + path + " --frames " + dir + " --stats " + dir +
                          ".csv --size 160x120 --sse 0.5 --deterministic --budget-upload 32K --budget-gpu 200K"
                          " --budget-cache 128K --threads " +
                          std::to_string(threads));
    EXPECT_EQ(r.status, 0) << r.err;
    std::string all;
    for (int i = 0; i < 12; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05d.png", i);
      all += test::slurp(dir + name);
    }
    auto rows = read_csv(dir + ".csv");
    for (const char* timing : {"ms_select", "ms_load_wait", "ms_upload", "ms_draw"}) rows.erase(timing);
    std::string stats;
    for (const auto& [name, values] : rows)
      for (const std::string& v : values) stats += name + "=" + v + ";";
    return std::make_pair(all, stats);
  };
  const auto first = run(0, 2);
  ASSERT_GT(first.first.size(), 12u * 100);
  EXPECT_EQ(run(1, 2), first);
  EXPECT_EQ(run(2, 2), first);
  EXPECT_EQ(run(3, 1), first);
  EXPECT_EQ(run(4, 4), first);
}

TEST(RenderStore, ErrorFallsAsTheSplatBudgetAndSseLoosen) {
  // Shading (on the pixels both renders cover) must not get worse as either budget loosens; silhouettes
  // are judged apart, as whole-image error is dominated by them: at coarse cuts a far hill's outline is
  // drawn by a few large splats that overhang it or fall short, so its mismatch is not monotone in the
  // cut (sse 16 -> 8 on this terrain: 350 -> 980 splats, outline mismatch up), and only has to vanish
  // as the cut approaches the unlimited one.
  const std::string store = test::terrain_store();
  const std::string cam = camera_file("view.json", test::terrain_camera(100, 150, 140, 550, 600));
  const std::string common = " --camera " + cam + " --size 256x192" + kBackground;
  const std::string ref = test::scratch_for_test("unlimited.png");
  ASSERT_EQ(ps_run("render " + store + " -o " + ref + common + " --sse 0.05").status, 0);
  const render::Image reference = render::read_png(ref);
  auto measure = [&](const std::string& opts, std::uint64_t* splats) {
    const std::string png = test::scratch_for_test("trade.png"), stats = test::scratch_for_test("trade.json");
    const auto r = ps_run("render " + store + " -o " + png + " --stats " + stats + common + opts);
    EXPECT_EQ(r.status, 0) << r.err;
    const std::string json = test::slurp(stats);
    const std::size_t at = json.find("\"splats_drawn\":");
    *splats = std::stoull(json.substr(at + 15));
    return shading_and_silhouette(reference, render::read_png(png));
  };
  std::cout << "budget-splats: splats drawn, shading RMS and silhouette mismatch against the unlimited render\n";
  ImageError previous{1e9, 1e9}, coarsest;
  std::uint64_t previous_splats = 0;
  for (const char* budget : {"500", "1500", "4000", "10000", "1M"}) {
    std::uint64_t splats = 0;
    const ImageError e = measure(std::string(" --sse 0.05 --budget-splats ") + budget, &splats);
    std::cout << "  " << budget << ": " << splats << " splats, shading " << e.shading << ", silhouette "
              << e.silhouette << "\n";
    if (previous_splats == 0) coarsest = e;
    EXPECT_LE(e.shading, previous.shading + 0.05) << "budget " << budget;
    EXPECT_GE(splats, previous_splats) << "budget " << budget;
    previous = e, previous_splats = splats;
  }
  EXPECT_LT(previous.shading, 0.5);  // the loosest budget is the unlimited render
  EXPECT_LT(previous.silhouette, 1e-3);
  EXPECT_GT(coarsest.shading, 4.0 * previous.shading + 1.0);  // the budget did cost something
  std::cout << "sse: splats drawn, shading RMS, silhouette mismatch\n";
  previous = {1e9, 1e9};
  previous_splats = 0;
  for (const char* sse : {"16", "8", "4", "2", "1", "0.5"}) {
    std::uint64_t splats = 0;
    const ImageError e = measure(std::string(" --sse ") + sse, &splats);
    std::cout << "  " << sse << ": " << splats << " splats, shading " << e.shading << ", silhouette " << e.silhouette
              << "\n";
    if (previous_splats == 0) coarsest = e;
    EXPECT_LE(e.shading, previous.shading + 0.05) << "sse " << sse;
    EXPECT_GE(splats, previous_splats) << "sse " << sse;
    previous = e, previous_splats = splats;
  }
  EXPECT_LT(previous.shading, coarsest.shading * 0.5);
  EXPECT_LT(previous.silhouette, coarsest.silhouette * 0.5);
}

TEST(RenderStore, MixedLevelCutHasNoHolesAgainstTheFinestLevel) {
  const std::string store = test::terrain_store();
  // Close to one corner, looking across: near nodes refined to the leaves, far ones coarse.
  const std::string cam = camera_file("view.json", test::terrain_camera(60, 60, 60, 600, 600));
  const std::string common = " --camera " + cam + " --size 256x192" + kBackground;
  const std::string finest_ply = test::scratch_for_test("finest.ply"), finest = test::scratch_for_test("finest.png");
  ASSERT_EQ(ps_run("export " + store + " --level finest -o " + finest_ply).status, 0);
  ASSERT_EQ(ps_run("render " + finest_ply + " -o " + finest + common).status, 0);
  const std::string mixed = test::scratch_for_test("mixed.png"), stats = test::scratch_for_test("mixed.json");
  ASSERT_EQ(ps_run("render " + store + " -o " + mixed + " --stats " + stats + common + " --sse 2").status, 0);
  const render::Image a = render::read_png(finest), b = render::read_png(mixed);
  // Holes: pixels the finest level covers and the mixed cut does not, away from the silhouette (a pixel
  // whose 5x5 neighbourhood is all covered in the finest render).
  std::size_t inside = 0, holes = 0;
  for (int y = 2; y < a.height - 2; ++y)
    for (int x = 2; x < a.width - 2; ++x) {
      bool all = true;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) all &= covered(a, std::size_t((y + dy) * a.width + x + dx));
      if (!all) continue;
      ++inside;
      holes += !covered(b, std::size_t(y * a.width + x));
    }
  std::cout << "mixed cut: " << holes << " holes in " << inside << " interior pixels of the finest render; "
            << test::slurp(stats);
  EXPECT_GT(inside, std::size_t(a.width * a.height / 4));
  EXPECT_LE(holes, inside / 2000);
  // It is a mixed cut: fewer splats than the finest level, more than the root.
  const std::string json = test::slurp(stats);
  const std::uint64_t drawn = std::stoull(json.substr(json.find("\"splats_drawn\":") + 15));
  const Store st(store);
  std::uint64_t finest_splats = 0;
  for (const NodeRecord& n : st.nodes()) finest_splats += n.is_leaf() ? n.splat_count : 0;
  EXPECT_LT(drawn, finest_splats * 3 / 4);
  EXPECT_GT(drawn, st.nodes()[0].splat_count);
}

TEST(RenderStore, DamagedStoreRendersWithAWarningAndExitZero) {
  const std::string damaged = test::scratch_for_test("damaged.store");
  fs::remove_all(damaged);
  fs::copy(test::terrain_store(), damaged, fs::copy_options::recursive);
  const Store before(damaged);
  const NodeRecord* victim = nullptr;
  for (const NodeRecord& n : before.nodes())
    if (n.is_leaf() && n.splat_count > 0 && n.file > 0) victim = &n;
  ASSERT_NE(victim, nullptr);
  {
    const std::string file = damaged + "/chunks/" + std::to_string(victim->file - 1) + ".bin";
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(victim->offset + 3));
    char c = 0;
    f.get(c);
    f.seekp(std::streamoff(victim->offset + 3));
    f.put(char(c ^ 1));
  }
  std::uint32_t other = 0;
  for (const NodeRecord& n : before.nodes())
    if (n.file > 0 && n.file != victim->file) other = n.file;
  fs::remove(damaged + "/chunks/" + std::to_string(other - 1) + ".bin");
  const std::string csv = test::scratch_for_test("damaged.csv");
  const std::string path = camera_path_file(
      "top.json", {test::terrain_camera(500, 499, 1400, 500, 500), test::terrain_camera(500, 499, 1400, 500, 500)});
  const auto r = ps_run("render " + damaged + " --camera-path " + path + " --stats " + csv + " -o " +
                        test::scratch_for_test("damaged.png") +
                        " --size 160x120 --sse 0.01 --deterministic"
                        " --budget-gpu 1M");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(victim->key.name()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("CRC"), std::string::npos) << r.err;
  const auto rows = read_csv(csv);
  ASSERT_FALSE(rows.at("nodes_skipped").empty());
  EXPECT_GT(std::stoul(rows.at("nodes_skipped").back()), 0u);
  EXPECT_GT(std::stoul(rows.at("nodes_failed").back()), 1u);
  EXPECT_EQ(rows.at("complete").back(), "1");
}

TEST(RenderStore, BudgetsBelowTheMinimumAreRefusedAtStart) {
  const std::string store = test::terrain_store();
  const Store st(store);
  const auto r = ps_run("render " + store + " -o " + test::scratch_for_test("x.png") + " --budget-splats 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(std::to_string(st.nodes()[0].splat_count)), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(test::scratch_for_test("x.png")));
  const auto bad = ps_run("render " + store + " -o " + test::scratch_for_test("y.png") + " --budget-gpu 12Q");
  EXPECT_EQ(bad.status, 2) << bad.err;
}

TEST(RenderStore, FarFromOriginLidarRendersLikeTheSamePointsAtTheOrigin) {
  const std::string b9 = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/points_3/b9_training.ply";
  ASSERT_TRUE(fs::exists(b9)) << b9 << " is missing: run tools/fetch-data.sh";
  // The same points moved by a whole number of metres (exact in double) to near the origin.
  PointSet pts;
  {
    auto src = open_point_source(b9);
    PointSet batch;
    while (src->read(batch, 1 << 16) > 0) pts.append(batch);
  }
  ASSERT_GT(pts.size(), 10000u);
  const glm::dvec3 shift = glm::floor(bounds_of(pts.positions).min);
  ASSERT_GT(std::abs(shift.x), 1e5);  // really far from the origin
  const std::string moved = test::scratch_for_test("b9_moved.xyz"), far = test::scratch_for_test("b9_far.xyz");
  test::write_xyz(moved, pts, shift);
  test::write_xyz(far, pts);
  const std::string s_far = test::scratch_for_test("far.store"), s_moved = test::scratch_for_test("moved.store");
  ASSERT_EQ(ps_run("build " + far + " -o " + s_far + " --memory 16M --force --quiet").status, 0);
  ASSERT_EQ(ps_run("build " + moved + " -o " + s_moved + " --memory 16M --force --quiet").status, 0);
  // The builder works in the root cube's own frame, whose origin moves with whole-unit shifts exactly
  // (cube_around): both builds write the same hierarchy and payload bytes, and cube origins `shift` apart.
  {
    const Store f(s_far), m(s_moved);
    EXPECT_EQ(f.cube().origin - shift, m.cube().origin);
    EXPECT_EQ(f.cube().size, m.cube().size);
    for (const auto& entry : fs::recursive_directory_iterator(s_far)) {
      if (!entry.is_regular_file()) continue;
      const std::string rel = fs::relative(entry.path(), s_far).string();
      if (rel == "meta.json" || rel == "occupancy.vdb") continue;  // they carry the origin
      EXPECT_TRUE(test::slurp(entry.path().string()) == test::slurp(s_moved + "/" + rel)) << rel << " differs";
    }
  }
  // The far store translated exactly: its meta.json cube origin moved by `shift` (an exact subtraction of
  // doubles), every node and splat relative to it unchanged. This isolates the runtime's precision.
  const std::string s_shifted = test::scratch_for_test("shifted.store");
  fs::remove_all(s_shifted);
  fs::copy(s_far, s_shifted, fs::copy_options::recursive);
  {
    std::string meta = test::slurp(s_shifted + "/meta.json");
    const std::size_t cube = meta.find("\"cube\""), origin = meta.find("\"origin\"", cube);
    const std::size_t open = meta.find('[', origin), close = meta.find(']', open);
    ASSERT_NE(close, std::string::npos);
    const Store far_store(s_far);
    const glm::dvec3 o = far_store.cube().origin - shift;
    char text[128];
    std::snprintf(text, sizeof text, "[%.17g,%.17g,%.17g]", o.x, o.y, o.z);
    meta.replace(open, close + 1 - open, text);
    std::ofstream(s_shifted + "/meta.json", std::ios::binary | std::ios::trunc) << meta;
  }
  const Bounds b = bounds_of(pts.positions);
  render::Camera c;
  c.target = b.center();
  c.eye = c.target + glm::dvec3(0.4, -0.9, 0.7) * glm::length(b.extent());
  c.up = {0, 0, 1};
  c.fov_y_deg = 40;
  render::Camera c0 = c;
  c0.eye -= shift, c0.target -= shift;
  const std::string opts = " --size 320x240 --sse 0.5";
  auto render_png = [&](const std::string& store, const render::Camera& cam, const std::string& name) {
    const std::string png = test::scratch_for_test(name + ".png");
    EXPECT_EQ(ps_run("render " + store + " -o " + png + " --camera " + camera_file(name + ".json", cam) + opts).status,
              0);
    return render::read_png(png);
  };
  const render::Image a = render_png(s_far, c, "far"), t = render_png(s_shifted, c0, "shifted"),
                      m = render_png(s_moved, c0, "moved");
  auto psnr = [](const render::Image& x, const render::Image& y) {
    double sum = 0.0;
    for (std::size_t i = 0; i < x.rgba.size(); i += 4)
      for (std::size_t k = 0; k < 3; ++k) {
        const double d = double(x.rgba[i + k]) - double(y.rgba[i + k]);
        sum += d * d;
      }
    const double mse = sum / double(3 * x.rgba.size() / 4);
    return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
  };
  std::size_t fg = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) fg += a.rgba[i] != 255 || a.rgba[i + 1] != 255;
  const double exact = psnr(a, t), rebuilt = psnr(a, m);
  std::cout << "b9_training at x = " << shift.x << " m, " << fg << " foreground pixels: PSNR " << exact
            << " dB against the same store moved to the origin, " << rebuilt
            << " dB against a store rebuilt from the moved points\n";
  EXPECT_GT(fg, 320u * 240u / 10);
  EXPECT_GE(exact, 50.0);
  EXPECT_GE(rebuilt, 50.0);
}

}  // namespace
}  // namespace ps
