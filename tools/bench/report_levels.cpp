// Prints, for every level of a store (the cut at depth L: the nodes at L plus the leaves above it, as
// `phongsplat export --level L` writes it), its splat count, the ratio to the level below, the splats of
// leaves shared with the level below, the largest geometric error, and, given the input samples (with
// normals), how many samples the level leaves uncovered within its own error and the RMS angle between
// the sample normals and the splats' linear normal fields (Eq. 2) versus their constant normals.
// With --against representatives, each coarser level is compared with what it was fitted to: the input's
// representatives at that level's spacing (one per cell, the cell's mean normal), as the builder makes them.
// usage: report_levels STORE [--samples INPUT] [--max-samples N] [--against samples|representatives]
//        one JSON line per level, then a summary.
#include "app/cli.h"
#include "io/input_error.h"
#include "io/json_io.h"
#include "io/point_source.h"
#include "io/store_reader.h"
#include "preprocess/lod_builder.h"
#include "splat/field_quality.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>

namespace {

// Every k-th sample of the inputs, k chosen so that at most `max_samples` remain.
ps::PointSet read_every_kth(const std::string& path, std::uint64_t expected, std::uint64_t max_samples) {
  const std::uint64_t k =
      std::max<std::uint64_t>(1, (expected + max_samples - 1) / std::max<std::uint64_t>(max_samples, 1));
  auto source = ps::open_point_source(path);
  if (!source->info().has_normals) throw std::runtime_error(path + ": the samples need normals to be compared");
  ps::PointSet out, batch;
  std::uint64_t index = 0;
  while (source->read(batch, 1 << 16) > 0)
    for (std::size_t i = 0; i < batch.size(); ++i, ++index)
      if (index % k == 0) {
        out.positions.push_back(batch.positions[i]);
        out.normals.push_back(batch.normals[i]);
      }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  constexpr const char* kUsage =
      "usage: report_levels STORE [--samples INPUT] [--max-samples N] [--against samples|representatives]\n"
      "Per level of STORE: splats, ratio to the level below, shared leaf splats, largest geometric error;\n"
      "with --samples (a file with normals): uncovered samples and RMS normal error, linear vs constant.\n"
      "--max-samples N: compare every k-th sample so that at most N are used (default: all).\n"
      "--against representatives: compare the levels above the finest with the representatives they were\n"
      "fitted to (one per cell of the level's spacing, with the cell's mean normal) instead of the samples.\n";
  if (argc < 2) return std::fputs(kUsage, stderr), 2;
  std::string samples_path;
  std::uint64_t max_samples = ~0ull;
  bool against_reps = false;
  std::vector<std::string> inputs;
  CLI::App cli("report_levels", "report_levels");
  ps::app::setup_cli(cli, kUsage);
  cli.add_option("--samples", samples_path);
  cli.add_option("--max-samples", max_samples)->transform(ps::app::whole_in(1, 1ll << 62));
  ps::app::add_parsed(cli, "--against", against_reps, [](const std::string& t) {
    if (t != "samples" && t != "representatives")
      throw std::invalid_argument("expected samples or representatives, got '" + t + "'");
    return t == "representatives";
  }, "WHAT");
  ps::app::add_positionals(cli, inputs, "STORE");
  const int status = ps::app::tool_main("report_levels", [&] {
    if (!ps::app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc))) return 0;
    if (inputs.size() != 1) throw ps::app::UsageError("expected one STORE");
    return -1;
  });
  if (status >= 0) return status;
  const std::string store_path = inputs[0];
  try {
    const ps::Store store(store_path);
    const std::uint64_t points = store.meta()["counts"]["points"].whole(0, ~0ull);
    const ps::PointSet samples =
        samples_path.empty() ? ps::PointSet{} : read_every_kth(samples_path, points, max_samples);
    const double deg = 180.0 / std::numbers::pi;
    // The samples indexed once for every level's overhang.
    const std::unique_ptr<ps::OverhangMeter> overhang =
        samples.empty() || against_reps ? nullptr : std::make_unique<ps::OverhangMeter>(samples);
    const int rep_grid = against_reps ? int(store.meta()["parameters"]["rep_grid"].whole(1, 1u << 11)) : 0;
    std::vector<std::size_t> counts(std::size_t(store.depth()) + 1);
    std::vector<std::size_t> shared(counts.size());
    for (int level = 0; level <= store.depth(); ++level)
      for (const ps::NodeRecord* n : store.cut(level)) {
        counts[std::size_t(level)] += n->splat_count;
        if (n->is_leaf() && n->key.level < level) shared[std::size_t(level)] += n->splat_count;
      }
    double worst_ratio = 0.0;
    for (int level = 0; level <= store.depth(); ++level) {
      const std::size_t l = std::size_t(level);
      const double ratio = l + 1 < counts.size() ? double(counts[l]) / double(counts[l + 1]) : 0.0;
      worst_ratio = std::max(worst_ratio, ratio);
      nlohmann::ordered_json line;
      line["report"] = "levels";
      line["level"] = level;
      line["splats"] = counts[l];
      line["ratio_to_finer"] = ps::json_rounded(ratio, 4);
      line["leaf_splats_shared_with_finer"] = l + 1 < counts.size() ? shared[l + 1] : 0;
      double error = 0.0;
      const std::vector<ps::Splat> cut = store.read_cut(level, &error);
      line["geometric_error"] = ps::json_significant(error, 6);
      if (!samples.empty()) {
        // Within the level's own error (5% slack for the float rounding of positions and the error).
        const ps::PointSet reps = against_reps && level < store.depth()
                                      ? ps::representatives(samples, store.cube(), ps::NodeKey{}, rep_grid << level)
                                      : ps::PointSet{};
        const ps::CutCoverage c = ps::cut_coverage(cut, reps.empty() ? samples : reps, error * 1.05);
        line["samples"] = c.samples;
        line["uncovered"] = c.uncovered;
        line["rms_deg_linear"] = ps::json_rounded(c.rms_linear * deg, 4);
        line["rms_deg_constant"] = ps::json_rounded(c.rms_constant * deg, 4);
        if (!against_reps) {
          const ps::Overhang o = overhang->measure(cut, error);
          line["sample_gap"] = ps::json_significant(o.gap, 6);
          line["area_beyond_error"] = ps::json_rounded(o.area > 0.0 ? o.area_beyond / o.area : 0.0, 5);
          line["overhang_p99"] = ps::json_significant(o.p99_distance, 6);
          line["overhang_max"] = ps::json_significant(o.max_distance, 6);
        }
      }
      std::puts(ps::json_text(line).c_str());
      std::fflush(stdout);
    }
    nlohmann::ordered_json summary;
    summary["report"] = "levels_summary";
    summary["store"] = store_path;
    summary["levels"] = counts.size();
    summary["finest_splats"] = counts.back();
    summary["worst_ratio"] = ps::json_rounded(worst_ratio, 4);
    std::puts(ps::json_text(summary).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report_levels: %s\n", e.what());
    return 1;
  }
  return 0;
}
