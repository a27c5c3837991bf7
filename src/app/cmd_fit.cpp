// `phongsplat fit`: input samples -> Phong splat cover (Sec. 3 of Botsch et al. 2004) -> splat PLY.
#include "app/commands.h"
#include "app/fit_pipeline.h"
#include "io/json_io.h"
#include "io/splat_ply.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace ps::app {
namespace {

constexpr const char* kHelp =
    "usage: phongsplat fit INPUT -o OUT.ply [options]\n"
    "\n"
    "Covers every sample of INPUT with Phong splats (ellipses with linear normal fields) so that each\n"
    "sample lies within EPSILON of some splat's plane and inside its ellipse, and writes them as a binary\n"
    "PLY with element 'splat' (docs/FORMAT.md). Prints one JSON summary line on stdout.\n"
    "\n"
    "INPUT: .ply (points, or a mesh with faces), .xyz/.pwn/.xyzn/.csv (x y z [nx ny nz], or the columns a\n"
    "header line names; blanks, ',' or ';' between), .pts (Leica), .las, .laz, .off, .obj.\n"
    "Meshes are sampled by area; samples without normals get estimated ones (k nearest neighbours, PCA).\n"
    "\n"
    "options:\n"
    "  -o, --output FILE       splat PLY to write (required); written whole or not at all\n"
    "  --epsilon E|auto        tolerance in the input's units (default auto: 3 x the samples' noise about\n"
    "                          their local planes, at least a tenth of the sample spacing; both measured\n"
    "                          and printed as noise and spacing)\n"
    "  --crease-angle DEG|auto sharper normal changes between neighbours are creases (default auto: 40, or\n"
    "                          6 x the median angle between neighbouring normals where noise makes that\n"
    "                          larger, at most 90 = no creases; printed as neighbor_angle_deg)\n"
    "  --max-radius R          largest splat radius around its seed, input units (default: none)\n"
    "  --samples N             mesh input: number of samples (default 100000)\n"
    "  --density D             mesh input: samples per unit area (instead of --samples)\n"
    "  --seed S                mesh input: sampling seed (default 1)\n"
    "  --neighbors K           neighbours for the growth graph and normal estimation (default 8 / 16)\n"
    "  --quiet                 no progress on stderr\n"
    "  -h, --help              this text\n";

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int cmd_fit(const Arguments& args) {
  const auto t0 = std::chrono::steady_clock::now();
  CLI::App app("phongsplat fit", "fit");
  setup_cli(app, kHelp);
  std::optional<std::string> output;
  std::optional<double> epsilon, crease, max_radius, density;
  std::optional<long long> samples, seed, k;
  bool quiet = false;
  std::vector<std::string> inputs;
  add_text(app, "-o,--output", output);
  add_number_or_word(app, "--epsilon", epsilon, "auto", 0.0, 1e300, true);
  add_number_or_word(app, "--crease-angle", crease, "auto", 0.0, 180.0);
  add_number(app, "--max-radius", max_radius, 0.0, 1e300);
  add_whole(app, "--samples", samples, 1, 1ll << 40);
  add_number(app, "--density", density, 0.0, 1e300);
  add_whole(app, "--seed", seed, 0, 1ll << 62);
  add_whole(app, "--neighbors", k, 3, 64);
  app.add_flag("--quiet", quiet);
  add_positionals(app, inputs);
  if (!parse_cli(app, args)) return 0;
  if (inputs.size() != 1) throw UsageError("expected exactly one INPUT, got " + std::to_string(inputs.size()));
  if (!output) throw UsageError("-o OUT.ply is required");
  CoverParams cover;
  cover.max_radius = max_radius.value_or(0.0);
  if (k) cover.neighbors = int(*k);
  MeshSampling sampling;
  sampling.samples = std::uint64_t(samples.value_or(0));
  sampling.density = density.value_or(0.0);
  sampling.seed = std::uint64_t(seed.value_or(1));
  if (sampling.samples == 0 && sampling.density == 0.0) sampling.samples = 100000;

  const LoadedSamples in = load_samples(inputs[0], sampling, k ? int(*k) : 0, quiet);
  const ReadStats& read = in.read;
  const NormalEstimationStats& nstats = in.normals;
  const PointSet& points = in.points;
  // Measured always (20k probes: a fraction of the fit's time) and printed, so that a user who gives
  // --epsilon sees what auto would have picked.
  const SurfaceScale scale = measure_surface_scale(points);
  const Cover result = fit_samples(points, cover, epsilon, quiet, crease, &scale);
  write_splat_ply(*output, result.splats, &in.bounds);

  // Counts and measurements at full precision (they round-trip); the wall time to the millisecond.
  nlohmann::ordered_json line;
  line["input"] = inputs[0];
  line["samples_read"] = read.accepted;
  line["samples_skipped"] = read.skipped_nonfinite;
  line["samples_duplicate"] = in.duplicates;
  line["normals_invalid"] = read.normals_invalid;
  line["normals_estimated"] = nstats.estimated;
  line["splats_written"] = result.splats.size();
  line["clip_lined_splats"] = result.stats.clipped_splats;
  line["clip_lines"] = result.stats.clip_lines;
  line["boundary_clip_lines"] = result.stats.boundary_clip_lines;
  line["splats_per_sample"] = double(result.splats.size()) / double(points.size());
  line["epsilon"] = cover.epsilon;
  line["epsilon_source"] = epsilon ? "given" : "auto";
  line["noise"] = scale.noise;
  line["spacing"] = scale.spacing;
  line["normal_noise_deg"] = scale.normal_noise_deg;
  line["neighbor_angle_deg"] = scale.neighbor_angle_deg;
  line["crease_angle"] = cover.crease_angle_deg;
  line["crease_source"] = crease ? "given" : "auto";
  line["seconds"] = json_rounded(seconds_since(t0), 3);
  std::puts(json_text(line).c_str());
  return 0;
}

}  // namespace ps::app
