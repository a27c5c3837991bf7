// Fitting throughput: samples per second and splats per input sample of the whole Sec. 3 cover
// (neighbour graph, region growing, per-splat fit, clip lines) for a few epsilons on a 1M-sample input.
// Prints one JSON line per run. usage: bench_fit [--samples N] [--input FILE] [--threads N]
//   default input: N samples of the analytic torus (exact normals); --input: any file phongsplat reads
//   (meshes sampled to N samples).
#include "app/cli.h"
#include "geom/analytic_surfaces.h"
#include "io/json_io.h"
#include "io/point_source.h"
#include "splat/cover.h"

#include <nlohmann/json.hpp>

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  std::size_t samples = 1000000;
  std::string input;
  std::size_t threads = std::thread::hardware_concurrency();
  CLI::App cli("bench_fit", "bench_fit");
  ps::app::setup_cli(cli, "usage: bench_fit [--samples N] [--input FILE] [--threads N]\n");
  cli.add_option("--samples", samples)->transform(ps::app::whole_in(1, 1ll << 40));
  cli.add_option("--input", input)->check(CLI::ExistingFile);
  cli.add_option("--threads", threads)->transform(ps::app::whole_in(1, 1024));
  const int status = ps::app::tool_main("bench_fit", [&] {
    return ps::app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc)) ? -1 : 0;
  });
  if (status >= 0) return status;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  ps::PointSet points;
  std::string name = "torus";
  if (input.empty()) {
    points = ps::sample_analytic(ps::AnalyticSurface::torus, samples, 1);
  } else {
    ps::MeshSampling sampling;
    sampling.samples = samples;
    auto source = ps::open_point_source(input, sampling);
    points = ps::read_all(*source);
    name = input;
  }
  const ps::Bounds box = ps::bounds_of(points.positions);
  const double diagonal = glm::length(box.extent());
  for (const double rel : {1e-4, 3e-4, 1e-3, 3e-3}) {
    ps::CoverParams params;
    params.epsilon = rel * diagonal;
    const auto t0 = std::chrono::steady_clock::now();
    const ps::Cover cover = ps::cover_point_set(points, params);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::ordered_json line;
    line["bench"] = "fit";
    line["input"] = name;
    line["samples"] = points.size();
    line["threads"] = threads;
    line["epsilon_rel_diagonal"] = rel;
    line["epsilon"] = ps::json_significant(params.epsilon, 6);
    line["splats"] = cover.splats.size();
    line["splats_per_sample"] = ps::json_rounded(double(cover.splats.size()) / double(points.size()), 5);
    line["clipped_splats"] = cover.stats.clipped_splats;
    line["seconds"] = ps::json_rounded(s, 3);
    line["samples_per_second"] = ps::json_rounded(double(points.size()) / s, 0);
    std::puts(ps::json_text(line).c_str());
    std::fflush(stdout);
  }
  return 0;
}
