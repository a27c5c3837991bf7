// The preprocessor reads like its algorithm: scan -> count -> distribute -> chunks -> top -> index ->
// occupancy. Everything is written inside <output>.building/ and renamed into place at the very end.
#include "preprocess/build_store.h"

#include "io/input_error.h"
#include "io/laz.h"
#include "geom/surface_scale.h"
#include "io/json_io.h"
#include "preprocess/chunk_job.h"
#include "preprocess/chunking.h"
#include "preprocess/vdb_grids.h"

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <malloc.h>

#include "geom/sanitizers.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace ps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string chunk_name(std::size_t i) {
  return std::to_string(i);
}

// What must match for --resume to reuse a plan: the inputs (and their sizes) and every parameter.
std::string plan_signature(const InputSet& inputs, const LodParams& lod, std::uint64_t chunk_max) {
  std::ostringstream s;
  s.precision(17);
  for (const std::string& f : inputs.files) {
    std::error_code ec;
    s << f << ':' << fs::file_size(f, ec) << ':' << fs::last_write_time(f, ec).time_since_epoch().count() << ';';
  }
  s << "format=" << kStoreFormatVersion << ";frame=cube;eps=";
  if (lod.epsilon > 0.0) s << lod.epsilon;
  else s << "auto";  // measured from the chunk files, which the signature guards
  s << ";leaf=" << lod.leaf_max
    << ";grid=" << lod.rep_grid << ";lod=" << lod.lod_tolerance << ";crease=";
  if (lod.cover.crease_angle_deg >= 0.0) s << lod.cover.crease_angle_deg;
  else s << "auto";
  s << ";reduction=" << lod.reduction << ";chunk=" << chunk_max << ";samples=" << inputs.sampling.samples
    << ";density=" << inputs.sampling.density << ";seed=" << inputs.sampling.seed;
  return s.str();
}

void write_plan(const std::string& path, const ChunkPlan& plan, const InputScan& scan, const std::string& signature) {
  nlohmann::ordered_json j;
  j["signature"] = signature;
  j["cube"] = {plan.cube.origin.x, plan.cube.origin.y, plan.cube.origin.z, plan.cube.size};
  j["count_level"] = plan.count_level;
  j["leaf_level"] = plan.leaf_level;
  j["points"] = scan.points;
  j["skipped"] = scan.stats.skipped_nonfinite;
  j["bounds"] = {scan.bounds.min.x, scan.bounds.min.y, scan.bounds.min.z,
                 scan.bounds.max.x, scan.bounds.max.y, scan.bounds.max.z};
  j["chunks"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < plan.chunks.size(); ++i) {
    const NodeKey& k = plan.chunks[i];
    j["chunks"].push_back({int(k.level), k.x, k.y, k.z, plan.counts[i]});
  }
  const std::string text = json_text(j) + "\n";
  write_file_atomic(path, text.data(), text.size());
}

// The plan an earlier run wrote for the same inputs and parameters (`signature`), into `plan` and `scan`.
// False, with both untouched, when there is none: no file, another signature (an input path that is not
// valid UTF-8 is stored altered, so such builds never match and start over), or a file that does not read
// as a complete plan -- not JSON, a member missing or mistyped, a short array, a value out of range, chunk
// keys out of order or outside their level, chunk counts that do not add up to the points. The caller then
// starts over from the counting phase: a damaged plan.json costs phases 2-3 again, never a crash, and is
// never half-trusted (it was the mark that those phases completed, written after them).
bool read_plan(const std::string& path, const std::string& signature, ChunkPlan& plan, InputScan& scan) {
  if (!fs::exists(path)) return false;
  ChunkPlan p;
  InputScan s = scan;
  try {
    const nlohmann::json doc = read_json_file(path);
    const JsonField root(doc, path);
    if (root["signature"].string() != signature) return false;
    const std::vector<double> cube = root["cube"].numbers(4);
    p.cube.origin = {cube[0], cube[1], cube[2]};
    p.cube.size = cube[3];
    if (!std::isfinite(cube[0] + cube[1] + cube[2]) || !(p.cube.size > 0.0) || !std::isfinite(p.cube.size))
      root["cube"].fail("a finite origin and a finite size > 0");
    p.count_level = int(root["count_level"].whole(0, std::uint64_t(LodParams{}.max_level)));
    p.leaf_level = int(root["leaf_level"].whole(0, 64));
    s.points = root["points"].whole(1, ~0ull);
    s.stats.skipped_nonfinite = root["skipped"].whole(0, ~0ull);
    const std::vector<double> b = root["bounds"].numbers(6);
    s.bounds.min = {b[0], b[1], b[2]};
    s.bounds.max = {b[3], b[4], b[5]};
    const JsonField chunks = root["chunks"];
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < chunks.size(); ++i) {
      const JsonField c = chunks[i];
      if (c.size() != 5) c.fail("[level, x, y, z, samples]");
      const std::uint64_t level = c[0].whole(0, std::uint64_t(p.count_level)), cells = (1ull << level) - 1;
      const NodeKey key{std::uint8_t(level), std::uint32_t(c[1].whole(0, cells)), std::uint32_t(c[2].whole(0, cells)),
                        std::uint32_t(c[3].whole(0, cells))};
      if (!p.chunks.empty() && !(p.chunks.back() < key)) c.fail("a chunk key after the previous one (key order)");
      p.chunks.push_back(key);
      p.counts.push_back(c[4].whole(0, s.points - total));  // never more than the points left
      total += p.counts.back();
    }
    if (p.chunks.empty() || total != s.points)
      chunks.fail("chunks whose samples add up to \"points\" (" + std::to_string(s.points) + ")");
  } catch (const InputError&) {  // unreadable, damaged, or from another version: start over
    return false;
  }
  plan = std::move(p);
  scan = s;
  return true;
}

PointSet read_raw(const std::string& path, bool required) {
  if (!fs::exists(path)) {
    if (required) throw std::runtime_error(path + " is missing: the build directory is damaged; run without --resume");
    return {};
  }
  return read_raw_points(path);
}

// auto_epsilon's measurement: up to four chunks (the largest, then three spread by index), 5,000 probes
// each, the medians of their noise and spacing. Chunks are spatially compact at full density, so their
// neighbourhoods are the input's (a chunk's border truncates a few).
SurfaceScale chunk_surface_scale(const std::string& points_dir, const ChunkPlan& plan) {
  std::vector<std::size_t> pick = {std::size_t(std::max_element(plan.counts.begin(), plan.counts.end()) -
                                               plan.counts.begin())};
  for (std::size_t q = 1; q <= 3; ++q) {
    const std::size_t c = q * plan.chunks.size() / 4;
    if (c < plan.chunks.size() && std::find(pick.begin(), pick.end(), c) == pick.end()) pick.push_back(c);
  }
  // One chunk per task (its k-d tree build is serial): the cores measure different chunks at once, at most
  // one chunk per thread in memory, as in the chunks phase.
  std::vector<SurfaceScale> measured(pick.size());
  tbb::parallel_for(std::size_t(0), pick.size(), [&](std::size_t i) {
    PointSet chunk = read_raw(points_dir + "/" + chunk_name(pick[i]) + ".raw", true);
    drop_duplicate_positions(chunk);  // as the chunk's build does
    measured[i] = measure_surface_scale(chunk, 16, 5000);
  });
  std::vector<double> noise, spacing, angle;
  for (const SurfaceScale& s : measured) {
    if (s.probes == 0) continue;
    noise.push_back(s.noise);
    spacing.push_back(s.spacing);
    angle.push_back(s.neighbor_angle_deg);
  }
  SurfaceScale out;
  if (noise.empty()) return out;
  auto median = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  out.noise = median(noise);
  out.spacing = median(spacing);
  out.neighbor_angle_deg = median(angle);
  out.probes = noise.size();
  return out;
}

// Where a build may stop for BuildOptions::interrupt: every progress point of every phase.
struct StopCheck {
  const std::atomic<bool>* flag = nullptr;
  std::string work;
  void operator()() const {
    if (flag && flag->load(std::memory_order_relaxed)) throw BuildInterrupted(work);
  }
};

class Phase {
 public:
  Phase(const BuildProgress& p, BuildReport& r, std::string name, const StopCheck& stop)
      : p_(p), r_(r), name_(std::move(name)), stop_(stop) {
    stop_();
  }
  /// Reports progress; throws BuildInterrupted when the build was asked to stop (from any thread: the
  /// phases' workers pass exceptions on to the caller).
  void update(std::uint64_t done, std::uint64_t total) const {
    stop_();
    if (p_.update) p_.update(name_, done, total);
  }
  void finish(std::uint64_t done) {
    const double s = since(t0_);
    r_.phase_seconds.push_back({name_, s});
    if (p_.finished) p_.finished(name_, s, done);
  }

 private:
  const BuildProgress& p_;
  BuildReport& r_;
  std::string name_;
  const StopCheck& stop_;
  Clock::time_point t0_ = Clock::now();
};

// ---- Several ranks (build --mpi): what each contributes, combined in rank order on every rank ----

// The scans of every rank's block of files, as one scan of all of them (file_points in file order, as the
// blocks are contiguous and ascending).
InputScan all_ranks_scan(BuildRanks& ranks, const InputScan& mine) {
  if (ranks.size() == 1) return mine;
  RankBytes out;
  for (int k = 0; k < 3; ++k) out.f64(mine.bounds.min[k]), out.f64(mine.bounds.max[k]);
  out.u64(mine.points);
  out.u64(std::uint64_t(mine.has_normals) | std::uint64_t(mine.all_normals) << 1 | std::uint64_t(mine.has_colors) << 2);
  out.u64(mine.stats.records), out.u64(mine.stats.accepted), out.u64(mine.stats.skipped_nonfinite);
  out.u64(mine.stats.normals_invalid);
  out.u64(mine.file_points.size());
  for (const std::uint64_t n : mine.file_points) out.u64(n);
  InputScan all;
  all.has_normals = false;
  all.all_normals = true;
  for (const std::vector<std::uint8_t>& bytes : ranks.all_gather(out.take())) {
    RankBytes in(bytes);
    glm::dvec3 lo, hi;
    for (int k = 0; k < 3; ++k) lo[k] = in.f64(), hi[k] = in.f64();
    all.bounds.min = glm::min(all.bounds.min, lo);
    all.bounds.max = glm::max(all.bounds.max, hi);
    all.points += in.u64();
    const std::uint64_t flags = in.u64();
    all.has_normals |= (flags & 1) != 0;
    all.all_normals &= (flags & 2) != 0;
    all.has_colors |= (flags & 4) != 0;
    all.stats.records += in.u64(), all.stats.accepted += in.u64(), all.stats.skipped_nonfinite += in.u64();
    all.stats.normals_invalid += in.u64();
    for (std::uint64_t f = in.u64(); f > 0; --f) all.file_points.push_back(in.u64());
  }
  return all;
}

// plan_chunks' combiner: every rank's cell counts added up (and, on the first pass, occupancy united), so
// that each rank selects the same chunks from the counts of the whole input.
CountCombiner all_ranks_counts(BuildRanks& ranks) {
  if (ranks.size() == 1) return {};
  return [&ranks](SparseIntGrid& counts, OccupancyPyramid* occupancy) {
    RankBytes out;
    out.u64(counts.active_count());
    counts.for_each_active([&](const glm::ivec3& c, std::int32_t n) {
      out.u64(std::uint32_t(c.x)), out.u64(std::uint32_t(c.y)), out.u64(std::uint32_t(c.z)), out.u64(std::uint64_t(n));
    });
    const std::vector<std::uint64_t> own_words = occupancy ? occupancy->words() : std::vector<std::uint64_t>{};
    for (const std::uint64_t w : own_words) out.u64(w);
    SparseIntGrid sum(0);
    for (const std::vector<std::uint8_t>& bytes : ranks.all_gather(out.take())) {
      RankBytes in(bytes);
      for (std::uint64_t k = in.u64(); k > 0; --k) {
        glm::ivec3 c;  // one read after the other (a constructor's arguments have no order)
        for (int axis = 0; axis < 3; ++axis) c[axis] = int(std::uint32_t(in.u64()));
        sum.add(c, std::int32_t(in.u64()));
      }
      if (occupancy) {
        std::vector<std::uint64_t> words(own_words.size());
        for (std::uint64_t& w : words) w = in.u64();
        occupancy->add_words(words);
      }
    }
    counts = std::move(sum);
  };
}

// Every rank distributed its block of files into `dir`/rank-R/; each chunk's file (and halo) is their
// concatenation in rank order, which is the single-process file (records are appended in input order).
// Rank r joins the chunks c with c % ranks == r.
void join_rank_parts(BuildRanks& ranks, const std::string& dir, std::size_t chunks) {
  for (std::size_t c = std::size_t(ranks.rank()); c < chunks; c += std::size_t(ranks.size()))
    for (const char* ext : {".raw", ".halo"}) {
      const std::string name = chunk_name(c) + ext, path = dir + "/" + name;
      std::vector<std::uint8_t> joined;
      bool any = false;
      for (int r = 0; r < ranks.size(); ++r) {
        const std::string part = dir + "/rank-" + std::to_string(r) + "/" + name;
        if (!fs::exists(part)) continue;
        const std::vector<std::uint8_t> bytes = read_file_bytes(part);
        joined.insert(joined.end(), bytes.begin(), bytes.end());
        any = true;
      }
      if (any) write_file_atomic(path, joined.data(), joined.size());
    }
}

// --force replaces a store, nothing else: an -o that is an input, holds one (or the build's own work
// folder would), or exists and is neither a store (its meta.json says "phongsplat-store") nor an empty
// folder is refused before anything is deleted. A user's folder or the input itself was removed before.
void refuse_to_replace(const std::string& output, const InputSet& inputs) {
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(output), ec);
  auto within = [](const fs::path& inner, const fs::path& outer) {  // inner is outer or below it
    auto o = outer.begin(), i = inner.begin();
    for (; o != outer.end(); ++o, ++i)
      if (i == inner.end() || *i != *o) return false;
    return true;
  };
  for (const std::string& f : inputs.files) {
    std::error_code fe;
    const fs::path in = fs::weakly_canonical(fs::absolute(f), fe);
    if (!fe && !ec && (within(in, out) || within(in, fs::path(out.string() + ".building"))))
      throw std::runtime_error("-o " + output + " is or holds the input " + f +
                               ", which the build would delete: choose another store path");
  }
  if (!fs::exists(output, ec)) return;
  if (fs::is_directory(output, ec) && fs::is_empty(output, ec)) return;
  std::ifstream meta(output + "/meta.json");
  std::string head(256, '\0');
  meta.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(meta.gcount()));
  if (head.find("\"phongsplat-store\"") == std::string::npos)
    throw std::runtime_error("-o " + output + " exists and is not a phongsplat store (no meta.json of one): --force "
                             "replaces stores only; remove it yourself or choose another path");
}

}  // namespace

std::uint64_t chunk_capacity(std::uint64_t memory_bytes) {
  return std::max<std::uint64_t>(4096, memory_bytes / kConcurrentChunks / 2 / 400);
}

BuildReport build_store(const BuildOptions& options, const BuildProgress& progress) {
  BuildReport report;
  const int threads = options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  InputSet inputs = expand_inputs(options.inputs, options.sampling);
  fs::path out_path = fs::path(options.output).lexically_normal();
  if (!out_path.has_filename()) out_path = out_path.parent_path();  // "store/" -> "store"
  if (out_path.empty()) throw std::runtime_error("-o: '" + options.output + "' is not a usable store path");
  const std::string output = out_path.string();
  if (fs::exists(output) && !options.force)
    throw std::runtime_error(output + " exists; remove it or pass --force to replace it");
  refuse_to_replace(output, inputs);
  std::unique_ptr<BuildRanks> alone = options.ranks ? nullptr : single_rank();
  BuildRanks& ranks = options.ranks ? *options.ranks : *alone;
  const bool leader = ranks.leader(), several = ranks.size() > 1;
  const std::string work = output + ".building", points_dir = work + "/points", chunks_dir = work + "/chunks";
  ranks.barrier();  // every rank has looked at the output before the leader clears the work folder
  if (leader) {
    if (!options.resume) fs::remove_all(work);
    fs::create_directories(points_dir);
    fs::create_directories(chunks_dir);
  }
  ranks.barrier();
  const StopCheck stop{options.interrupt, work};
  // This rank's share of the files for the passes over the inputs (all of them for one process).
  const auto [first_file, last_file] = rank_block(inputs, ranks.rank(), ranks.size());

  // Phases 1-3: scan (bounds, epsilon), count and chunk, distribute. Reused by --resume when complete.
  const std::uint64_t chunk_max = chunk_capacity(options.memory_bytes);
  LodParams lod = options.lod;
  ChunkPlan plan;
  InputScan scan;
  // Phase 0, for LAZ inputs: each decoded once, in parallel, into an uncompressed twin that the three
  // passes read (decoding in each would cost more than their own work). A resume whose phases 1-3 are
  // complete reads the LAZ files themselves, once, in the scan.
  const std::string decoded_dir = work + "/decoded";
  if (!(options.resume && fs::exists(work + "/plan.json")) &&
      std::any_of(inputs.files.begin(), inputs.files.end(), [](const std::string& f) { return is_laz(f); })) {
    Phase phase(progress, report, "decode", stop);
    const std::uint64_t n = decode_compressed_inputs(
        inputs, decoded_dir, threads, [&](std::uint64_t d, std::uint64_t t) { phase.update(d, t); }, first_file,
        last_file);
    phase.finish(n);
  }
  {
    Phase phase(progress, report, "scan", stop);
    scan = all_ranks_scan(ranks, stream_inputs(
                                     input_block(inputs, first_file, last_file), [](const PointSet&) {},
                                     [&](std::uint64_t n) { phase.update(n, 0); }));
    phase.finish(scan.points);
  }
  if (scan.points == 0) {
    const std::string what = inputs.files.size() == 1 ? inputs.files[0] + ": holds"
                                                      : "the " + std::to_string(inputs.files.size()) + " input files hold";
    throw std::runtime_error(what + " no usable samples (no points, or none with finite coordinates)");
  }
  // The store keeps node sizes, errors and splat axes as 32-bit floats and the builder squares lengths in
  // them: a root cube beyond 1e18 units (squared 1e36, under float's 3.4e38 with room for sums) would
  // overflow into a store that does not verify. The cube is also at least 2^-50 of the farthest
  // coordinate (cube_around), so this bounds coordinates to about 1e33 as well.
  constexpr double kMaxCubeSide = 1e18;
  if (const double side = cube_around(scan.bounds).size; !(side <= kMaxCubeSide)) {
    std::ostringstream what;
    what << "the coordinates (" << scan.bounds.min.x << " " << scan.bounds.min.y << " " << scan.bounds.min.z
         << " to " << scan.bounds.max.x << " " << scan.bounds.max.y << " " << scan.bounds.max.z
         << ") need a cube of side " << side << ", more than the " << kMaxCubeSide
         << " units a store can hold (it keeps sizes in 32-bit floats): scale or shift the input";
    throw InputError(inputs.files.size() == 1 ? inputs.files[0] : std::string("the inputs"), what.str());
  }
  inputs.expected_counts = scan.file_points;  // the later passes must read the same
  inputs.expected_bounds = scan.bounds;
  const bool auto_eps = !options.epsilon;
  // Auto: measured after distribution; until then 0, which the plan's signature records as "auto".
  lod.epsilon = options.epsilon.value_or(0.0);
  report.epsilon_source = auto_eps ? "auto" : "given";
  const bool auto_crease = !options.crease_angle_deg;
  lod.cover.crease_angle_deg = options.crease_angle_deg.value_or(-1.0);  // -1: measured with epsilon, "auto"
  report.crease_source = auto_crease ? "auto" : "given";
  if (!(lod.epsilon > 0.0) && !auto_eps) throw std::runtime_error("epsilon must be positive");
  lod.leaf_max = std::min<std::size_t>(lod.leaf_max, chunk_max);
  const bool estimates_normals = !scan.all_normals || scan.stats.normals_invalid > 0;
  const std::string signature = plan_signature(inputs, lod, chunk_max);
  const std::string plan_path = work + "/plan.json";
  report.resumed = options.resume && read_plan(plan_path, signature, plan, scan);
  const InputSet mine = input_block(inputs, first_file, last_file);  // with the expected counts
  ranks.barrier();  // every rank has read plan.json before the leader clears what it describes
  if (!report.resumed) {
    if (leader) {
      fs::remove_all(points_dir);
      fs::remove_all(chunks_dir);
      fs::create_directories(points_dir);
      fs::create_directories(chunks_dir);
    }
    ranks.barrier();
    {
      Phase phase(progress, report, "count", stop);
      plan = plan_chunks(mine, scan, chunk_max, lod.leaf_max, [&](std::uint64_t n) { phase.update(n, scan.points); },
                         all_ranks_counts(ranks));
      phase.finish(scan.points);
    }
    {
      Phase phase(progress, report, "distribute", stop);
      // Each chunk's halo: kHaloSpacings of its own sample spacing (its side over the root of its count, a
      // surface crossing it), at most 1/8 counting cell. Wide enough for the 16 nearest neighbours of its
      // border samples (2.3 spacings on a uniformly sampled surface, so 3.5x sparser samples still find
      // theirs) and for the leaves' covers to see the surface go on past the chunk's faces, so that no
      // boundary clip lines go there (they look 1.5 splat radii out; a leaf splat at the default
      // tolerance spans 2-3 spacings). The halo was 1/8 counting cell for inputs without normals: 61% of
      // the samples again on the 2M terrain, each estimated and searched, for neighbours 40 spacings out.
      constexpr double kHaloSpacings = 4.0;
      const double cell = plan.cube.size / double(1ull << plan.count_level);
      std::vector<double> halo(plan.chunks.size(), 0.0);
      for (std::size_t c = 0; c < plan.chunks.size(); ++c)
        if (plan.counts[c] > 0) {
          const double side = plan.cube.size / double(1ull << plan.chunks[c].level);
          halo[c] = std::min(kHaloSpacings * side / std::sqrt(double(plan.counts[c])), cell / 8.0);
        }
      const std::string rank_dir = several ? points_dir + "/rank-" + std::to_string(ranks.rank()) : points_dir;
      fs::create_directories(rank_dir);
      distribute(mine, plan, rank_dir, std::size_t(options.memory_bytes / 4), halo,
                 [&](std::uint64_t n) { phase.update(n, scan.points); });
      if (several) {
        ranks.barrier();
        join_rank_parts(ranks, points_dir, plan.chunks.size());
        ranks.barrier();
        fs::remove_all(rank_dir);
      }
      phase.finish(scan.points);
    }
    if (leader) {
      const std::vector<std::uint8_t> exterior = plan.exterior.encode();
      write_file_atomic(points_dir + "/exterior.bin", exterior.data(), exterior.size());
      write_plan(plan_path, plan, scan, signature);  // last: the mark that phases 1-3 are complete
      fs::remove_all(decoded_dir);  // the twins' disk space back before the chunks are built
    }
    inputs.read_from.clear();
    ranks.barrier();
  } else {
    plan.exterior = ExteriorGrid::decode(read_file_bytes(points_dir + "/exterior.bin"), points_dir + "/exterior.bin");
  }
  if (auto_eps || auto_crease) {
    // The same chunk files give the same measurement, so a resumed build measures what the first run did.
    const SurfaceScale s = chunk_surface_scale(points_dir, plan);
    report.noise = s.noise, report.spacing = s.spacing, report.neighbor_angle_deg = s.neighbor_angle_deg;
    if (auto_eps) lod.epsilon = auto_epsilon(s);
    if (auto_crease) lod.cover.crease_angle_deg = auto_crease_angle(s, CoverParams{}.crease_angle_deg);
    if (!(lod.epsilon > 0.0))
      throw std::runtime_error("automatic epsilon: the samples have no spacing (all coincide?); pass --epsilon E");
  }
  report.crease_angle_deg = lod.cover.crease_angle_deg;
  report.points = scan.points;
  report.skipped = scan.stats.skipped_nonfinite;
  report.epsilon = lod.epsilon;
  report.chunks = plan.chunks.size();
  lod.leaf_level = std::min(plan.leaf_level, lod.max_level);
  // Phases 4-7 work in the cube's own frame, as the chunk files are written: the store is then the same
  // bytes for the same points moved by whole units (cube_around), and nothing is computed at 6e5 m.
  const StoreCube frame = local_frame(plan.cube);

  // Phase 4: every chunk, in parallel, each a pure function of its samples.
  {
    Phase phase(progress, report, "chunks", stop);
    std::atomic<std::uint64_t> done{0}, estimated{0};
    std::mutex error_mutex;
    std::exception_ptr error;
    // At most kConcurrentChunks chunks in memory at once: that many workers take the next chunk as they
    // become free, largest first (no pair waits for its slower half; the big ones do not start last). The
    // TBB threads also work inside each chunk. Each chunk's files depend on it alone, so the order does not
    // change a byte.
    std::vector<std::size_t> order(plan.chunks.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return plan.counts[a] > plan.counts[b]; });
    // Fewer chunks than threads leave cores idle while a chunk's upper nodes refit: refit at once there.
    const bool speculate = plan.chunks.size() < std::size_t(threads);
    // Shared by all ranks: a rank that becomes free takes the next chunk, wherever the others are.
    std::unique_ptr<BuildRanks::Counter> next = ranks.counter(order.size());
    auto worker = [&] {
      for (std::size_t at = next->next(); at < order.size(); at = next->next()) {
        {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (error) return;
        }
        const std::size_t i = order[at];
        try {
          if (!chunk_result_complete(chunks_dir, chunk_name(i))) {
            ChunkResult r = build_chunk(read_raw(points_dir + "/" + chunk_name(i) + ".raw", true),
                                        read_raw(points_dir + "/" + chunk_name(i) + ".halo", false), plan.chunks[i],
                                        frame, lod, std::uint32_t(i + 1), plan.exterior, speculate);
            estimated += r.normals_estimated;
            write_chunk_result(chunks_dir, chunk_name(i), r);
            r = ChunkResult{};
            // The chunk's buffers were freed across the threads' malloc arenas, which keep them: hand
            // them back, so that resident memory stays what the chunks in flight hold (the 10M city's
            // peak was 27% above the serial builder's without this).
#ifndef PHONGSPLAT_SANITIZED  // a sanitizer owns the heap: glibc's arenas, which malloc_trim walks, are
            malloc_trim(0);       // not it (under ASan it crashed there, SEGV in mtrim, in a resumed build)
#endif
          } else if (estimates_normals) {  // finished by an earlier run: count what it estimated
            const PointSet own = read_raw(points_dir + "/" + chunk_name(i) + ".raw", true);
            estimated += std::uint64_t(std::count(own.normals.begin(), own.normals.end(), glm::vec3(0.0f)));
          }
          phase.update(done += plan.counts[i], scan.points);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      }
    };
    std::vector<std::thread> workers;
    const std::size_t count = std::min<std::size_t>({kConcurrentChunks, std::size_t(threads), order.size()});
    for (std::size_t w = 1; w < count; ++w) workers.emplace_back(worker);
    worker();  // this thread is one of them
    for (std::thread& t : workers) t.join();
    next.reset();  // collective: every rank's chunks are done
    if (error) std::rethrow_exception(error);
    report.normals_estimated = estimated;
    if (several) {  // the ranks' counts added up
      RankBytes out;
      out.u64(estimated);
      report.normals_estimated = 0;
      for (const std::vector<std::uint8_t>& bytes : ranks.all_gather(out.take())) {
        RankBytes in(bytes);
        report.normals_estimated += in.u64();
      }
    }
    phase.finish(scan.points);
  }
  if (!leader) {  // the levels above the chunks, the index and the store are the leader's
    ranks.barrier();  // returns once the leader has renamed the store (or the job is aborted)
    return report;
  }

  // Phase 5: the levels above the chunks, fitted over the chunk roots' representatives.
  std::vector<NodeRecord> records;
  {
    Phase phase(progress, report, "top", stop);
    Terminals roots;
    for (std::size_t i = 0; i < plan.chunks.size(); ++i) {
      std::vector<NodeRecord> nodes = read_chunk_nodes(chunks_dir, chunk_name(i), frame);
      for (NodeRecord& r : nodes) r.file = std::uint32_t(i + 1);  // also for chunks built by `build --chunk`
      records.insert(records.end(), nodes.begin(), nodes.end());
      roots[plan.chunks[i]] = [&, i] { return read_chunk_root(chunks_dir, chunk_name(i), frame, lod); };
    }
    std::vector<std::uint8_t> payload;
    if (!(plan.chunks.size() == 1 && plan.chunks[0].level == 0)) {
      // Nothing else runs beside the levels above the chunks: their refits may as well run at once.
      const SubtreeOutput top = build_subtree(frame, NodeKey{}, PointSet{}, lod, &roots, {}, false, true);
      encode_nodes(top.nodes, frame, 0, records, payload);
    }
    write_file_atomic(chunks_dir + "/top.bin", payload.data(), payload.size());
    phase.finish(records.size());
  }

  // Phase 6: the hierarchy, in key order.
  std::sort(records.begin(), records.end(), [](const NodeRecord& a, const NodeRecord& b) { return a.key < b.key; });
  int deepest = 0;
  std::map<NodeKey, std::int32_t> leaf_index;
  std::map<int, LevelSummary> levels;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    LevelSummary& l = levels[r.key.level];
    l.level = r.key.level;
    ++l.nodes;
    l.splats += r.splat_count;
    report.splats += r.splat_count;
    if (r.is_leaf()) {
      ++l.leaves;
      leaf_index[r.key] = std::int32_t(i);
      deepest = std::max(deepest, int(r.key.level));
    }
  }
  for (const auto& [level, summary] : levels) report.levels.push_back(summary);
  report.nodes = records.size();
  write_hierarchy(work + "/hierarchy.bin", records, frame);  // bounds relative to node boxes: frame-free

  // Phase 7: the occupancy grid at 4 voxels per side of the deepest leaf, each voxel naming its leaf. Its
  // memory grows with the surface area over the voxel size squared, so it stays coarse.
  const int voxel_level = std::min(deepest + 2, 21);
  FileDigest occupancy_digest;
  {
    Phase phase(progress, report, "occupancy", stop);
    SparseIntGrid occupancy(-1);
    std::uint64_t done = 0;
    std::vector<std::int32_t> leaf_of;
    std::vector<NodeKey> voxel_of;
    for (std::size_t i = 0; i < plan.chunks.size(); ++i) {
      const PointSet pts = read_raw(points_dir + "/" + chunk_name(i) + ".raw", true);
      // The lookups in parallel, the grid written in sample order (a voxel shared by two leaves keeps the
      // later sample's, as a serial pass does).
      leaf_of.assign(pts.size(), -1);
      voxel_of.resize(pts.size());
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 16384), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const glm::dvec3& p = pts.positions[k];
          for (int l = plan.chunks[i].level; l <= deepest && leaf_of[k] < 0; ++l) {
            const auto it = leaf_index.find(frame.key_at(p, l));
            if (it != leaf_index.end()) leaf_of[k] = it->second;
          }
          voxel_of[k] = frame.key_at(p, voxel_level);
        }
      });
      for (std::size_t k = 0; k < pts.size(); ++k) {
        if (leaf_of[k] < 0) throw std::logic_error("a sample in no leaf of its chunk");
        const NodeKey& v = voxel_of[k];
        occupancy.set({int(v.x), int(v.y), int(v.z)}, leaf_of[k]);
      }
      phase.update(done += pts.size(), scan.points);
    }
    occupancy_digest = occupancy.write(work + "/occupancy.vdb", "occupancy", plan.cube.size / double(1ull << voxel_level),
                    plan.cube.origin);
    phase.finish(done);
  }

  // meta.json last, then drop the intermediates and rename the finished store into place.
  {
    nlohmann::ordered_json m;
    m["format"] = "phongsplat-store";
    m["format_version"] = kStoreFormatVersion;
    m["bounds"]["min"] = {scan.bounds.min.x, scan.bounds.min.y, scan.bounds.min.z};
    m["bounds"]["max"] = {scan.bounds.max.x, scan.bounds.max.y, scan.bounds.max.z};
    m["cube"]["origin"] = {plan.cube.origin.x, plan.cube.origin.y, plan.cube.origin.z};
    m["cube"]["size"] = plan.cube.size;
    nlohmann::ordered_json& counts = m["counts"];
    counts["points"] = scan.points;
    counts["skipped"] = report.skipped;
    counts["chunks"] = report.chunks;
    counts["nodes"] = report.nodes;
    counts["splats"] = report.splats;
    m["bytes_per_splat"] = 32;
    m["occupancy"]["bytes"] = occupancy_digest.bytes;
    m["occupancy"]["crc32"] = occupancy_digest.crc32;
    nlohmann::ordered_json& p = m["parameters"];
    p["epsilon"] = lod.epsilon;
    p["epsilon_source"] = report.epsilon_source;
    p["noise"] = report.noise;
    p["spacing"] = report.spacing;
    p["lod_tolerance"] = lod.lod_tolerance;
    p["leaf_max"] = lod.leaf_max;
    p["leaf_level"] = lod.leaf_level;
    p["reduction"] = lod.reduction;
    p["rep_grid"] = lod.rep_grid;
    p["crease_angle"] = lod.cover.crease_angle_deg;
    p["crease_source"] = report.crease_source;
    p["neighbor_angle_deg"] = report.neighbor_angle_deg;
    p["memory_bytes"] = options.memory_bytes;
    p["chunk_max"] = chunk_max;
    p["count_level"] = plan.count_level;
    p["occupancy_level"] = voxel_level;
    m["levels"] = nlohmann::ordered_json::array();
    for (const LevelSummary& l : report.levels) {
      nlohmann::ordered_json level;
      level["level"] = l.level;
      level["nodes"] = l.nodes;
      level["leaves"] = l.leaves;
      level["splats"] = l.splats;
      m["levels"].push_back(level);
    }
    m["inputs"] = inputs.files;
    m["seconds"] = nlohmann::ordered_json::object();
    for (const auto& [phase, seconds] : report.phase_seconds) m["seconds"][phase] = seconds;
    // One member per line, each on its line whole: people and line tools (tools/bench) read it.
    const std::string text = json_members_per_line(m);
    write_file_atomic(work + "/meta.json", text.data(), text.size());
  }
  fs::remove(plan_path);  // first: a resume must never trust chunks whose samples are being deleted
  fs::remove_all(points_dir);
  for (std::size_t i = 0; i < plan.chunks.size(); ++i) {
    fs::remove(chunks_dir + "/" + chunk_name(i) + ".nodes");
    fs::remove(chunks_dir + "/" + chunk_name(i) + ".reps");
  }
  if (options.force) fs::remove_all(output);
  // Every file was synced as it was written (write_file_atomic); the deletions above changed these two
  // folders, which must reach the device before the rename publishes the store (power loss too).
  sync_path(chunks_dir);
  sync_path(work);
  fs::rename(work, output);
  const std::string parent = fs::absolute(output).parent_path().string();
  sync_path(parent);
  ranks.barrier();  // the other ranks wait here for the store
  return report;
}

}  // namespace ps
