// Prints the RMS angle between sample normals and (a) the fitted linear normal fields (Eq. 2-4),
// (b) constant normals per splat, on the same clusters of the K nearest samples, for analytic surfaces
// with exact normals or for an input file with normals, at one or more cluster sizes. With a file, the
// sizes show at what splat scale the linear field stops paying: where the normals vary at scales below
// the splat's, neither model follows them.
// usage: report_normal_field [--samples N] [--cluster K[,K...]] [--input FILE] [--clusters-per-size C]
//        one JSON line per surface and cluster size.
#include "app/cli.h"
#include "geom/analytic_surfaces.h"
#include "io/json_io.h"
#include "io/point_source.h"
#include "splat/field_quality.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace {

void report(const char* name, const ps::PointSet& points, std::size_t cluster, std::size_t stride) {
  const double deg = 180.0 / std::numbers::pi;
  const ps::FieldErrors e = ps::knn_cluster_field_errors(points, cluster, stride);
  nlohmann::ordered_json line;
  line["report"] = "normal_field";
  line["surface"] = name;
  line["samples"] = points.size();
  line["cluster"] = cluster;
  line["clusters"] = e.clusters;
  line["rms_deg_linear"] = ps::json_rounded(e.linear * deg, 5);
  line["rms_deg_constant"] = ps::json_rounded(e.constant * deg, 5);
  line["ratio"] = ps::json_rounded(e.constant / e.linear, 2);
  std::puts(ps::json_text(line).c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t samples = 20000, per_size = 0;
  std::vector<std::size_t> clusters;
  std::string input;
  CLI::App cli("report_normal_field", "report_normal_field");
  ps::app::setup_cli(
      cli,
      "usage: report_normal_field [--samples N] [--cluster K[,K...]] [--input FILE] [--clusters-per-size C]\n"
      "RMS normal error of linear (Eq. 2-4) versus constant normals on clusters of the K nearest samples:\n"
      "analytic surfaces (N samples each; default 20000, K 64, every 97th sample a cluster seed) or, with\n"
      "--input, the samples of FILE (which must have normals; C clusters per size, default 2000).\n");
  cli.add_option("--samples", samples)->transform(ps::app::whole_in(1, 1ll << 40));
  ps::app::add_parsed(cli, "--cluster", clusters, [](const std::string& t) {
    std::vector<std::size_t> out;
    for (std::size_t a = 0; a <= t.size();) {
      const std::size_t b = std::min(t.find(',', a), t.size());
      out.push_back(std::size_t(ps::app::parse_whole(t.substr(a, b - a), 1, 1 << 20)));
      a = b + 1;
    }
    return out;
  }, "K[,K...]");
  cli.add_option("--input", input)->check(CLI::ExistingFile);
  cli.add_option("--clusters-per-size", per_size)->transform(ps::app::whole_in(1, 1ll << 40));
  const int status = ps::app::tool_main("report_normal_field", [&] {
    return ps::app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc)) ? -1 : 0;
  });
  if (status >= 0) return status;
  if (clusters.empty()) clusters.push_back(64);
  try {
    if (!input.empty()) {
      auto source = ps::open_point_source(input);
      const ps::PointSet points = ps::read_all(*source);
      if (!points.has_normals()) throw std::runtime_error(input + ": the samples need normals to be compared");
      const std::size_t stride = std::max<std::size_t>(1, points.size() / (per_size ? per_size : 2000));
      for (std::size_t k : clusters) report(input.c_str(), points, k, stride);
      return 0;
    }
    const std::pair<ps::AnalyticSurface, const char*> surfaces[] = {{ps::AnalyticSurface::sphere, "sphere"},
                                                                    {ps::AnalyticSurface::cylinder, "cylinder"},
                                                                    {ps::AnalyticSurface::saddle, "saddle"},
                                                                    {ps::AnalyticSurface::torus, "torus"}};
    for (const auto& [surface, name] : surfaces)
      for (std::size_t k : clusters) report(name, ps::sample_analytic(surface, samples, 11), k, 97);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report_normal_field: %s\n", e.what());
    return 1;
  }
  return 0;
}
