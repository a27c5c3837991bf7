// Soak: a long seeded random camera walk (tests/stream_fixture.h random_walk) through a store under
// small budgets, every frame streamed (loader threads, nothing waits on I/O) and, unless --no-gl, drawn
// headless. Prints one JSON line: frames, budget violations (must be 0), the largest figure of each
// budgeted quantity, resident memory (VmRSS) after frame 1,000 and after the last frame and their ratio,
// operator-new calls per frame over the last 1,000 frames, and frame time median / p99.
// usage: bench_soak STORE [--frames N (10000)] [--size WxH (160x120)] [--seed S] [--no-gl] [stream options]
#include "app/cli.h"
#include "app/render_options.h"
#include "app/stream_options.h"
#include "io/json_io.h"
#include "render/gl_context.h"
#include "render/render_target.h"
#include "render/stream_renderer.h"
#include "stream/streamer.h"

#include "camera_walk.h"

#include <nlohmann/json.hpp>

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <vector>

namespace {
std::atomic<long long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

/// VmRSS of this process in KiB (/proc/self/status).
long rss_kib() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ps;
  try {
    CLI::App cli("bench_soak", "bench_soak");
    app::setup_cli(cli, "usage: bench_soak STORE [--frames N] [--size WxH] [--seed S] [--no-gl] [--trace-rss] [stream options]\n"
                        "(budgets default to 200k splats, 8M GPU, 256K upload, 4M cache)\n");
    stream::StreamConfig config;
    // Small budgets unless told otherwise.
    config.budgets.splats = 200000, config.budgets.gpu_bytes = 8u << 20;
    config.budgets.upload_bytes = 256u << 10, config.budgets.cache_bytes = 4u << 20;
    std::optional<long long> frames_given, seed_given;
    std::pair<int, int> size{160, 120};
    bool no_gl = false, trace_rss = false;
    std::vector<std::string> inputs;
    app::add_stream_options(cli, config);
    app::add_whole(cli, "--frames", frames_given, 1, 100000000);
    app::add_parsed(cli, "--size", size, app::parse_image_size, "WxH");
    app::add_whole(cli, "--seed", seed_given, 0, 1ll << 62);
    cli.add_flag("--no-gl", no_gl);
    cli.add_flag("--trace-rss", trace_rss);
    app::add_positionals(cli, inputs, "STORE");
    if (!app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc))) return 0;
    const long long frames = frames_given.value_or(10000);
    const std::uint64_t seed = std::uint64_t(seed_given.value_or(1));
    const bool gl = !no_gl;
    if (inputs.size() != 1) throw app::UsageError("expected one STORE");
    const auto [w, h] = size;

    const Store store(inputs[0]);
    stream::Streamer streamer(store, config);
    const stream::Hierarchy& hier = streamer.hierarchy();
    const auto walk = test::random_walk(hier[hier.root()].bounds, int(frames), seed);
    std::unique_ptr<render::GlContext> context;
    std::unique_ptr<render::RenderTarget> target;
    std::unique_ptr<render::StreamRenderer> renderer;
    stream::FramePlan plan;
    if (gl) {
      context = render::create_headless_context();
      target = std::make_unique<render::RenderTarget>(w, h);
      renderer = std::make_unique<render::StreamRenderer>(streamer);
      renderer->prime();
    } else {
      while (streamer.prime(plan)) {
      }
    }
    const render::RenderSettings settings;
    const stream::Budgets& b = config.budgets;
    long violations = 0, rss_1000 = -1;
    long long allocs_mark = 0, allocs_at_mark_frame = 0;
    std::uint64_t max_splats = 0, max_gpu = 0, max_upload = 0, max_cache = 0, loads = 0;
    std::vector<double> ms(static_cast<std::size_t>(frames));
    for (long long i = 0; i < frames; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      stream::StreamStats st;
      std::uint64_t pool_needed = 0;
      if (gl) {
        st = renderer->render(walk[std::size_t(i)], *target, settings).stream;
        pool_needed = renderer->pool().capacity();
      } else {
        streamer.frame(render::stream_view_of(walk[std::size_t(i)], w, h), plan);
        st = plan.stats;
        pool_needed = plan.pool_bytes_needed;
      }
      ms[std::size_t(i)] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      violations += st.splats_drawn > b.splats || st.gpu_bytes > b.gpu_bytes || pool_needed > b.gpu_bytes ||
                    st.upload_bytes > b.upload_bytes || st.cache_bytes > b.cache_bytes;
      max_splats = std::max(max_splats, st.splats_drawn);
      max_gpu = std::max(max_gpu, st.gpu_bytes);
      max_upload = std::max(max_upload, st.upload_bytes);
      max_cache = std::max(max_cache, st.cache_bytes);
      loads += st.upload_bytes > 0;
      if (i + 1 == std::min<long long>(1000, frames)) rss_1000 = rss_kib();
      if (trace_rss && (i + 1) % 1000 == 0)
        std::fprintf(stderr, "frame %lld: VmRSS %ld KiB, malloc in use %zu KiB, mmapped %zu KiB, cache %llu, gpu %llu\n",
                     i + 1, rss_kib(), mallinfo2().uordblks >> 10, mallinfo2().hblkhd >> 10,
                     (unsigned long long)st.cache_bytes, (unsigned long long)st.gpu_bytes);
      if (i + 1 == std::max<long long>(frames - 1000, 0)) allocs_mark = g_allocations.load(), allocs_at_mark_frame = i + 1;
    }
    const long rss_end = rss_kib();
    const double allocs_per_frame =
        double(g_allocations.load() - allocs_mark) / double(std::max<long long>(frames - allocs_at_mark_frame, 1));
    nlohmann::ordered_json line;
    line["bench"] = "soak";
    line["store"] = inputs[0];
    line["frames"] = frames;
    line["gl"] = gl;
    line["size"] = std::to_string(w) + "x" + std::to_string(h);
    line["violations"] = violations;
    line["budget_splats"] = b.splats;
    line["max_splats"] = max_splats;
    line["budget_gpu"] = b.gpu_bytes;
    line["max_gpu"] = max_gpu;
    line["budget_upload"] = b.upload_bytes;
    line["max_upload"] = max_upload;
    line["budget_cache"] = b.cache_bytes;
    line["max_cache"] = max_cache;
    line["frames_uploading"] = loads;
    line["rss_kib_frame_1000"] = rss_1000;
    line["rss_kib_last"] = rss_end;
    line["rss_ratio"] = json_rounded(rss_1000 > 0 ? double(rss_end) / double(rss_1000) : 0.0, 4);
    line["allocations_per_frame_last_1000"] = json_rounded(allocs_per_frame, 2);
    line["ms_frame_median"] = json_rounded(percentile(ms, 0.5), 3);
    line["ms_frame_p99"] = json_rounded(percentile(ms, 0.99), 3);
    line["renderer"] = context ? context->description() : std::string("none");
    std::puts(json_text(line).c_str());
    return violations ? 1 : 0;
  } catch (const app::UsageError& e) {
    std::fprintf(stderr, "bench_soak: %s (see bench_soak --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_soak: %s\n", e.what());
    return 1;
  }
}
