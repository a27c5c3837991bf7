// Popping at a still camera while a store's detail arrives under an upload budget: the largest change
// between consecutive frames (1 - SSIM of the luma, and the lowest PSNR) with cross-fades of --fade N
// frames and with --fade 0, and their ratio. Deterministic streaming, so the figures are reproducible.
// usage: bench_popping STORE [render options: --size --view --up --fov --camera ...] [stream options]
//        [--max-frames N]
// Prints one JSON line per run and one with the ratio.
#include "app/cli.h"
#include "app/popping.h"
#include "app/render_options.h"
#include "app/store_view.h"
#include "app/stream_options.h"
#include "io/json_io.h"
#include "render/gl_context.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace ps;
  try {
    CLI::App cli("bench_popping", "bench_popping");
    app::setup_cli(cli, "usage: bench_popping STORE [--size WxH] [--view AZ,EL] [--up AXIS] [--camera CAM.json]\n"
                        "       [--budget-upload SIZE] [--budget-gpu SIZE] [--sse PX] [--fade N (default 4)] [--max-frames N]\n"
                        "       [--frames DIR: every frame as DIR/fade0/frame_00000.png, DIR/fadeN/...]\n"
                        "(and the other render and stream options of `phongsplat render --help`)\n");
    app::RenderOptions view;
    stream::StreamConfig config;
    std::optional<long long> max_frames_given;
    std::optional<std::string> frames_given;
    std::vector<std::string> inputs;
    app::add_render_options(cli, view);
    app::add_stream_options(cli, config);
    app::add_whole(cli, "--max-frames", max_frames_given, 2, 100000);
    app::add_text(cli, "--frames", frames_given, "DIR");
    app::add_positionals(cli, inputs, "STORE");
    if (!app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc))) return 0;
    const int max_frames = int(max_frames_given.value_or(2000));
    const std::string frames_dir = frames_given.value_or("");
    if (inputs.size() != 1) throw app::UsageError("expected one STORE");
    const Store store(inputs[0]);
    const Bounds bounds = app::store_data_bounds(store, stream::Hierarchy(store)[0].bounds);
    const render::Camera camera = app::make_camera(view, bounds);
    auto context = render::create_headless_context();
    double dssim[2] = {0, 0};
    for (int run = 0; run < 2; ++run) {
      stream::StreamConfig c = config;
      c.fade_frames = run == 0 ? 0 : config.fade_frames;
      std::string dir;
      if (!frames_dir.empty()) {
        dir = frames_dir + "/fade" + std::to_string(c.fade_frames);
        std::filesystem::create_directories(dir);
      }
      const app::PoppingRun r =
          app::measure_popping(store, camera, view.width, view.height, view.settings, c, max_frames, dir);
      dssim[run] = r.max_dssim;
      nlohmann::ordered_json line;
      line["bench"] = "popping";
      line["store"] = inputs[0];
      line["fade"] = r.fade_frames;
      line["frames"] = r.frames;
      line["settled"] = r.settled;
      line["max_1_minus_ssim"] = json_rounded(r.max_dssim, 6);
      line["min_psnr_db"] = json_rounded(std::isinf(r.min_psnr_db) ? 999.0 : r.min_psnr_db, 3);
      line["max_splats"] = r.max_splats;
      line["max_uncovered_increase"] = r.max_uncovered_increase;
      line["width"] = view.width;
      line["height"] = view.height;
      line["gl"] = context->description();
      std::puts(json_text(line).c_str());
    }
    nlohmann::ordered_json ratio;
    ratio["bench"] = "popping_ratio";
    ratio["fade"] = config.fade_frames;
    ratio["ratio_1_minus_ssim"] = json_rounded(dssim[0] > 0.0 ? dssim[1] / dssim[0] : 0.0, 4);
    std::puts(json_text(ratio).c_str());
    return 0;
  } catch (const app::UsageError& e) {
    std::fprintf(stderr, "bench_popping: %s (see bench_popping --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_popping: %s\n", e.what());
    return 1;
  }
}
