#include "stream/streamer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ps::stream {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string bytes_text(std::uint64_t b) {
  return std::to_string(b) + " bytes";
}

/// Gives `v` room for `n` elements with its pages touched (resize, then clear: the capacity stays).
template <class V>
void prefault(V& v, std::size_t n) {
  v.resize(n);
  v.clear();
}

/// Frees a payload's memory: `v = {}` would assign an empty list and keep the capacity, so that evicted
/// payloads would go on holding their bytes outside the cache budget.
void release(std::vector<std::uint8_t>& v) { std::vector<std::uint8_t>().swap(v); }

}  // namespace

Budgets Streamer::minimum_budgets(const Hierarchy& h) {
  Budgets b;
  b.splats = h[h.root()].splats;
  b.gpu_bytes = h[h.root()].bytes();
  b.upload_bytes = 1;
  b.cache_bytes = h.largest_node_bytes();
  return b;
}

Streamer::Streamer(const Store& store, StreamConfig config)
    : store_(store),
      hierarchy_(store),
      config_(config),
      slots_(hierarchy_.size()),
      prepaid_(hierarchy_.size(), 0),
      pool_(config.budgets.gpu_bytes / kSplatBytes),
      fades_(hierarchy_.size(), config.fade_frames) {
  const Hierarchy& h = hierarchy_;
  const Budgets& b = config_.budgets;
  const Budgets min = minimum_budgets(h);
  if (h[h.root()].damaged)
    throw std::runtime_error(store.dir() + ": the root node is damaged (" + store.damage(0) +
                             "); nothing can be drawn");
  if (b.splats < min.splats)
    throw BudgetError("--budget-splats " + std::to_string(b.splats) + " cannot draw the root node: at least " +
                      std::to_string(min.splats) + " splats");
  if (b.gpu_bytes < min.gpu_bytes)
    throw BudgetError("--budget-gpu " + bytes_text(b.gpu_bytes) + " cannot hold the root node: at least " +
                      bytes_text(min.gpu_bytes));
  if (b.cache_bytes < min.cache_bytes)
    throw BudgetError("--budget-cache " + bytes_text(b.cache_bytes) + " cannot hold the largest node: at least " +
                      bytes_text(min.cache_bytes));
  if (b.upload_bytes < 1) throw BudgetError("--budget-upload must be at least 1 byte");
  unavailable_.assign(h.size(), 0);
  resident_.assign(h.size(), 0);
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h.nodes()[i].damaged) slots_[i].failed = true, unavailable_[i] = 1, ++failed_;
  // Pinned: whole levels from the root while they take at most a quarter of the GPU budget.
  std::uint64_t bytes = 0;
  std::size_t end = 0;
  for (int level = 0;; ++level) {
    std::size_t e = end;
    std::uint64_t add = 0;
    while (e < h.size() && h.nodes()[e].key.level == level) add += h.nodes()[e++].bytes();
    if (e == end || (level > 0 && bytes + add > b.gpu_bytes / 4)) break;
    bytes += add;
    end = e;
  }
  for (std::size_t i = 0; i < end; ++i) {
    if (slots_[i].failed) continue;
    slots_[i].pinned = true;
    prepaid_[i] = 1;
    pinned_.push_back(std::int32_t(i));
    pinned_bytes_ += h.nodes()[i].bytes();
  }
  loader_ = std::make_unique<Loader>(store, config_.threads);
  // Working storage at its largest (and touched) from the start, so that a long run never grows it.
  const std::size_t n = h.size();
  for (WantedCut* w : {&wanted_, &ahead_}) prefault(w->order, n), prefault(w->priority, n);
  prefault(scratch_.heap, 8 * n);
  scratch_.active.assign(n, 0);
  for (std::vector<std::int32_t>* v : {&batch_, &reads_, &requests_, &queue_}) prefault(*v, n);
  prefault(cache_victims_.nodes, n);
  prefault(gpu_victims_.nodes, n);
}

Streamer::~Streamer() = default;

void Streamer::fail(std::int32_t n, PayloadStatus status, FramePlan& plan) {
  Slot& s = slots_[std::size_t(n)];
  if (s.failed) return;
  s.failed = true;
  unavailable_[std::size_t(n)] = 1;
  ++failed_;
  const NodeRecord& r = store_.nodes()[std::size_t(n)];
  plan.warnings.push_back(describe(status, r, store_.payload_path(r.file)) + "; its ancestors are drawn instead");
  if (n == hierarchy_.root()) throw std::runtime_error(plan.warnings.back());
}

void Streamer::accept(LoadResult&& r, FramePlan& plan) {
  Slot& s = slots_[std::size_t(r.node)];
  s.queued = false;
  if (r.status == PayloadStatus::ok) {
    s.data = std::move(r.bytes);
    s.cached = true;
  } else {
    cache_used_ -= hierarchy_[r.node].bytes();  // the reservation
    fail(r.node, r.status, plan);
  }
}

bool Streamer::cache_evictable(std::int32_t n) const {
  const Slot& s = slots_[std::size_t(n)];
  return s.cached && s.upload_stamp != frame_ && (s.resident(hierarchy_[n]) || s.last_wanted != frame_);
}

bool Streamer::gpu_evictable(std::int32_t n) const {
  const Slot& s = slots_[std::size_t(n)];
  return s.allocated && !s.pinned && s.last_wanted != frame_ && s.upload_stamp != frame_;
}

Streamer::Victims& Streamer::victims(Victims& v, bool (Streamer::*evictable)(std::int32_t) const) {
  // Within a frame nodes only ever stop being evictable (last_wanted is stamped before any eviction, and
  // whatever is loaded, allocated or uploaded in the frame is protected by its stamps), so one list in
  // LRU order per frame serves every eviction of that frame; each entry is checked again when taken.
  if (v.frame == frame_) return v;
  v.frame = frame_;
  v.next = 0;
  v.nodes.clear();
  for (std::size_t i = 0; i < slots_.size(); ++i)
    if ((this->*evictable)(std::int32_t(i))) v.nodes.push_back(std::int32_t(i));
  std::sort(v.nodes.begin(), v.nodes.end(), [&](std::int32_t a, std::int32_t b) {
    const Slot &sa = slots_[std::size_t(a)], &sb = slots_[std::size_t(b)];
    return sa.last_wanted != sb.last_wanted ? sa.last_wanted < sb.last_wanted : a < b;
  });
  return v;
}

bool Streamer::make_cache_room(std::uint64_t bytes, std::int32_t for_node) {
  const std::uint64_t budget = config_.budgets.cache_bytes;
  if (cache_used_ + bytes <= budget) return true;
  Victims& list = victims(cache_victims_, &Streamer::cache_evictable);
  while (cache_used_ + bytes > budget && list.next < list.nodes.size()) {
    const std::int32_t v = list.nodes[list.next++];
    if (v == for_node || !cache_evictable(v)) continue;
    Slot& s = slots_[std::size_t(v)];
    if (s.allocated && !s.resident(hierarchy_[v])) evict_gpu(v);  // a partial upload cannot finish without it
    release(s.data);
    s.cached = false;
    cache_used_ -= hierarchy_[v].bytes();
  }
  return cache_used_ + bytes <= budget;
}

void Streamer::evict_gpu(std::int32_t n) {
  Slot& s = slots_[std::size_t(n)];
  const StreamNode& node = hierarchy_[n];
  if (!s.allocated) return;
  if (s.resident(node)) resident_splats_ -= node.splats;
  pool_.release(s.pool_offset, node.splats);
  s.allocated = false;
  s.uploaded = 0;
}

void Streamer::compact_pool(FramePlan& plan) {
  std::vector<std::int32_t> blocks;
  for (std::size_t i = 0; i < slots_.size(); ++i)
    if (slots_[i].allocated) blocks.push_back(std::int32_t(i));
  std::sort(blocks.begin(), blocks.end(), [&](std::int32_t a, std::int32_t b) {
    return slots_[std::size_t(a)].pool_offset < slots_[std::size_t(b)].pool_offset;
  });
  PoolAllocator fresh(pool_.capacity());
  for (std::int32_t n : blocks) {
    Slot& s = slots_[std::size_t(n)];
    const std::uint64_t size = hierarchy_[n].splats;
    const std::uint64_t to = *fresh.allocate(size);
    plan.moves.push_back({s.pool_offset * kSplatBytes, to * kSplatBytes, size * kSplatBytes});
    for (UploadOp& op : plan.uploads)
      if (op.node == n) op.pool_offset = op.pool_offset - s.pool_offset * kSplatBytes + to * kSplatBytes;
    s.pool_offset = to;
  }
  pool_ = fresh;
}

bool Streamer::allocate_gpu(std::int32_t n, FramePlan& plan) {
  const std::uint64_t size = hierarchy_[n].splats;
  if (auto at = pool_.allocate(size)) {
    slots_[std::size_t(n)].pool_offset = *at;
    slots_[std::size_t(n)].allocated = true;
    return true;
  }
  Victims& list = victims(gpu_victims_, &Streamer::gpu_evictable);
  std::optional<std::uint64_t> at;
  while (!at && list.next < list.nodes.size()) {
    const std::int32_t v = list.nodes[list.next++];
    if (!gpu_evictable(v)) continue;
    evict_gpu(v);
    at = pool_.allocate(size);
  }
  if (!at && pool_.capacity() - pool_.used() >= size) {  // enough room, but fragmented
    compact_pool(plan);
    at = pool_.allocate(size);
  }
  if (!at) return false;
  slots_[std::size_t(n)].pool_offset = *at;
  slots_[std::size_t(n)].allocated = true;
  return true;
}

std::uint64_t Streamer::upload(std::int32_t n, std::uint64_t budget, FramePlan& plan) {
  Slot& s = slots_[std::size_t(n)];
  const StreamNode& node = hierarchy_[n];
  if (!s.cached || budget == 0 || s.resident(node)) return 0;
  if (!s.allocated && !allocate_gpu(n, plan)) return 0;
  const std::uint64_t chunk = std::min(budget, node.bytes() - s.uploaded);
  plan.uploads.push_back({n, s.pool_offset * kSplatBytes + s.uploaded, s.data.data() + s.uploaded, chunk});
  s.uploaded += chunk;
  s.upload_stamp = frame_;
  plan.stats.upload_bytes += chunk;
  if (s.resident(node)) {
    resident_splats_ += node.splats;
    if (s.pinned) drop_after_upload_.push_back(n);
  }
  return chunk;
}

void Streamer::drop_uploaded_pinned() {
  for (std::int32_t n : drop_after_upload_) {
    Slot& s = slots_[std::size_t(n)];
    if (s.cached) cache_used_ -= hierarchy_[n].bytes();
    release(s.data);
    s.cached = false;
  }
  drop_after_upload_.clear();
}

bool Streamer::prime(FramePlan& plan) {
  plan = FramePlan{};
  drop_uploaded_pinned();
  ++frame_;  // a stamp of its own, so that this step's data stays until it is uploaded
  std::uint64_t budget = config_.budgets.upload_bytes;
  for (std::int32_t n : pinned_) {
    Slot& s = slots_[std::size_t(n)];
    if (s.failed || s.resident(hierarchy_[n])) continue;
    if (budget == 0) break;
    if (!s.cached) {
      if (!make_cache_room(hierarchy_[n].bytes(), n)) break;
      cache_used_ += hierarchy_[n].bytes();
      std::vector<LoadResult> r = loader_->load_and_wait({n});
      accept(std::move(r.front()), plan);
      if (s.failed) continue;
    }
    const std::uint64_t used = upload(n, budget, plan);
    if (used == 0) throw std::logic_error("pinned top does not fit the GPU pool");
    budget -= used;
  }
  plan.pool_bytes_needed = pool_.high_water() * kSplatBytes;
  finish_stats(plan);
  bool done = true;
  for (std::int32_t n : pinned_)
    done &= slots_[std::size_t(n)].failed || slots_[std::size_t(n)].resident(hierarchy_[n]);
  if (done && plan.uploads.empty()) primed_ = true;
  return !primed_;
}

std::uint64_t Streamer::retune(double sse_px, std::uint64_t splats) {
  if (!(sse_px > 0.0) || !std::isfinite(sse_px)) throw std::invalid_argument("SSE threshold must be positive");
  config_.sse_px = sse_px;
  config_.budgets.splats = std::max(splats, minimum_budgets(hierarchy_).splats);
  return config_.budgets.splats;
}

FramePlan Streamer::frame(const StreamView& view) {
  FramePlan plan;
  frame(view, plan);
  return plan;
}

void Streamer::frame(const StreamView& view, FramePlan& plan) {
  if (!primed_) throw std::logic_error("Streamer::frame before prime() finished");
  const auto t0 = std::chrono::steady_clock::now();
  plan.moves.clear();
  plan.uploads.clear();
  plan.warnings.clear();
  if (plan.cut.ranges.capacity() < 9 * slots_.size()) {  // at most 8 octant ranges and a fade range a node
    prefault(plan.uploads, slots_.size());
    prefault(plan.cut.ranges, 9 * slots_.size());
    prefault(plan.cut.nodes, slots_.size());
    prefault(plan.cut.active, slots_.size());
  }
  plan.pool_bytes_needed = 0;
  plan.stats = StreamStats{};
  drop_uploaded_pinned();
  ++frame_;
  plan.stats.frame = frame_;
  for (LoadResult& r : loader_->take_finished()) accept(std::move(r), plan);

  const Budgets& b = config_.budgets;
  SelectionParams params{config_.sse_px, b.splats, b.gpu_bytes - pinned_bytes_};
  const std::vector<std::uint8_t>& bad = unavailable_;
  select_wanted(hierarchy_, view, params, bad, &prepaid_, wanted_, scratch_);
  const WantedCut& wanted = wanted_;
  for (std::int32_t n : wanted.order) slots_[std::size_t(n)].last_wanted = frame_;

  std::uint64_t budget = b.upload_bytes;
  double wait_ms = 0.0;
  if (config_.deterministic) {
    std::size_t k = 0;
    bool stuck = false;
    while (budget > 0 && k < wanted.order.size() && !stuck) {
      // The next nodes in priority order whose remaining bytes fill this frame's upload budget.
      std::vector<std::int32_t>&batch = batch_, &reads = reads_;
      batch.clear();
      reads.clear();
      std::uint64_t sum = 0;
      while (k < wanted.order.size() && sum < budget) {
        const std::int32_t n = wanted.order[k];
        Slot& s = slots_[std::size_t(n)];
        if (s.failed || s.resident(hierarchy_[n])) {
          ++k;
          continue;
        }
        if (!s.cached) {
          if (!make_cache_room(hierarchy_[n].bytes(), n)) {
            stuck = true;  // the cache holds partial uploads that must finish first
            break;
          }
          cache_used_ += hierarchy_[n].bytes();
          s.upload_stamp = frame_;  // protect the reservation from later evictions in this batch
          reads.push_back(n);
        }
        ++k;
        batch.push_back(n);
        sum += hierarchy_[n].bytes() - s.uploaded;
      }
      const auto tw = std::chrono::steady_clock::now();
      for (LoadResult& r : loader_->load_and_wait(reads)) accept(std::move(r), plan);
      wait_ms += ms_since(tw);
      for (std::int32_t n : batch) {
        if (slots_[std::size_t(n)].failed) continue;
        const std::uint64_t used = upload(n, budget, plan);
        if (used == 0 && budget > 0) {
          stuck = true;  // no GPU room: what is left waits for evictions in later frames
          break;
        }
        budget -= used;
      }
    }
  } else {
    std::vector<std::int32_t>& requests = requests_;
    requests.clear();
    bool gpu_full = false;
    for (std::int32_t n : wanted.order) {
      Slot& s = slots_[std::size_t(n)];
      if (s.failed || s.resident(hierarchy_[n])) continue;
      if (!s.cached) {
        requests.push_back(n);
        continue;
      }
      if (budget > 0 && !gpu_full) {
        const std::uint64_t used = upload(n, budget, plan);
        gpu_full = used == 0;
        budget -= used;
      }
    }
    std::vector<std::int32_t>& queue = queue_;
    queue.clear();
    for (std::int32_t n : requests) {
      Slot& s = slots_[std::size_t(n)];
      if (!s.queued) {
        if (!make_cache_room(hierarchy_[n].bytes(), n)) break;
        cache_used_ += hierarchy_[n].bytes();
        s.queued = true;
      }
      queue.push_back(n);
    }
    // Prefetch along the camera's motion, into free cache room only.
    if (have_prev_eye_ && config_.prefetch_frames > 0.0 && view.eye != prev_eye_) {
      StreamView ahead = view;
      ahead.eye += (view.eye - prev_eye_) * config_.prefetch_frames;
      select_wanted(hierarchy_, ahead, params, bad, &prepaid_, ahead_, scratch_);
      for (std::int32_t n : ahead_.order) {
        Slot& s = slots_[std::size_t(n)];
        if (s.last_wanted == frame_ || s.failed || s.cached || s.resident(hierarchy_[n])) continue;
        if (!s.queued) {
          if (cache_used_ + hierarchy_[n].bytes() > b.cache_bytes) break;
          cache_used_ += hierarchy_[n].bytes();
          s.queued = true;
        }
        queue.push_back(n);
      }
    }
    // Requests still queued from earlier frames that are neither wanted nor prefetched are cancelled.
    for (std::int32_t n : loader_->replace_queue(queue)) {
      slots_[std::size_t(n)].queued = false;
      cache_used_ -= hierarchy_[n].bytes();
      ++plan.stats.loads_cancelled;
    }
  }
  have_prev_eye_ = true;
  prev_eye_ = view.eye;

  for (std::int32_t n : wanted.order) resident_[std::size_t(n)] = slots_[std::size_t(n)].resident(hierarchy_[n]);
  drawn_cut(hierarchy_, wanted, resident_, view, b.splats, plan.cut, scratch_);
  plan.stats.nodes_fading = fades_.apply(hierarchy_, plan.cut, frame_, b.splats);
  for (const DrawRange& r : plan.cut.ranges)
    if (r.blend_only) plan.stats.splats_fading += r.count;
  plan.pool_bytes_needed = pool_.high_water() * kSplatBytes;
  StreamStats& st = plan.stats;
  st.splats_drawn = plan.cut.splats;
  st.nodes_drawn = std::uint32_t(plan.cut.nodes.size());
  st.max_sse_px = plan.cut.max_sse_px;
  st.nodes_wanted = std::uint32_t(wanted.order.size());
  st.nodes_missing = plan.cut.nodes_missing;
  st.nodes_skipped = wanted.skipped;
  st.complete = plan.cut.complete;
  finish_stats(plan);
  st.ms_load_wait = wait_ms;
  st.ms_select = ms_since(t0) - wait_ms;
}

void Streamer::finish_stats(FramePlan& plan) {
  plan.stats.gpu_bytes = pool_.used() * kSplatBytes;
  plan.stats.resident_splats = resident_splats_;
  plan.stats.cache_bytes = cache_used_;
  plan.stats.nodes_failed = failed_;
}

}  // namespace ps::stream
