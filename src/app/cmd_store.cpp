// `phongsplat build`, `info` and `export`: the out-of-core LOD store from the command line.
#include "app/commands.h"
#include "app/interrupt.h"
#include "app/store_view.h"
#include "io/json_io.h"
#include "io/splat_ply.h"
#include "io/store_reader.h"
#include "preprocess/build_store.h"
#include "io/input_error.h"
#include "preprocess/chunk_job.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <stdexcept>
#include <unistd.h>

namespace ps::app {
namespace {

constexpr const char* kBuildHelp =
    "usage: phongsplat build INPUT... -o STORE [options]\n"
    "\n"
    "Builds an out-of-core level-of-detail store of Phong splats from point sets of any size: an octree\n"
    "whose leaves cover every sample within EPSILON and whose coarser nodes are refitted, with linear normal\n"
    "fields, over representative samples of their children. INPUTs are files or folders of .ply .xyz .pwn\n"
    ".pts .las .laz .off .obj (and .csv files named one by one), mixed freely. Memory stays within --memory\n"
    "whatever the input size.\n"
    "\n"
    "options:\n"
    "  -o, --output STORE      the store directory (written as STORE.building, renamed when complete)\n"
    "  --memory SIZE           memory budget, e.g. 512M, 4G (default 1G)\n"
    "  --threads N             worker threads (default: all cores)\n"
    "  --epsilon E|auto        leaf tolerance in input units (default auto: 3 x the samples' noise about\n"
    "                          their local planes, at least 1/10 of their spacing, measured on four chunks;\n"
    "                          printed, and kept in meta.json)\n"
    "  --crease-angle DEG|auto the leaves' crease angle (default auto: 40, or 6 x the median angle between\n"
    "                          neighbouring normals where noise makes that larger; at most 90 = none)\n"
    "  --resume                continue an interrupted build, reusing its finished phases and chunks\n"
    "  --force                 replace an existing STORE\n"
    "  --samples N             mesh inputs: samples per mesh (default 100000)\n"
    "  --quiet                 no progress\n"
    "  --mpi                   one rank of an MPI job (mpirun -np N phongsplat build ... --mpi, or srun):\n"
    "                          the ranks share the passes over the inputs and the chunks, rank 0 writes the\n"
    "                          store, the same bytes as one process (docs/ARCHITECTURE.md); --threads and\n"
    "                          --memory are per rank\n"
    "Progress: a status line on a terminal, else one JSON line per finished phase on stderr.\n"
    "\n"
    "usage: phongsplat build --chunk RAW --key L,X,Y,Z --cube OX,OY,OZ,SIZE --epsilon E -o OUT\n"
    "                        [--halo RAW] [--exterior FILE] [--memory SIZE] [--leaf-level L]\n"
    "\n"
    "The per-chunk step alone, a pure function of its inputs (for distributed builds): reads the chunk's raw\n"
    "samples (40-byte records relative to the cube's origin, docs/FORMAT.md) and writes OUT.bin (payloads), OUT.reps (the chunk root's\n"
    "representatives) and OUT.nodes (node records), exactly as a full build does for that chunk.\n"
    "--leaf-level is the store's parameters.leaf_level (meta.json): nodes above it split while they hold\n"
    "more than 1/16 of a leaf's samples, so that leaves sit at one depth (default 0: no such rule).\n"
    "--exterior is the build's points/exterior.bin (docs/FORMAT.md): the outside of the whole input, which\n"
    "orients estimated normals the same way in every chunk (without it, each chunk guesses its own).\n";

/// --memory: a number with an optional unit K, M, G (or k, m, g, KiB, MiB, GiB: powers of 1024), 16M..1024T.
std::uint64_t parse_memory(const std::string& s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end == s.data()) throw std::invalid_argument("expected a size like 512M or 2G, got '" + s + "'");
  const std::string unit(end, s.data() + s.size());
  double mult = 1.0;
  if (unit == "K" || unit == "k" || unit == "KiB") mult = 1024.0;
  else if (unit == "M" || unit == "m" || unit == "MiB") mult = 1024.0 * 1024.0;
  else if (unit == "G" || unit == "g" || unit == "GiB") mult = 1024.0 * 1024.0 * 1024.0;
  else if (!unit.empty()) throw std::invalid_argument("unknown unit '" + unit + "' in '" + s + "' (K, M or G)");
  if (!(v > 0.0) || v * mult < 16.0 * 1024 * 1024) throw std::invalid_argument("at least 16M, got '" + s + "'");
  if (!(v * mult <= 1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0)) throw std::invalid_argument("at most 1024T, got '" + s + "'");
  return std::uint64_t(v * mult);
}

/// --key L,X,Y,Z: whole L in 0..max_level and 0 <= X,Y,Z < 2^L.
NodeKey parse_key(const std::string& text) {
  const int max_level = LodParams{}.max_level;
  const std::string expected = "expected L,X,Y,Z with whole L in 0.." + std::to_string(max_level) +
                               " and 0 <= X,Y,Z < 2^L, got '" + text + "'";
  std::vector<double> k;
  try {
    k = parse_numbers(text, ',', 4);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(expected);
  }
  bool ok = k[0] == std::floor(k[0]) && k[0] >= 0 && k[0] <= max_level;
  const double cells = std::ldexp(1.0, int(std::clamp(k[0], 0.0, 30.0)));
  for (int i = 1; i < 4; ++i) ok = ok && k[i] == std::floor(k[i]) && k[i] >= 0 && k[i] < cells;
  if (!ok) throw std::invalid_argument(expected);
  return NodeKey{std::uint8_t(k[0]), std::uint32_t(k[1]), std::uint32_t(k[2]), std::uint32_t(k[3])};
}

/// --cube OX,OY,OZ,SIZE: finite, SIZE > 0.
std::vector<double> parse_cube(const std::string& text) {
  std::vector<double> c = parse_numbers(text, ',', 4);
  if (!(c[3] > 0.0)) throw std::invalid_argument("expected a finite origin and SIZE > 0, got '" + text + "'");
  return c;
}

/// The options of `build` and of `build --chunk`; which apply depends on --chunk.
struct BuildArgs {
  std::optional<std::string> chunk, output, halo, exterior;
  std::optional<std::uint64_t> memory;
  std::optional<long long> threads, samples, leaf_level;
  std::optional<double> epsilon, crease;
  std::optional<NodeKey> key;
  std::optional<std::vector<double>> cube;
  bool resume = false, force = false, quiet = false, mpi = false;
  std::vector<std::string> inputs;
  std::vector<CLI::Option*> build_only, chunk_only;  ///< for "does not apply" errors
};

int build_one_chunk(const BuildArgs& a) {
  for (const CLI::Option* o : a.build_only)
    if (o->count()) throw UsageError(o->get_name() + " does not apply to --chunk");
  if (!a.inputs.empty()) throw UsageError("--chunk takes no INPUT, got '" + a.inputs[0] + "'");
  if (!a.key || !a.cube || !a.output || !a.epsilon) throw UsageError("--chunk needs --key, --cube, --epsilon and -o");
  if (!(*a.epsilon > 0.0)) throw UsageError("--epsilon must be positive");
  const std::uint64_t memory = a.memory.value_or(1ull << 30);
  const NodeKey node = *a.key;
  const std::vector<double>& c = *a.cube;
  // The raw records are in the cube's own frame (positions minus OX,OY,OZ), as the full build writes them.
  const StoreCube store_cube{glm::dvec3(0.0), c[3]};
  LodParams lod;
  lod.epsilon = *a.epsilon;
  lod.leaf_max = std::min<std::size_t>(lod.leaf_max, chunk_capacity(memory));  // as build_store does
  lod.leaf_level = int(a.leaf_level.value_or(0));
  const ExteriorGrid exterior =
      a.exterior ? ExteriorGrid::decode(read_file_bytes(*a.exterior), *a.exterior) : ExteriorGrid{};
  const ChunkResult r =
      build_chunk(read_raw_points(*a.chunk), a.halo ? read_raw_points(*a.halo) : PointSet{}, node, store_cube, lod, 1, exterior);
  const std::filesystem::path out(*a.output);
  write_chunk_result(out.parent_path().empty() ? "." : out.parent_path().string(), out.filename().string(), r);
  nlohmann::ordered_json line;
  line["chunk"] = node.name();
  line["nodes"] = r.nodes.size();
  line["payload_bytes"] = r.payload.size();
  std::puts(json_text(line).c_str());
  return 0;
}

}  // namespace

int cmd_build(const Arguments& args) {
  CLI::App app("phongsplat build", "build");
  setup_cli(app, kBuildHelp);
  BuildArgs a;
  add_text(app, "--chunk", a.chunk, "RAW");
  add_text(app, "-o,--output", a.output, "STORE");
  add_parsed(app, "--memory", a.memory, parse_memory, "SIZE");
  add_number_or_word(app, "--epsilon", a.epsilon, "auto", 0.0, 1e300, true);
  a.build_only = {add_whole(app, "--threads", a.threads, 1, 1024),
                  add_number_or_word(app, "--crease-angle", a.crease, "auto", 0.0, 180.0),
                  app.add_flag("--resume", a.resume), app.add_flag("--force", a.force),
                  add_whole(app, "--samples", a.samples, 1, 1ll << 40), app.add_flag("--quiet", a.quiet),
                  app.add_flag("--mpi", a.mpi)};
  a.chunk_only = {add_parsed(app, "--key", a.key, parse_key, "L,X,Y,Z"),
                  add_parsed(app, "--cube", a.cube, parse_cube, "OX,OY,OZ,SIZE"),
                  add_text(app, "--halo", a.halo, "RAW"), add_text(app, "--exterior", a.exterior),
                  add_whole(app, "--leaf-level", a.leaf_level, 0, LodParams{}.max_level)};
  add_positionals(app, a.inputs);
  if (!parse_cli(app, args)) return 0;
  if (a.chunk) return build_one_chunk(a);
  for (const CLI::Option* o : a.chunk_only)
    if (o->count()) throw UsageError(o->get_name() + " goes with --chunk");
  BuildOptions o;
  if (a.memory) o.memory_bytes = *a.memory;
  o.threads = int(a.threads.value_or(0));
  o.epsilon = a.epsilon;
  if (o.epsilon && !(*o.epsilon > 0.0)) throw UsageError("--epsilon must be positive");
  o.crease_angle_deg = a.crease;
  o.resume = a.resume;
  o.force = a.force;
  o.sampling.samples = std::uint64_t(a.samples.value_or(100000));
  // --mpi: every rank of the job runs this same command; rank 0 reports, the others are quiet.
  std::unique_ptr<BuildRanks> ranks = a.mpi ? mpi_ranks() : nullptr;
  o.ranks = ranks.get();
  const bool several = ranks && ranks->size() > 1, leader = !ranks || ranks->leader();
  const bool quiet = a.quiet || !leader;
  o.inputs = a.inputs;
  if (o.inputs.empty()) throw UsageError("expected at least one INPUT");
  if (!a.output) throw UsageError("-o STORE is required");
  o.output = *a.output;

  const bool tty = !quiet && isatty(STDERR_FILENO);
  auto start = std::chrono::steady_clock::now();
  BuildProgress progress;
  progress.update = [&, last = std::chrono::steady_clock::time_point{}](const std::string& phase, std::uint64_t done,
                                                                        std::uint64_t total) mutable {
    if (!tty) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(250)) return;
    last = now;
    const double s = std::chrono::duration<double>(now - start).count();
    const double rate = s > 0 ? double(done) / s : 0.0;
    if (total) std::fprintf(stderr, "\r%-10s %llu / %llu (%.1f%%), %.2f M/s, ETA %.0f s     ", phase.c_str(),
                            (unsigned long long)done, (unsigned long long)total, 100.0 * double(done) / double(total),
                            rate * 1e-6, rate > 0 ? double(total - done) / rate : 0.0);
    else std::fprintf(stderr, "\r%-10s %llu, %.2f M/s     ", phase.c_str(), (unsigned long long)done, rate * 1e-6);
  };
  progress.finished = [&](const std::string& phase, double seconds, std::uint64_t done) {
    start = std::chrono::steady_clock::now();
    if (quiet) return;
    if (tty) std::fprintf(stderr, "\r%-10s done in %.1f s%40s\n", phase.c_str(), seconds, "");
    else {
      nlohmann::ordered_json line;
      line["phase"] = phase;
      line["seconds"] = json_rounded(seconds, 3);
      line["items"] = done;
      std::fprintf(stderr, "%s\n", json_text(line).c_str());
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  StopOnSignal stop;  // Ctrl-C: a clean stop at the next progress point, resumable
  o.interrupt = &stop.flag();
  BuildReport r;
  try {
    r = build_store(o, progress);
  } catch (const BuildInterrupted& e) {
    std::fprintf(stderr, "%sphongsplat build: %s\n", tty ? "\n" : "", e.what());
    if (several) ranks->abort(exit_status_for_signal(stop.signal()));
    return exit_status_for_signal(stop.signal());
  } catch (const std::exception& e) {
    if (!several) {
      // A build that failed before its plan was written (a bad input found by the scan, say) leaves nothing
      // a --resume could use: its work folder goes too. After that, the folder is the resumable state.
      const std::string work = o.output + ".building";
      namespace fs = std::filesystem;
      std::error_code ec;
      if (fs::is_directory(work, ec) && !fs::exists(work + "/plan.json", ec)) fs::remove_all(work, ec);
      throw;
    }
    // A rank that fails ends the job: the others may be waiting for it in a collective. Nothing opens as
    // a store (the leader renames STORE.building last), and --resume continues from the finished work.
    const bool bad_input = dynamic_cast<const InputError*>(&e) != nullptr;
    std::fprintf(stderr, "phongsplat build (rank %d of %d): %s%s\n", ranks->rank(), ranks->size(),
                 bad_input ? "bad input: " : "", e.what());
    ranks->abort(1);
  }
  if (!leader) return 0;
  // Measured values at full precision (they round-trip); the wall time to the millisecond.
  nlohmann::ordered_json line;
  line["store"] = o.output;
  line["points"] = r.points;
  line["skipped"] = r.skipped;
  line["normals_estimated"] = r.normals_estimated;
  line["chunks"] = r.chunks;
  line["nodes"] = r.nodes;
  line["splats"] = r.splats;
  line["levels"] = r.levels.size();
  line["epsilon"] = r.epsilon;
  line["epsilon_source"] = r.epsilon_source;
  line["noise"] = r.noise;
  line["spacing"] = r.spacing;
  line["neighbor_angle_deg"] = r.neighbor_angle_deg;
  line["crease_angle"] = r.crease_angle_deg;
  line["crease_source"] = r.crease_source;
  line["resumed"] = r.resumed;
  line["seconds"] = json_rounded(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3);
  std::puts(json_text(line).c_str());
  return 0;
}

int cmd_info(const Arguments& args) {
  CLI::App app("phongsplat info", "info");
  setup_cli(app, "usage: phongsplat info STORE\n\nPrints levels, nodes and splats per level, bytes per splat, bounds "
                 "and build parameters of a store (JSON).\n");
  std::vector<std::string> in;
  add_positionals(app, in, "STORE");
  if (!parse_cli(app, args)) return 0;
  if (in.size() != 1) throw UsageError("expected exactly one STORE");
  const Store store(in[0]);
  std::vector<LevelSummary> levels(std::size_t(store.depth()) + 1);
  for (const NodeRecord& n : store.nodes()) {
    LevelSummary& l = levels[n.key.level];
    l.level = n.key.level;
    ++l.nodes;
    l.splats += n.splat_count;
    l.leaves += n.is_leaf();
  }
  nlohmann::ordered_json out;
  out["store"] = in[0];
  out["nodes"] = store.nodes().size();
  out["bytes_per_splat"] = 32;
  out["levels"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < levels.size(); ++i) {
    nlohmann::ordered_json l;
    l["level"] = i;
    l["nodes"] = levels[i].nodes;
    l["leaves"] = levels[i].leaves;
    l["splats"] = levels[i].splats;
    out["levels"].push_back(l);
  }
  // From meta.json: the input's bounds ([] when a hand-made store has none) and the numeric parameters.
  const JsonField meta = store.meta(), bounds = meta["bounds"], params = meta["parameters"];
  for (const char* side : {"min", "max"})
    out["bounds"][side] =
        bounds.exists() ? nlohmann::ordered_json(bounds[side].numbers(3)) : nlohmann::ordered_json::array();
  out["parameters"] = nlohmann::ordered_json::object();
  if (params.exists()) {
    if (!params.value().is_object()) params.fail("an object");
    for (const auto& [key, value] : params.value().items())
      if (value.is_number()) out["parameters"][key] = nlohmann::ordered_json(value);
  }
  std::puts(json_text(out).c_str());
  return 0;
}

int cmd_export(const Arguments& args) {
  CLI::App app("phongsplat export", "export");
  setup_cli(app, "usage: phongsplat export STORE --level L -o OUT.ply\n\nWrites the cut at depth L (the nodes at "
                 "depth L plus the leaves above it, a complete surface) as a splat PLY; --level finest writes all "
                 "leaves.\n");
  std::optional<std::string> output;
  std::string level = "finest";
  int l = -1;  // finest
  std::vector<std::string> in;
  add_text(app, "-o,--output", output, "OUT.ply");
  add_value(app, "--level", [](const std::string& t) {
    if (t == "finest") return -1;
    try {
      return int(parse_whole(t, 0, 1 << 20));
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("expected a depth or 'finest', got '" + t + "'");
    }
  }, [&](int v) { l = v; }, "L|finest");
  add_positionals(app, in, "STORE");
  if (!parse_cli(app, args)) return 0;
  if (in.size() != 1) throw UsageError("expected exactly one STORE");
  if (!output) throw UsageError("-o OUT.ply is required");
  if (l >= 0) level = std::to_string(l);
  const Store store(in[0]);
  if (l > store.depth()) throw UsageError("--level: the store's depths are 0.." + std::to_string(store.depth()));
  const std::vector<Splat> splats = store.read_cut(l);
  const Bounds data_bounds = store_data_bounds(store, Bounds{});
  write_splat_ply(*output, splats, &data_bounds);
  nlohmann::ordered_json line;
  line["store"] = in[0];
  line["level"] = level;
  line["nodes"] = store.cut(l).size();
  line["splats"] = splats.size();
  std::puts(json_text(line).c_str());
  return 0;
}

}  // namespace ps::app
