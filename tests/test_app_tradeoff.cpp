// `phongsplat tradeoff` (issue 11): the metrics on synthetic views with known answers, the equal-quality
// interpolation by hand, and a small sweep end to end (CSV complete, error falls as splats rise within a
// mode, Phong beats Gouraud at equal splats).
#include "app/shading_metrics.h"
#include "app/tradeoff.h"
#include "stream_fixture.h"
#include "test_tmp.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

namespace ps {
namespace {

namespace fs = std::filesystem;

// A w x h view covered inside [x0, x1) x [y0, y1) with colour c and normal (0, 0, 1).
app::RenderedView box_view(int w, int h, int x0, int x1, int y0, int y1, std::uint8_t c) {
  app::RenderedView v;
  v.width = w, v.height = h;
  v.color.width = w, v.color.height = h;
  v.color.rgba.assign(std::size_t(w) * std::size_t(h) * 4, 255);
  v.surface.assign(std::size_t(w) * std::size_t(h) * 4, 0.0f);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      v.color.rgba[4 * i] = v.color.rgba[4 * i + 1] = v.color.rgba[4 * i + 2] = c;
      v.surface[4 * i + 2] = 1.0f;
      v.surface[4 * i + 3] = 5.0f;
    }
  return v;
}

TEST(ShadingMetrics, IdenticalViewsHaveNoError) {
  const app::RenderedView a = box_view(64, 48, 10, 50, 8, 40, 120);
  const app::ShadingErrors e = app::compare_views(a, a, 2);
  EXPECT_EQ(e.reference_pixels, 40u * 32u);
  EXPECT_EQ(e.compared, 36u * 28u);  // two pixels eroded from each side
  EXPECT_TRUE(std::isinf(e.psnr_db));
  EXPECT_DOUBLE_EQ(e.ssim, 1.0);
  EXPECT_EQ(e.median_normal_deg, 0.0);
  EXPECT_EQ(e.silhouette_pixels, 0u);
}

TEST(ShadingMetrics, SilhouettesAndShadingAreSeparate) {
  // The test view is shifted by 3 pixels and 10 levels brighter: the silhouette error counts the two
  // strips covered by one only (2 x 3 x 32 pixels); the shading error sees 10 levels everywhere inside.
  const app::RenderedView ref = box_view(64, 48, 10, 50, 8, 40, 120), test = box_view(64, 48, 13, 53, 8, 40, 130);
  const app::ShadingErrors e = app::compare_views(ref, test, 2);
  EXPECT_EQ(e.silhouette_pixels, 2u * 3u * 32u);
  EXPECT_NEAR(e.silhouette_fraction, 192.0 / 1280.0, 1e-12);
  EXPECT_EQ(e.compared, 33u * 28u);  // the common 37 x 32 box, eroded by 2
  EXPECT_NEAR(e.psnr_db, 10.0 * std::log10(255.0 * 255.0 / 100.0), 1e-9);
  EXPECT_EQ(e.median_normal_deg, 0.0);
  // Tilting the test normals by 30 degrees shows in the angle, not in the silhouette.
  app::RenderedView tilted = ref;
  for (std::size_t i = 0; i < tilted.surface.size(); i += 4)
    if (tilted.surface[i + 3] > 0.0f) tilted.surface[i] = 0.5f, tilted.surface[i + 2] = float(std::sqrt(0.75));
  const app::ShadingErrors t = app::compare_views(ref, tilted, 2);
  EXPECT_NEAR(t.median_normal_deg, 30.0, 1e-4);
  EXPECT_NEAR(t.rms_normal_deg, 30.0, 1e-4);
  EXPECT_EQ(t.silhouette_pixels, 0u);
}

TEST(Tradeoff, SplatsToReachInterpolatesInLogSplats) {
  // PSNR 30 dB at 100 splats, 40 dB at 10,000: 35 dB lies halfway in log splats, at 1,000.
  const std::vector<std::pair<double, double>> curve = {{10000.0, 40.0}, {100.0, 30.0}};
  const auto r = app::splats_to_reach(curve, 35.0, true);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->splats, 1000.0, 1e-9);
  EXPECT_FALSE(r->at_coarsest);
  EXPECT_FALSE(app::splats_to_reach(curve, 41.0, true));
  const auto low = app::splats_to_reach(curve, 25.0, true);
  ASSERT_TRUE(low);
  EXPECT_TRUE(low->at_coarsest);
  EXPECT_EQ(low->splats, 100.0);
  // Angles: lower is better. 4 degrees at 100 splats, 1 at 10,000: 2.5 degrees at 1,000.
  const auto a = app::splats_to_reach({{100.0, 4.0}, {10000.0, 1.0}}, 2.5, false);
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->splats, 1000.0, 1e-9);
}

TEST(Tradeoff, SmallSweepOfASphereMesh) {
  const std::string mesh = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/sphere966.off";
  ASSERT_TRUE(fs::exists(mesh)) << mesh << " is missing: run tools/fetch-data.sh";
  const std::string dir = test::scratch_for_test("report");
  fs::remove_all(dir);
  const auto r = test::run_command(std::string(PHONGSPLAT_BINARY) + " tradeoff " + mesh + " -o " + dir +
                                       " --samples 30000 --views 2 --size 160x160 --epsilons 0.004,0.016 --repeat 1 "
                                       "--quiet",
                                   "tradeoff");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("gouraud/phong"), std::string::npos) << r.out;
  for (const char* f : {"results.csv", "report.md", "contact_sheet.png", "error_sheet.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  // results.csv: 3 modes x 2 epsilons x 2 views, then 6 rows over all views; every value present.
  std::ifstream csv(dir + "/results.csv");
  std::string line;
  std::getline(csv, line);
  const std::size_t columns = std::size_t(std::count(line.begin(), line.end(), ',')) + 1;
  std::map<std::string, std::map<double, double>> psnr;  // mode -> splats -> PSNR over all views
  std::size_t per_view = 0, all = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    if (line.back() == ',') cells.push_back("");
    ASSERT_EQ(cells.size(), columns) << line;
    if (cells[6] == "all") {
      ++all;
      psnr[cells[0]][std::stod(cells[3])] = std::stod(cells[8]);
      continue;
    }
    ++per_view;
    for (const std::string& c : cells) EXPECT_FALSE(c.empty() || c == "nan") << line;
    EXPECT_GT(std::stoul(cells[7]), 1000u) << "compared pixels: " << line;
  }
  EXPECT_EQ(per_view, 12u);
  EXPECT_EQ(all, 6u);
  ASSERT_EQ(psnr.size(), 3u);
  for (const auto& [mode, curve] : psnr) {
    ASSERT_EQ(curve.size(), 2u) << mode;
    EXPECT_GT(curve.rbegin()->second, curve.begin()->second) << mode << ": error must fall as splats rise";
  }
  for (const auto& [splats, value] : psnr["phong"]) {
    EXPECT_GT(value, psnr["gouraud"].at(splats)) << "phong beats gouraud at " << splats << " splats";
    EXPECT_GT(psnr["gouraud"].at(splats), psnr["flat"].at(splats)) << "gouraud beats flat at " << splats << " splats";
  }
}

TEST(Tradeoff, StoreSweepOfSseAndBudget) {
  // A terrain store: every mode at two --sse and two budgets; the error falls as --sse tightens, a
  // budget below the cut draws fewer splats, and --sse needs a store.
  const std::string store = test::procedural_store(ProceduralSurface::terrain, 5, 60000, "tradeoff_terrain");
  const std::string dir = test::scratch_for_test("store_report");
  fs::remove_all(dir);
  const auto r = test::run_command(std::string(PHONGSPLAT_BINARY) + " tradeoff " + store + " -o " + dir +
                                       " --views 1 --size 160x160 --up z --view 30,40 --sse 8,1 --budgets 2k,none "
                                       "--repeat 1 --quiet",
                                   "tradeoff_store");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto csv = test::read_csv(dir + "/results.csv");
  ASSERT_EQ(csv.at("mode").size(), 3u * 4u * 2u);  // 3 modes x 4 settings, one view, then the same over all
  std::map<std::string, double> psnr;  // "mode sse budget" -> PSNR
  std::map<std::string, double> splats;
  for (std::size_t i = 0; i < csv.at("mode").size(); ++i) {
    if (csv.at("view")[i] != "all") continue;
    const std::string key = csv.at("mode")[i] + " " + csv.at("sse_px")[i] + " " + csv.at("budget_splats")[i];
    psnr[key] = std::stod(csv.at("psnr_db")[i]);
    splats[key] = std::stod(csv.at("splats")[i]);
  }
  ASSERT_EQ(psnr.size(), 12u);
  for (const char* mode : {"flat", "gouraud", "phong"}) {
    const std::string m = mode;
    EXPECT_GT(psnr.at(m + " 1 0"), psnr.at(m + " 8 0")) << m;
    EXPECT_GT(splats.at(m + " 1 0"), splats.at(m + " 8 0")) << m;
    EXPECT_LE(splats.at(m + " 1 2000"), 2000.0) << m;
  }
  EXPECT_EQ(test::run_command(std::string(PHONGSPLAT_BINARY) + " tradeoff " +
                                  std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/sphere966.off -o " + dir +
                                  "2 --sse 1",
                              "tradeoff_sse")
                .status,
            2);
}

// A UV sphere of radius r about c as an OFF mesh (rings x segments quads, split into triangles).
void write_sphere_off(const std::string& path, double r, const glm::dvec3& c) {
  constexpr int rings = 24, segments = 48;
  std::ofstream off(path);
  off.precision(17);
  off << "OFF\n" << (rings - 1) * segments + 2 << " " << 2 * segments * (rings - 1) << " 0\n";
  off << c.x << " " << c.y << " " << c.z + r << "\n";
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double t = M_PI * i / rings, p = 2.0 * M_PI * j / segments;
      off << c.x + r * std::sin(t) * std::cos(p) << " " << c.y + r * std::sin(t) * std::sin(p) << " "
          << c.z + r * std::cos(t) << "\n";
    }
  off << c.x << " " << c.y << " " << c.z - r << "\n";
  auto at = [](int ring, int seg) { return 1 + (ring - 1) * segments + (seg % segments); };
  const int south = (rings - 1) * segments + 1;
  for (int j = 0; j < segments; ++j) off << "3 0 " << at(1, j) << " " << at(1, j + 1) << "\n";
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j)
      off << "3 " << at(i, j) << " " << at(i + 1, j) << " " << at(i + 1, j + 1) << "\n3 " << at(i, j) << " "
          << at(i + 1, j + 1) << " " << at(i, j + 1) << "\n";
  for (int j = 0; j < segments; ++j) off << "3 " << south << " " << at(rings - 1, j + 1) << " " << at(rings - 1, j) << "\n";
}

TEST(Tradeoff, StoreAgainstTheMeshItWasBuiltFrom) {
  // A store built from a sphere mesh, measured against that mesh (ground truth), against the same sphere
  // shrunk to 0.8 of its radius (the silhouettes then differ by the annulus, 1 - 0.8^2 of the store's
  // disc: 0.36 / 0.64 = 0.56 of the reference's pixels in a parallel projection, a few percent more in
  // perspective; the store's own reference would show none), and against one far away.
  const std::string dir = test::scratch_for_test("store_mesh");
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_sphere_off(dir + "/sphere.off", 1.0, glm::dvec3(3.0, -2.0, 5.0));
  write_sphere_off(dir + "/smaller.off", 0.8, glm::dvec3(3.0, -2.0, 5.0));
  write_sphere_off(dir + "/elsewhere.off", 1.0, glm::dvec3(30.0, -2.0, 5.0));
  const std::string bin = std::string(PHONGSPLAT_BINARY);
  const std::string store = dir + "/sphere.store";
  const auto b = test::run_command(bin + " build " + dir + "/sphere.off --samples 40000 -o " + store + " --quiet", "build");
  ASSERT_EQ(b.status, 0) << b.err;
  auto sweep = [&](const std::string& reference, const std::string& extra, const std::string& tag) {
    return test::run_command(bin + " tradeoff " + store + " -o " + dir + "/" + tag + " --reference-input " + reference +
                                 " --views 2 --size 160x160 --sse 1 --modes phong --repeat 1 --quiet " + extra,
                             tag);
  };
  auto overall = [&](const std::string& tag) {
    const auto csv = test::read_csv(dir + "/" + tag + "/results.csv");
    std::map<std::string, double> row;
    for (std::size_t i = 0; i < csv.at("mode").size(); ++i)
      if (csv.at("view")[i] == "all")
        for (const char* k : {"psnr_db", "silhouette_fraction", "median_normal_deg"}) row[k] = std::stod(csv.at(k)[i]);
    return row;
  };
  auto report = [&](const std::string& tag) {
    std::ifstream in(dir + "/" + tag + "/report.md");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const auto same = sweep(dir + "/sphere.off", "", "same");
  ASSERT_EQ(same.status, 0) << same.err;
  EXPECT_NE(report("same").find("reference: mesh " + dir + "/sphere.off"), std::string::npos);
  const auto s = overall("same");
  EXPECT_TRUE(std::isfinite(s.at("psnr_db"))) << "a store is not its mesh: the error is not zero";
  EXPECT_GT(s.at("psnr_db"), 25.0);
  EXPECT_LT(s.at("silhouette_fraction"), 0.05);
  EXPECT_LT(s.at("median_normal_deg"), 3.0);

  const auto smaller = sweep(dir + "/smaller.off", "", "smaller");
  ASSERT_EQ(smaller.status, 0) << smaller.err;
  EXPECT_NEAR(overall("smaller").at("silhouette_fraction"), 1.0 / 0.64 - 1.0, 0.08)
      << "pixels of the store outside the smaller sphere, over the smaller sphere's pixels";

  const auto fit = sweep(dir + "/sphere.off", "--reference finest --samples 40000", "finest");
  ASSERT_EQ(fit.status, 0) << fit.err;
  EXPECT_NE(report("finest").find("reference: finest fit of " + dir + "/sphere.off"), std::string::npos);
  EXPECT_LT(overall("finest").at("silhouette_fraction"), 0.05);

  const auto far = sweep(dir + "/elsewhere.off", "", "elsewhere");
  EXPECT_EQ(far.status, 1);
  EXPECT_NE(far.err.find("elsewhere.off: a reference of the store's data"), std::string::npos) << far.err;

  // Options that do not apply to a store, or to a store with a reference from outside it.
  EXPECT_EQ(sweep(dir + "/sphere.off", "--reference-sse 0.5", "bad1").status, 2);
  const std::string plain = bin + " tradeoff " + store + " -o " + dir + "/bad --quiet ";
  EXPECT_EQ(test::run_command(plain + "--epsilons 0.01", "bad2").status, 2);
  EXPECT_EQ(test::run_command(plain + "--reference finest", "bad3").status, 2);
}

TEST(Tradeoff, BadOptionsAreUsageErrors) {
  const std::string mesh = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/sphere966.off";
  const std::string bin = std::string(PHONGSPLAT_BINARY) + " tradeoff " + mesh + " -o " + test::scratch_for_test("x");
  EXPECT_EQ(test::run_command(bin + " --modes flat,shiny", "bad1").status, 2);
  EXPECT_EQ(test::run_command(bin + " --epsilons 0.01,2", "bad2").status, 2);
  EXPECT_EQ(test::run_command(bin + " --reference nothing", "bad3").status, 2);
  EXPECT_EQ(test::run_command(std::string(PHONGSPLAT_BINARY) + " tradeoff " + mesh, "bad4").status, 2);
}

}  // namespace
}  // namespace ps
