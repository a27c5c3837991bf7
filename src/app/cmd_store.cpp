// `phongsplat build`, `info` and `export`: the out-of-core LOD store from the command line.
#include "app/commands.h"
#include "app/interrupt.h"
#include "io/json_io.h"
#include "io/splat_ply.h"
#include "io/store_reader.h"
#include "preprocess/build_store.h"
#include "preprocess/chunk_job.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <unistd.h>

namespace ps::app {
namespace {

constexpr const char* kBuildHelp =
    "usage: phongsplat build INPUT... -o STORE [options]\n"
    "\n"
    "Builds an out-of-core level-of-detail store of Phong splats from point sets of any size: an octree\n"
    "whose leaves cover every sample within EPSILON and whose coarser nodes are refitted, with linear normal\n"
    "fields, over representative samples of their children. INPUTs are files or folders of .ply .xyz .pwn\n"
    ".las .off .obj, mixed freely. Memory stays within --memory whatever the input size.\n"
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

std::uint64_t parse_size(const std::string& s) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    throw UsageError("--memory: expected a size like 512M or 2G, got '" + s + "'");
  }
  const std::string unit = s.substr(used);
  double mult = 1.0;
  if (unit == "K" || unit == "k" || unit == "KiB") mult = 1024.0;
  else if (unit == "M" || unit == "m" || unit == "MiB") mult = 1024.0 * 1024.0;
  else if (unit == "G" || unit == "g" || unit == "GiB") mult = 1024.0 * 1024.0 * 1024.0;
  else if (!unit.empty()) throw UsageError("--memory: unknown unit '" + unit + "' (K, M or G)");
  if (!(v > 0.0) || v * mult < 16.0 * 1024 * 1024) throw UsageError("--memory: at least 16M");
  if (!(v * mult <= 1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0)) throw UsageError("--memory: at most 1024T");
  return std::uint64_t(v * mult);
}

}  // namespace

namespace {

std::vector<double> csv_numbers(const std::string& name, const std::string& text, std::size_t count) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    try {
      out.push_back(std::stod(text.substr(start, end - start)));
    } catch (...) {
      throw UsageError("--" + name + ": cannot read '" + text + "'");
    }
    start = end + 1;
  }
  if (out.size() != count) throw UsageError("--" + name + ": expected " + std::to_string(count) + " numbers");
  return out;
}

int build_one_chunk(Args& args, const std::string& raw) {
  const auto key = args.value("key"), cube = args.value("cube"), output = args.value("output", "-o");
  const auto epsilon = args.number("epsilon", 0.0, 1e300);
  const auto halo = args.value("halo");
  const auto exterior_path = args.value("exterior");
  const int leaf_level = int(args.integer("leaf-level", 0, LodParams{}.max_level).value_or(0));
  const std::uint64_t memory = parse_size(args.value_or("memory", "1G"));
  if (!key || !cube || !output || !epsilon) throw UsageError("--chunk needs --key, --cube, --epsilon and -o");
  if (!(*epsilon > 0.0)) throw UsageError("--epsilon must be positive");
  (void)args.finish();
  const auto k = csv_numbers("key", *key, 4);
  const auto c = csv_numbers("cube", *cube, 4);
  const double cells = std::ldexp(1.0, int(std::clamp(k[0], 0.0, 30.0)));
  bool key_ok = k[0] == std::floor(k[0]) && k[0] >= 0 && k[0] <= LodParams{}.max_level;
  for (int i = 1; i < 4; ++i) key_ok = key_ok && k[i] == std::floor(k[i]) && k[i] >= 0 && k[i] < cells;
  if (!key_ok) throw UsageError("--key: expected L,X,Y,Z with whole L in 0.." + std::to_string(LodParams{}.max_level) +
                                " and 0 <= X,Y,Z < 2^L");
  if (!(c[3] > 0.0) || !std::isfinite(c[0] + c[1] + c[2] + c[3])) throw UsageError("--cube: finite origin, size > 0");
  const NodeKey node{std::uint8_t(k[0]), std::uint32_t(k[1]), std::uint32_t(k[2]), std::uint32_t(k[3])};
  // The raw records are in the cube's own frame (positions minus OX,OY,OZ), as the full build writes them.
  const StoreCube store_cube{glm::dvec3(0.0), c[3]};
  LodParams lod;
  lod.epsilon = *epsilon;
  lod.leaf_max = std::min<std::size_t>(lod.leaf_max, chunk_capacity(memory));  // as build_store does
  lod.leaf_level = leaf_level;
  auto load = [](const std::string& path) {
    const std::vector<std::uint8_t> bytes = read_file_bytes(path);
    return decode_raw_points(bytes.data(), bytes.size());
  };
  const ExteriorGrid exterior =
      exterior_path ? ExteriorGrid::decode(read_file_bytes(*exterior_path), *exterior_path) : ExteriorGrid{};
  const ChunkResult r = build_chunk(load(raw), halo ? load(*halo) : PointSet{}, node, store_cube, lod, 1, exterior);
  const std::filesystem::path out(*output);
  write_chunk_result(out.parent_path().empty() ? "." : out.parent_path().string(), out.filename().string(), r);
  nlohmann::ordered_json line;
  line["chunk"] = node.name();
  line["nodes"] = r.nodes.size();
  line["payload_bytes"] = r.payload.size();
  std::puts(json_text(line).c_str());
  return 0;
}

}  // namespace

int cmd_build(Args& args) {
  if (args.help()) {
    std::fputs(kBuildHelp, stdout);
    return 0;
  }
  if (const auto raw = args.value("chunk")) return build_one_chunk(args, *raw);
  BuildOptions o;
  const auto output = args.value("output", "-o");
  if (const auto m = args.value("memory")) o.memory_bytes = parse_size(*m);
  o.threads = int(args.integer("threads", 1, 1024).value_or(0));
  o.epsilon = args.number_or_word("epsilon", "auto", 0.0, 1e300);
  if (o.epsilon && !(*o.epsilon > 0.0)) throw UsageError("--epsilon must be positive");
  o.crease_angle_deg = args.number_or_word("crease-angle", "auto", 0.0, 180.0);
  o.resume = args.flag("resume");
  o.force = args.flag("force");
  o.sampling.samples = std::uint64_t(args.integer("samples", 1, 1ll << 40).value_or(100000));
  const bool quiet = args.flag("quiet");
  o.inputs = args.finish();
  if (o.inputs.empty()) throw UsageError("expected at least one INPUT");
  if (!output) throw UsageError("-o STORE is required");
  o.output = *output;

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
    return exit_status_for_signal(stop.signal());
  }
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

int cmd_info(Args& args) {
  if (args.help()) {
    std::fputs("usage: phongsplat info STORE\n\nPrints levels, nodes and splats per level, bytes per splat, bounds "
               "and build parameters of a store (JSON).\n", stdout);
    return 0;
  }
  const auto in = args.finish();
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

int cmd_export(Args& args) {
  if (args.help()) {
    std::fputs("usage: phongsplat export STORE --level L -o OUT.ply\n\nWrites the cut at depth L (the nodes at "
               "depth L plus the leaves above it, a complete surface) as a splat PLY; --level finest writes all "
               "leaves.\n", stdout);
    return 0;
  }
  const auto output = args.value("output", "-o");
  const std::string level = args.value_or("level", "finest");
  const auto in = args.finish();
  if (in.size() != 1) throw UsageError("expected exactly one STORE");
  if (!output) throw UsageError("-o OUT.ply is required");
  const Store store(in[0]);
  int l = -1;
  if (level != "finest") {
    try {
      l = std::stoi(level);
    } catch (...) {
      throw UsageError("--level: expected a depth or 'finest', got '" + level + "'");
    }
    if (l < 0 || l > store.depth()) throw UsageError("--level: the store's depths are 0.." + std::to_string(store.depth()));
  }
  const std::vector<Splat> splats = store.read_cut(l);
  write_splat_ply(*output, splats);
  nlohmann::ordered_json line;
  line["store"] = in[0];
  line["level"] = level;
  line["nodes"] = store.cut(l).size();
  line["splats"] = splats.size();
  std::puts(json_text(line).c_str());
  return 0;
}

}  // namespace ps::app
