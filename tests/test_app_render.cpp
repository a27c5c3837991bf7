// `phongsplat render` end to end on fandisk from libcgal-demo: every mode writes a PNG (kept in
// <build>/artifacts for CI), Phong splats come closest to the mesh ground truth, options and errors.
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
