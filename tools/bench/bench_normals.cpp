// Normal estimation throughput (k-NN PCA, crease sharpening, MST orientation) on N sphere samples.
// usage: bench_normals [--samples N]   prints one JSON line.
#include "app/cli.h"
#include "geom/analytic_surfaces.h"
#include "geom/normal_estimation.h"
#include "io/json_io.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  std::size_t n = 1000000;
  CLI::App cli("bench_normals", "bench_normals");
  ps::app::setup_cli(cli, "usage: bench_normals [--samples N]   prints one JSON line\n");
  cli.add_option("--samples", n)->transform(ps::app::whole_in(1, 1ll << 40));
  const int status = ps::app::tool_main("bench_normals", [&] {
    return ps::app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc)) ? -1 : 0;
  });
  if (status >= 0) return status;
  ps::PointSet pts = ps::sample_analytic(ps::AnalyticSurface::sphere, n, 3);
  pts.normals.clear();
  const auto t0 = std::chrono::steady_clock::now();
  const ps::NormalEstimationStats st = ps::estimate_normals(pts, {});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::ordered_json line;
  line["bench"] = "normals";
  line["samples"] = n;
  line["estimated"] = st.estimated;
  line["seconds"] = ps::json_rounded(s, 3);
  line["samples_per_second"] = ps::json_rounded(double(n) / s, 0);
  std::puts(ps::json_text(line).c_str());
  return 0;
}
