// The streaming runtime's costs. One JSON line per measurement.
// usage: bench_stream --synthetic [--levels L]          selection + drawn-cut CPU time per frame on a
//                                                       synthetic hierarchy (a full quadtree of L levels)
//        bench_stream --synthetic-store DIR [--levels L] [--splats N]
//                                                       the Streamer's whole CPU share per frame on that
//                                                       hierarchy written as a store (N splats a node)
//        bench_stream STORE [--budgets 1M,5M] [--frames N] [--size WxH] [--budget-gpu SIZE] [--budget-cache SIZE]
//                     [--sse PX]
//                                                       budgets, bytes and frames per second per mode
//                                                       along an orbit that closes in (deterministic)
//        bench_stream STORE --curve [--size WxH] [--at T]
//                                                       the speed/accuracy curve on one view (the orbit at
//                                                       T, default 0.5): splats drawn, frame time and RMS
//                                                       colour error against the unlimited render, as the
//                                                       splat budget and --sse loosen
#include "app/cli.h"
#include "app/render_options.h"
#include "app/stream_options.h"
#include "io/json_io.h"
#include "io/store_format.h"
#include "io/store_reader.h"
#include "render/gl_context.h"
#include "render/stream_renderer.h"
#include "stream/selection.h"
#include "stream/streamer.h"

#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

/// A terrain-like hierarchy: every node of levels 0..levels-1 of a quadtree in x, y (z = 0 octants),
/// 1000 splats per node spread over its existing children's octants, error = cell size / 64.
std::vector<ps::NodeRecord> synthetic(int levels, const ps::StoreCube& cube) {
  std::vector<ps::NodeRecord> out;
  for (int l = 0; l < levels; ++l) {
    const std::uint32_t n = 1u << l;
    for (std::uint32_t y = 0; y < n; ++y)
      for (std::uint32_t x = 0; x < n; ++x) {
        ps::NodeRecord r;
        r.key = {std::uint8_t(l), x, y, 0};
        r.child_mask = l + 1 < levels ? 0x0F : 0;  // octants 0-3: z = 0
        r.splat_count = 1000;
        for (int o = 0; o < 4; ++o) r.octant_count[std::size_t(o)] = 250;
        if (!r.child_mask) r.octant_count = {1000, 0, 0, 0, 0, 0, 0, 0};
        const ps::Bounds cell = cube.box(r.key);
        r.bounds = cell;
        r.bounds.max.z = cell.min.z + 0.05 * (cell.max.z - cell.min.z);
        r.geometric_error = float((cell.max.x - cell.min.x) / 64.0);
        out.push_back(r);
      }
  }
  std::sort(out.begin(), out.end(), [](const ps::NodeRecord& a, const ps::NodeRecord& b) { return a.key < b.key; });
  return out;
}

/// Once around `b` as t goes 0 -> 1, closing in from its diagonal to a fifth of it.
ps::render::Camera orbit(const ps::Bounds& b, double t) {
  const glm::dvec3 c = b.center();
  const double r = glm::length(b.extent()) * (1.0 - 0.8 * t);
  const double az = 2.0 * std::numbers::pi * t;
  ps::render::Camera cam;
  cam.eye = c + glm::dvec3(std::cos(az) * r, std::sin(az) * r, 0.35 * r);
  cam.target = c;
  cam.up = {0, 0, 1};
  cam.fov_y_deg = 45;
  return cam;
}

int synthetic_bench(int levels) {
  ps::StoreCube cube;
  cube.size = 10000.0;
  const std::vector<ps::NodeRecord> records = synthetic(levels, cube);
  const ps::stream::Hierarchy h(records, cube);
  const std::vector<std::uint8_t> none(h.size(), 0), all(h.size(), 1);
  ps::Bounds world;
  world.extend(cube.origin);
  world.extend(cube.origin + glm::dvec3(cube.size, cube.size, 0.0));
  for (std::uint64_t budget : {1000000ull, 5000000ull}) {
    std::vector<double> times;
    std::size_t nodes = 0, splats = 0;
    for (int f = 0; f < 200; ++f) {
      const ps::stream::StreamView v = ps::render::stream_view_of(orbit(world, f / 199.0), 1920, 1080);
      const auto t0 = Clock::now();
      const ps::stream::WantedCut w = ps::stream::select_wanted(h, v, {1.0, budget, ~0ull}, none);
      const ps::stream::DrawnCut d = ps::stream::drawn_cut(h, w, all, v, budget);
      times.push_back(ms(t0, Clock::now()));
      nodes = std::max(nodes, w.order.size());
      splats = std::max(splats, std::size_t(d.splats));
    }
    nlohmann::ordered_json line;
    line["bench"] = "select_synthetic";
    line["nodes"] = h.size();
    line["budget_splats"] = budget;
    line["frames"] = 200;
    line["ms_median"] = ps::json_rounded(median(times), 4);
    line["ms_max"] = ps::json_rounded(*std::max_element(times.begin(), times.end()), 4);
    line["max_nodes_wanted"] = nodes;
    line["max_splats"] = splats;
    std::puts(ps::json_text(line).c_str());
  }
  return 0;
}

// The Streamer's whole CPU share of a frame (selection, cache, pool, loader bookkeeping: StreamStats::
// ms_select) on a store of the synthetic hierarchy, written to `dir` with `splats` random 32-byte records a
// node (the Streamer never decodes them; no GL), streamed deterministically along the orbit at 1920x1080.
int synthetic_store_bench(const std::string& dir, int levels, std::uint32_t splats) {
  ps::StoreCube cube;
  cube.size = 10000.0;
  std::vector<ps::NodeRecord> records = synthetic(levels, cube);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/chunks");
  std::vector<std::uint8_t> payload;
  std::uint64_t state = 1;
  for (ps::NodeRecord& r : records) {
    const std::uint32_t scale = 1000 / splats;
    r.splat_count = 0;
    for (std::uint32_t& c : r.octant_count) r.splat_count += c /= scale;
    r.file = 0;
    r.offset = payload.size();
    for (std::uint32_t i = 0; i < 32 * r.splat_count; ++i) {
      state ^= state << 13, state ^= state >> 7, state ^= state << 17;
      payload.push_back(std::uint8_t(state));
    }
    r.checksum = ps::crc32(payload.data() + r.offset, payload.size() - r.offset);
  }
  ps::write_file_atomic(dir + "/chunks/top.bin", payload.data(), payload.size());
  ps::write_hierarchy(dir + "/hierarchy.bin", records, cube);
  nlohmann::ordered_json m;
  m["format"] = "phongsplat-store";
  m["format_version"] = ps::kStoreFormatVersion;
  m["cube"]["origin"] = {cube.origin.x, cube.origin.y, cube.origin.z};
  m["cube"]["size"] = cube.size;
  m["counts"]["chunks"] = 0;
  m["counts"]["nodes"] = records.size();
  const std::string meta = ps::json_members_per_line(m);
  ps::write_file_atomic(dir + "/meta.json", meta.data(), meta.size());
  const ps::Store store(dir);
  ps::Bounds world;
  world.extend(cube.origin);
  world.extend(cube.origin + glm::dvec3(cube.size, cube.size, 0.0));
  for (std::uint64_t budget : {1000000ull, 5000000ull}) {
    ps::stream::StreamConfig config;
    config.deterministic = true;
    config.budgets.splats = budget;
    ps::stream::Streamer streamer(store, config);
    ps::stream::FramePlan plan;
    while (streamer.prime(plan)) {
    }
    std::vector<double> select;
    std::uint64_t drawn = 0, wanted = 0;
    for (int f = 0; f < 200; ++f) {
      streamer.frame(ps::render::stream_view_of(orbit(world, f / 199.0), 1920, 1080), plan);
      select.push_back(plan.stats.ms_select);
      drawn = std::max<std::uint64_t>(drawn, plan.stats.nodes_drawn);
      wanted = std::max<std::uint64_t>(wanted, plan.stats.nodes_wanted);
    }
    nlohmann::ordered_json line;
    line["bench"] = "stream_synthetic_store";
    line["nodes"] = records.size();
    line["splats_per_node"] = splats;
    line["budget_splats"] = budget;
    line["frames"] = 200;
    line["ms_select_median"] = ps::json_rounded(median(select), 4);
    line["ms_select_max"] = ps::json_rounded(*std::max_element(select.begin(), select.end()), 4);
    line["max_nodes_wanted"] = wanted;
    line["max_nodes_drawn"] = drawn;
    std::puts(ps::json_text(line).c_str());
    std::fflush(stdout);
  }
  return 0;
}

int store_bench(const std::string& path, std::vector<std::uint64_t> budgets, int frames, int w, int hgt,
                std::uint64_t gpu, std::uint64_t cache, double sse) {
  const ps::Store store(path);
  auto context = ps::render::create_headless_context();
  ps::render::RenderTarget target(w, hgt);
  for (std::uint64_t budget : budgets) {
    ps::stream::StreamConfig config;
    config.deterministic = true;
    config.budgets.splats = budget;
    config.budgets.gpu_bytes = gpu;
    config.budgets.cache_bytes = cache;
    config.sse_px = sse;
    ps::stream::Streamer streamer(store, config);
    ps::render::StreamRenderer renderer(streamer);
    renderer.prime();
    const ps::Bounds bounds = streamer.hierarchy()[0].bounds;
    for (ps::render::ShadingMode mode :
         {ps::render::ShadingMode::flat, ps::render::ShadingMode::gouraud, ps::render::ShadingMode::phong}) {
      ps::render::RenderSettings settings;
      settings.mode = mode;
      std::vector<double> select_ms, draw_ms, wall_ms;
      std::uint64_t max_splats = 0, max_gpu = 0, max_cache = 0, max_up = 0, resident = 0;
      double bytes_per_splat = 0.0;
      int complete = 0;
      for (int f = 0; f < frames; ++f) {
        const ps::render::Camera cam = orbit(bounds, double(f) / std::max(1, frames - 1));
        const auto t0 = Clock::now();
        const ps::render::StreamFrame fr = renderer.render(cam, target, settings);
        wall_ms.push_back(ms(t0, Clock::now()));
        select_ms.push_back(fr.stream.ms_select);
        draw_ms.push_back(fr.ms_draw);
        max_splats = std::max(max_splats, fr.stream.splats_drawn);
        max_gpu = std::max(max_gpu, fr.stream.gpu_bytes);
        max_cache = std::max(max_cache, fr.stream.cache_bytes);
        max_up = std::max(max_up, fr.stream.upload_bytes);
        resident = fr.stream.resident_splats;
        if (resident) bytes_per_splat = std::max(bytes_per_splat, double(fr.stream.gpu_bytes) / double(resident));
        complete += fr.stream.complete;
      }
      nlohmann::ordered_json line;
      line["bench"] = "stream_store";
      line["store"] = path;
      line["nodes"] = store.nodes().size();
      line["mode"] = ps::render::to_string(mode);
      line["size"] = std::to_string(w) + "x" + std::to_string(hgt);
      line["budget_splats"] = budget;
      line["budget_gpu"] = gpu;
      line["budget_cache"] = cache;
      line["frames"] = frames;
      line["complete_frames"] = complete;
      line["max_splats_drawn"] = max_splats;
      line["max_gpu_bytes"] = max_gpu;
      line["max_cache_bytes"] = max_cache;
      line["max_upload_bytes"] = max_up;
      line["gpu_bytes_per_resident_splat"] = ps::json_rounded(bytes_per_splat, 3);
      line["ms_select_median"] = ps::json_rounded(median(select_ms), 3);
      line["ms_draw_median"] = ps::json_rounded(median(draw_ms), 3);
      line["ms_frame_median"] = ps::json_rounded(median(wall_ms), 3);
      line["fps"] = ps::json_rounded(1000.0 / median(wall_ms), 2);
      line["peak_rss_kib"] = peak_rss_kib();
      line["gl"] = context->description();
      std::puts(ps::json_text(line).c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}

/// One converged deterministic frame of `camera` (streamed until complete, then drawn): its pixels, the
/// splats drawn, and the wall time of the drawn frame.
struct Converged {
  std::vector<std::uint8_t> rgba;
  std::uint64_t splats = 0;
  double ms = 0.0;
};

Converged converge(const ps::Store& store, ps::stream::StreamConfig config, const ps::render::Camera& camera,
                   ps::render::RenderTarget& target, const ps::render::RenderSettings& settings) {
  config.deterministic = true;
  ps::stream::Streamer streamer(store, config);
  ps::render::StreamRenderer renderer(streamer);
  renderer.prime();
  for (int i = 0; i < 100000; ++i) {
    const ps::render::StreamFrame f = renderer.stream(camera, target.width(), target.height());
    if (f.stream.complete && f.stream.upload_bytes == 0) break;
  }
  const auto t0 = Clock::now();
  const ps::render::StreamFrame f = renderer.render(camera, target, settings);
  Converged out;
  out.rgba = target.read_color();
  out.ms = ms(t0, Clock::now());
  out.splats = f.stream.splats_drawn;
  return out;
}

/// RMS colour difference (0-255) over the pixels the reference covers (background: white).
double rms_error(const std::vector<std::uint8_t>& reference, const std::vector<std::uint8_t>& image) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t p = 0; p + 3 < reference.size(); p += 4) {
    if (reference[p] == 255 && reference[p + 1] == 255 && reference[p + 2] == 255) continue;
    for (std::size_t c = 0; c < 3; ++c) {
      const double d = double(reference[p + c]) - double(image[p + c]);
      sum += d * d;
    }
    ++n;
  }
  return n ? std::sqrt(sum / double(3 * n)) : 0.0;
}

int curve_bench(const std::string& path, int w, int h, double at) {
  const ps::Store store(path);
  auto context = ps::render::create_headless_context();
  ps::render::RenderTarget target(w, h);
  const ps::render::RenderSettings settings;  // phong
  ps::stream::StreamConfig config;
  const ps::render::Camera camera = orbit(ps::stream::Hierarchy(store)[0].bounds, at);
  config.sse_px = 0.05;
  const Converged reference = converge(store, config, camera, target, settings);
  auto report = [&](const char* knob, double value, const Converged& c) {
    nlohmann::ordered_json line;
    line["bench"] = "stream_curve";
    line["store"] = path;
    line["size"] = std::to_string(w) + "x" + std::to_string(h);
    line["knob"] = knob;
    line["value"] = ps::json_significant(value, 6);
    line["splats_drawn"] = c.splats;
    line["ms_frame"] = ps::json_rounded(c.ms, 3);
    line["rms_error"] = ps::json_rounded(rms_error(reference.rgba, c.rgba), 4);
    line["reference_splats"] = reference.splats;
    std::puts(ps::json_text(line).c_str());
    std::fflush(stdout);
  };
  for (double fraction : {0.01, 0.03, 0.1, 0.3, 1.0}) {
    config.sse_px = 0.05;
    config.budgets.splats =
        std::max<std::uint64_t>(ps::stream::Streamer::minimum_budgets(ps::stream::Hierarchy(store)).splats,
                                std::uint64_t(fraction * double(reference.splats)));
    report("budget_splats", double(config.budgets.splats), converge(store, config, camera, target, settings));
  }
  config.budgets = ps::stream::Budgets{};
  for (double sse : {16.0, 8.0, 4.0, 2.0, 1.0, 0.5}) {
    config.sse_px = sse;
    report("sse_px", sse, converge(store, config, camera, target, settings));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ps;
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    constexpr const char* kUsage =
        "usage: bench_stream --synthetic [--levels L] | bench_stream --synthetic-store DIR [--levels L] [--splats N]\n"
        "     | bench_stream STORE [--budgets 1M,5M] [--frames N] [--size WxH] [--budget-gpu SIZE] [--budget-cache SIZE]\n"
        "                    [--sse PX] | bench_stream STORE --curve [--size WxH] [--at T]\n";
    if (args.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    CLI::App cli("bench_stream", "bench_stream");
    app::setup_cli(cli, kUsage);
    bool synthetic = false, curve = false;
    std::optional<std::string> synthetic_store;
    int levels = 9, frames = 30;
    std::uint32_t splats = 40;
    std::vector<std::uint64_t> budgets = {1000000, 5000000};
    std::pair<int, int> size{1280, 720};
    std::uint64_t gpu = 1ull << 30, cache = 1ull << 30;
    double sse = 1.0, at = 0.5;
    std::vector<std::string> inputs;
    auto whole = [](long long lo, long long hi) {
      return [lo, hi](const std::string& t) { return int(app::parse_whole(t, lo, hi)); };
    };
    cli.add_flag("--synthetic", synthetic);
    app::add_text(cli, "--synthetic-store", synthetic_store, "DIR");
    app::add_parsed(cli, "--levels", levels, whole(1, 20), "L");
    app::add_parsed(cli, "--splats", splats, [](const std::string& t) { return std::uint32_t(app::parse_whole(t, 1, 1 << 24)); }, "N");
    cli.add_flag("--curve", curve);
    app::add_parsed(cli, "--budgets", budgets, [](const std::string& t) {
      std::vector<std::uint64_t> out;
      for (std::size_t a = 0; a <= t.size();) {
        const std::size_t b = std::min(t.find(',', a), t.size());
        out.push_back(app::parse_count(t.substr(a, b - a)));
        a = b + 1;
      }
      return out;
    }, "LIST");
    app::add_parsed(cli, "--frames", frames, whole(1, 1000000), "N");
    app::add_parsed(cli, "--size", size, app::parse_image_size, "WxH");
    app::add_parsed(cli, "--budget-gpu", gpu, app::parse_byte_size, "SIZE");
    app::add_parsed(cli, "--budget-cache", cache, app::parse_byte_size, "SIZE");
    app::add_parsed(cli, "--sse", sse, [](const std::string& t) { return app::parse_number(t, 1e-6, 1e9); }, "PX");
    app::add_parsed(cli, "--at", at, [](const std::string& t) { return app::parse_number(t, 0.0, 1.0); }, "T");
    app::add_positionals(cli, inputs, "STORE");
    if (!app::parse_cli(cli, args)) return 0;
    if (synthetic + synthetic_store.has_value() + !inputs.empty() != 1)
      throw app::UsageError("expected one of --synthetic, --synthetic-store DIR and STORE");
    if (inputs.size() > 1) throw app::UsageError("expected one STORE");
    if (synthetic) return synthetic_bench(levels);
    if (synthetic_store) return synthetic_store_bench(*synthetic_store, levels, splats);
    const auto [w, h] = size;
    if (curve) return curve_bench(inputs[0], w, h, at);
    return store_bench(inputs[0], budgets, frames, w, h, gpu, cache, sse);
  } catch (const ps::app::UsageError& e) {
    std::fprintf(stderr, "bench_stream: %s (see bench_stream --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_stream: %s\n", e.what());
    return 1;
  }
}
