// `phongsplat build`: point sets of any size -> an LOD store, in bounded memory (the orchestrator; each
// phase lives in its own file: inputs, chunking, chunk_job, lod_builder, vdb_grids).
#pragma once

#include "io/point_source.h"
#include "preprocess/build_ranks.h"
#include "preprocess/lod_builder.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ps {

struct BuildOptions {
  std::vector<std::string> inputs;     ///< files or folders, any mix of formats
  std::string output;                  ///< the store directory
  std::uint64_t memory_bytes = 1ull << 30;
  int threads = 0;                     ///< 0 = all cores
  /// Leaf tolerance in input units. None (the default): from the data (geom/surface_scale.h auto_epsilon),
  /// measured on up to four chunks after distribution (the largest and three spread by index): the
  /// medians of their noise and spacing.
  std::optional<double> epsilon;
  /// Crease angle of the leaves' cover (degrees). None (the default): geom/surface_scale.h's
  /// auto_crease_angle from the same chunk measurement (40 unless the normals are noisier than that allows).
  std::optional<double> crease_angle_deg;
  bool resume = false;                 ///< reuse a previous interrupted build's finished phases and chunks
  /// When set and it becomes true (a SIGINT handler, say), the build stops at its next progress point by
  /// throwing BuildInterrupted; what it finished stays in `<output>.building` for `resume`.
  const std::atomic<bool>* interrupt = nullptr;
  bool force = false;                  ///< replace an existing store
  MeshSampling sampling;               ///< for mesh inputs
  LodParams lod;                       ///< epsilon is filled in
  /// The processes building together (`build --mpi`: every rank calls build_store with the same options;
  /// the store is the same bytes as one process makes). Null: this process alone.
  BuildRanks* ranks = nullptr;
};

/// Progress: `update(phase, done, total)` during a phase (total 0 = unknown), `finished(phase, seconds,
/// done)` at its end. Phases: decode (LAZ inputs only), scan, count, distribute, chunks, top, index, occupancy.
struct BuildProgress {
  std::function<void(const std::string&, std::uint64_t, std::uint64_t)> update;
  std::function<void(const std::string&, double, std::uint64_t)> finished;
};

struct LevelSummary {
  int level = 0;
  std::uint64_t nodes = 0, splats = 0, leaves = 0;
};

struct BuildReport {
  std::uint64_t points = 0, skipped = 0, normals_estimated = 0;
  std::uint64_t chunks = 0, nodes = 0, splats = 0;
  double epsilon = 0.0;
  std::string epsilon_source;           ///< "given" or "auto"
  double noise = 0.0, spacing = 0.0;    ///< measured (auto epsilon or crease angle only; 0 otherwise)
  double neighbor_angle_deg = 0.0;      ///< measured likewise: median angle between neighbouring normals
  double crease_angle_deg = 0.0;        ///< the leaves' crease angle
  std::string crease_source;            ///< "given" or "auto"
  std::vector<LevelSummary> levels;
  std::vector<std::pair<std::string, double>> phase_seconds;
  bool resumed = false;
};

/// Thrown by build_store when BuildOptions::interrupt was raised: nothing half-written is left (every file
/// is written atomically), no store was made, and a build with `resume` continues from what was finished.
class BuildInterrupted : public std::runtime_error {
 public:
  explicit BuildInterrupted(const std::string& work_dir)
      : std::runtime_error("interrupted; the finished work is kept in " + work_dir +
                           ": run the same command with --resume to finish"),
        work_dir_(work_dir) {}
  const std::string& work_dir() const { return work_dir_; }

 private:
  std::string work_dir_;
};

/// Builds the store into `<output>.building/` and renames it to `output` when complete, so an interrupted
/// build never leaves anything that opens as a store. With several ranks, each returns after the leader
/// (rank 0) has renamed the store; only the leader's report is complete (phase times are its own). Deterministic: equal inputs and parameters give
/// byte-identical files (meta.json aside) for any thread count. Throws InputError for bad input and
/// std::runtime_error for I/O problems or an existing output without `force`.
BuildReport build_store(const BuildOptions& options, const BuildProgress& progress = {});

/// Chunks processed at once (the other threads help inside each chunk).
inline constexpr std::size_t kConcurrentChunks = 2;

/// How many samples one chunk may hold for `memory_bytes`: half the budget for kConcurrentChunks chunks at
/// about 400 bytes per sample in flight. Independent of the thread count, so stores are too.
std::uint64_t chunk_capacity(std::uint64_t memory_bytes);

}  // namespace ps
