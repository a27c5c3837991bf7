// `phongsplat render` end to end on fandisk from libcgal-demo: every mode writes a PNG (kept in
// <build>/artifacts for CI), Phong splats come closest to the mesh ground truth, options and errors.
#include "io/splat_ply.h"
#include "render/image_io.h"

#include "test_tmp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace ps {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args, std::string* err = nullptr) {
  const test::CommandResult r = test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "app_render");
  if (err) *err = r.err;
  return r.status;
}

std::size_t foreground(const render::Image& img) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < img.rgba.size(); i += 4) n += img.rgba[i] != 255 || img.rgba[i + 1] != 255;
  return n;
}

TEST(RenderCommand, FandiskInEveryModeWritesPngsAndPhongIsClosestToTheMesh) {
  const std::string mesh = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off";
  ASSERT_TRUE(fs::exists(mesh)) << mesh << " is missing: run tools/fetch-data.sh";
  const std::string dir = PHONGSPLAT_ARTIFACTS;
  fs::create_directories(dir);
  const std::string splats = dir + "/fandisk_splats.ply";
  ASSERT_EQ(run("fit " + mesh + " -o " + splats + " --quiet"), 0);
  const std::string view = " --size 480x360 --view 60,30";
  ASSERT_EQ(run("render " + mesh + " --mode mesh -o " + dir + "/fandisk_mesh.png" + view), 0);
  const render::Image reference = render::read_png(dir + "/fandisk_mesh.png");
  double psnr[3];
  const char* modes[3] = {"flat", "gouraud", "phong"};
  for (int m = 0; m < 3; ++m) {
    const std::string png = dir + "/fandisk_" + modes[m] + ".png";
    const std::string stats = dir + "/fandisk_" + modes[m] + "_stats.json";
    ASSERT_EQ(run("render " + splats + " --mode " + modes[m] + " -o " + png + view + " --stats " + stats), 0);
    const render::Image img = render::read_png(png);
    ASSERT_EQ(img.width, 480);
    ASSERT_EQ(img.height, 360);
    EXPECT_GT(foreground(img), 0.9 * double(foreground(reference)));
    psnr[m] = render::psnr(img, reference);
    std::cout << modes[m] << ": PSNR against the mesh " << psnr[m] << " dB\n";
    EXPECT_TRUE(fs::exists(stats));
  }
  EXPECT_GT(psnr[2], psnr[0]);
  EXPECT_GT(psnr[2], 30.0);
}

// A splat file is framed by the samples' box it records (fit and export write it), else by its ellipses'
// extents: one splat used to be framed as a point (its centre), from 1e-12 units away.
TEST(RenderCommand, ASplatFileIsFramedByItsSamplesOrItsEllipses) {
  const std::string dir = test::scratch_for_test("framing");
  fs::create_directories(dir);
  std::vector<Splat> one(1);
  one[0].center = {5, -2, 1};
  one[0].axis_u = {2.0f, 0, 0};
  one[0].axis_v = {0, 0, 2.0f};  // a disc of radius 2 in the plane y = -2, facing +y
  one[0].normal = {0, 1, 0};
  const std::string bare = dir + "/one.ply", boxed = dir + "/one_boxed.ply";
  write_splat_ply(bare, one);
  Bounds samples;  // samples over a quarter of the disc's width: framed by them, the disc overfills
  samples.extend({4.5, -2, 0.5});
  samples.extend({5.5, -2, 1.5});
  write_splat_ply(boxed, one, &samples);
  const std::string view = " --size 200x200 --view 0,60";
  ASSERT_EQ(run("render " + bare + " -o " + dir + "/bare.png" + view), 0);
  ASSERT_EQ(run("render " + boxed + " -o " + dir + "/boxed.png" + view), 0);
  const double all = 200.0 * 200.0;
  const double bare_share = double(foreground(render::read_png(dir + "/bare.png"))) / all;
  const double boxed_share = double(foreground(render::read_png(dir + "/boxed.png"))) / all;
  std::cout << "one splat: " << bare_share << " of the picture by its extent, " << boxed_share
            << " by a quarter-width sample box\n";
  // Its box's bounding sphere just fills the picture; the disc seen from 60 degrees above its plane is an
  // ellipse of axes 2 and 2 sin 60 inside a circle of radius 2 sqrt 2: about pi 2 1.73 / (pi 8) of the
  // sphere's disc, which itself covers pi / 4 of the square picture.
  EXPECT_GT(bare_share, 0.15);
  EXPECT_LT(bare_share, 0.5);
  EXPECT_GT(boxed_share, 0.9);
}

TEST(RenderCommand, DepthNormalsAndCameraFile) {
  const std::string mesh = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/fandisk.off";
  const std::string tmp = std::filesystem::path(test::scratch("x")).parent_path().string();
  {
    std::ofstream cam(tmp + "/camera.json");
    cam << R"({"eye": [2.5, 1.5, 2.0], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 35})";
  }
  ASSERT_EQ(run("render " + mesh + " --samples 20000 --quiet --size 200x150 --camera " + tmp + "/camera.json -o " + tmp +
                "/cam.png --depth " + tmp + "/cam.pfm --normals " + tmp + "/cam_normals.png"),
            0);
  EXPECT_EQ(render::read_png(tmp + "/cam_normals.png").width, 200);
  EXPECT_EQ(fs::file_size(tmp + "/cam.pfm"), std::string("Pf\n200 150\n-1.0\n").size() + 200 * 150 * 4);
  std::string err;
  EXPECT_EQ(run("render " + mesh + " -o " + tmp + "/x.png --mode bogus", &err), 2);
  EXPECT_NE(err.find("bogus"), std::string::npos);
  EXPECT_EQ(run("render " + mesh + " -o " + tmp + "/x.png --size 0x10", &err), 2);
  {
    std::ofstream cam(tmp + "/bad_camera.json");
    cam << R"({"eye": [1, 2], "target": [0, 0, 0]})";
  }
  EXPECT_EQ(run("render " + mesh + " -o " + tmp + "/x.png --camera " + tmp + "/bad_camera.json", &err), 1);
  EXPECT_NE(err.find("bad_camera.json"), std::string::npos);
  EXPECT_NE(err.find("eye"), std::string::npos);
  // An up vector of zero length gave a blank picture and exit 0.
  {
    std::ofstream cam(tmp + "/up_zero.json");
    cam << R"({"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 0]})";
  }
  fs::remove(tmp + "/up0.png");
  EXPECT_EQ(run("render " + mesh + " -o " + tmp + "/up0.png --samples 20000 --camera " + tmp + "/up_zero.json", &err), 1);
  EXPECT_NE(err.find("camera up is not a direction"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp + "/up0.png"));
  // An extra output that cannot be written fails the command before anything is written (the PNG was).
  fs::remove(tmp + "/first.png");
  EXPECT_EQ(run("render " + mesh + " -o " + tmp + "/first.png --samples 20000 --depth " + tmp + "/missing/d.pfm", &err), 1);
  EXPECT_NE(err.find("--depth " + tmp + "/missing/d.pfm: expected a writable folder"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp + "/first.png"));
}

// An OFF file without faces is a point set: rendered as one, fitted on the fly; `--mode mesh` has nothing
// to draw there and says so (it wrote a blank picture, exit 0).
TEST(RenderCommand, FacelessOffIsAPointSetAndNoMesh) {
  const std::string tmp = std::filesystem::path(test::scratch("x")).parent_path().string();
  const std::string off = tmp + "/faceless.off";
  {
    std::ofstream f(off);
    f << "OFF\n400 0 0\n";
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) f << i * 0.05 << " " << j * 0.05 << " " << 0.1 * std::sin(i * 0.3) << "\n";
  }
  ASSERT_EQ(run("render " + off + " --quiet --size 120x90 --view 0,60 -o " + tmp + "/faceless.png"), 0);
  EXPECT_GT(foreground(render::read_png(tmp + "/faceless.png")), 500u);
  std::string err;
  fs::remove(tmp + "/faceless_mesh.png");
  EXPECT_EQ(run("render " + off + " --quiet --mode mesh -o " + tmp + "/faceless_mesh.png", &err), 1);
  EXPECT_NE(err.find("faceless.off"), std::string::npos) << err;
  EXPECT_NE(err.find("no faces"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp + "/faceless_mesh.png"));
}

}  // namespace
}  // namespace ps
