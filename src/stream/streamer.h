// The streaming runtime's frame loop without GL: select the wanted cut, load payloads into the host
// cache, plan uploads into the GPU pool under the budgets, evict what the cut no longer needs, and say
// what to draw. render/stream_renderer.h carries out a FramePlan with GL.
//
// Budgets are hard in every frame: splats drawn, GPU pool bytes, bytes uploaded, host cache bytes.
// The top levels of the tree are pinned (loaded and uploaded by prime() before the first frame, never
// evicted), so a frame never has holes while detail loads. Nothing that an active (drawn) node needs is
// evicted: only nodes outside the wanted cut, which is ancestor-closed, leave the GPU.
//
// Deterministic mode models I/O instead of timing it: each frame loads exactly what its upload budget
// will upload, in priority order, and waits for it, so the same store, views and budgets give the same
// plans on every run and for any thread count. Otherwise loads run on the loader threads and a frame
// uploads only what has arrived (nothing waits for I/O), with prefetch along the camera's motion.
#pragma once

#include "stream/fade.h"
#include "stream/hierarchy.h"
#include "stream/loader.h"
#include "stream/pool_allocator.h"
#include "stream/selection.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ps::stream {

struct Budgets {
  std::uint64_t splats = 4'000'000;          ///< splats drawn per frame
  std::uint64_t gpu_bytes = 1ull << 30;      ///< splat pool on the GPU (payloads at 32 bytes a splat)
  std::uint64_t upload_bytes = 64ull << 20;  ///< bytes uploaded per frame
  std::uint64_t cache_bytes = 1ull << 30;    ///< host cache of payloads (loaded, in flight and reserved)
};

struct StreamConfig {
  Budgets budgets;
  double sse_px = 1.0;
  bool deterministic = false;
  int threads = 2;               ///< loader threads
  double prefetch_frames = 8.0;  ///< non-deterministic: also request the cut of the eye moved this many frames ahead
  int fade_frames = 4;           ///< cross-fade newly drawn children over this many frames (stream/fade.h); 0 = off
};

/// Thrown at start when a budget cannot hold even the pinned top of the tree; says which and the minimum.
class BudgetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A copy into the GPU pool: `bytes` bytes from `data` to byte `pool_offset` of the pool buffer. `data`
/// stays valid until the next call into the Streamer.
struct UploadOp {
  std::int32_t node = -1;
  std::uint64_t pool_offset = 0;
  const std::uint8_t* data = nullptr;
  std::uint64_t bytes = 0;
};

/// A block of the GPU pool at a new place (compaction when free space is fragmented): a plan with moves
/// lists every allocated block; copy each from the old buffer into a new one, then drop the old.
struct MoveOp {
  std::uint64_t from = 0, to = 0, bytes = 0;
};

struct StreamStats {
  std::uint64_t frame = 0;
  std::uint64_t splats_drawn = 0;
  std::uint32_t nodes_drawn = 0;
  std::uint64_t upload_bytes = 0;
  std::uint64_t gpu_bytes = 0;        ///< pool bytes allocated to nodes (resident or being uploaded)
  std::uint64_t resident_splats = 0;  ///< splats of fully uploaded nodes
  std::uint64_t cache_bytes = 0;      ///< host cache: loaded payloads plus reservations for reads in flight
  double max_sse_px = 0.0;
  std::uint32_t nodes_wanted = 0, nodes_missing = 0;
  std::uint32_t nodes_skipped = 0;  ///< unavailable (damaged, failed) nodes the view wanted; ancestors drawn
  std::uint32_t nodes_failed = 0;   ///< all nodes known unavailable so far
  std::uint32_t loads_cancelled = 0;
  std::uint32_t nodes_fading = 0;   ///< children cross-fading over their parents' octants
  std::uint64_t splats_fading = 0;  ///< splats of the parents' octants drawn under them (in splats_drawn)
  double ms_select = 0.0;     ///< selection and streaming bookkeeping (CPU)
  double ms_load_wait = 0.0;  ///< deterministic mode: waiting for this frame's reads
  bool complete = false;
};

struct FramePlan {
  std::vector<MoveOp> moves;  ///< before the uploads, when non-empty
  std::vector<UploadOp> uploads;
  DrawnCut cut;
  std::uint64_t pool_bytes_needed = 0;  ///< the pool buffer must hold at least this many bytes (<= gpu budget)
  StreamStats stats;
  std::vector<std::string> warnings;  ///< new problems (a node skipped), each reported once
};

class Streamer {
 public:
  /// Checks the budgets against the store (BudgetError naming the minimum) and starts the loaders.
  Streamer(const Store& store, StreamConfig config);
  ~Streamer();

  /// Loads and plans the upload of the pinned top, at most one upload budget per call. Call until it
  /// returns false, carrying out each plan's moves and uploads, before the first frame().
  bool prime(FramePlan& plan);
  /// One frame for `view`.
  FramePlan frame(const StreamView& view);
  /// The same into `plan` (cleared first), reusing its storage: once warm, a frame that loads nothing
  /// allocates nothing.
  void frame(const StreamView& view, FramePlan& plan);

  /// Changes the screen-space error threshold (> 0) and the splat budget between frames (the viewer's
  /// keys); a budget below what the root needs is raised to it. Returns the splat budget now in force.
  std::uint64_t retune(double sse_px, std::uint64_t splats);

  const Hierarchy& hierarchy() const { return hierarchy_; }
  const StreamConfig& config() const { return config_; }
  /// First byte of node `n`'s payload in the pool (valid while the node is resident).
  std::uint64_t pool_offset(std::int32_t n) const { return slots_[std::size_t(n)].pool_offset * kSplatBytes; }
  bool resident(std::int32_t n) const { return slots_[std::size_t(n)].resident(hierarchy_[n]); }
  std::uint64_t pinned_bytes() const { return pinned_bytes_; }
  /// The smallest budgets this store can run with (what the BudgetError messages name).
  static Budgets minimum_budgets(const Hierarchy& h);

 private:
  struct Slot {
    bool queued = false, cached = false, failed = false, pinned = false, allocated = false;
    std::uint64_t pool_offset = 0;       ///< splats
    std::uint64_t uploaded = 0;          ///< bytes
    std::uint64_t last_wanted = 0;       ///< frame stamp
    std::uint64_t upload_stamp = ~0ull;  ///< frame whose plan reads `data` (it must stay until then)
    std::vector<std::uint8_t> data;
    bool resident(const StreamNode& n) const { return n.bytes() == 0 || (allocated && uploaded == n.bytes()); }
  };

  /// Eviction candidates of one frame in LRU order (last wanted, then index), taken from `next` on.
  struct Victims {
    std::uint64_t frame = ~0ull;
    std::vector<std::int32_t> nodes;
    std::size_t next = 0;
  };
  bool cache_evictable(std::int32_t n) const;  ///< host copy may go: resident, or not wanted, and not in this plan
  bool gpu_evictable(std::int32_t n) const;    ///< pool block may go: not pinned, not wanted, not in this plan
  Victims& victims(Victims& v, bool (Streamer::*evictable)(std::int32_t) const);
  bool make_cache_room(std::uint64_t bytes, std::int32_t for_node);
  bool allocate_gpu(std::int32_t n, FramePlan& plan);
  void evict_gpu(std::int32_t n);
  void compact_pool(FramePlan& plan);
  void fail(std::int32_t n, PayloadStatus status, FramePlan& plan);
  void accept(LoadResult&& r, FramePlan& plan);
  /// Plans up to `budget` bytes of node n's upload; returns the bytes planned (0 when it cannot start).
  std::uint64_t upload(std::int32_t n, std::uint64_t budget, FramePlan& plan);
  /// The host copies of pinned nodes that the last plan finished uploading (they are never evicted).
  void drop_uploaded_pinned();
  void finish_stats(FramePlan& plan);

  const Store& store_;
  Hierarchy hierarchy_;
  StreamConfig config_;
  std::vector<Slot> slots_;
  std::vector<std::uint8_t> prepaid_;
  std::vector<std::uint8_t> unavailable_;  ///< per node: failed or damaged (never drawn)
  std::vector<std::uint8_t> resident_;     ///< per node, this frame (valid for wanted nodes)
  // Per-frame working storage, kept so that the frame loop does not allocate.
  WantedCut wanted_, ahead_;
  SelectionScratch scratch_;
  std::vector<std::int32_t> batch_, reads_, requests_, queue_;
  std::vector<std::int32_t> pinned_;
  std::uint64_t pinned_bytes_ = 0;
  PoolAllocator pool_;
  FadeTracker fades_;
  std::uint64_t cache_used_ = 0;
  std::uint64_t resident_splats_ = 0;
  Victims cache_victims_, gpu_victims_;
  std::vector<std::int32_t> drop_after_upload_;  ///< pinned nodes whose host copy goes once uploaded
  std::uint64_t frame_ = 0;
  std::uint32_t failed_ = 0;
  bool primed_ = false;
  bool have_prev_eye_ = false;
  glm::dvec3 prev_eye_{0.0};
  std::unique_ptr<Loader> loader_;
};

}  // namespace ps::stream
