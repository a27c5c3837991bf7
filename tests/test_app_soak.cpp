// Long runs of the streaming runtime (a short version of bench_soak): a random camera walk under small
// budgets never exceeds a budget in any frame, in both I/O modes, and the memory really held (every
// operator new and delete in this process is counted, on every thread) stays within the host cache budget
// plus a fixed overhead however far the walk goes; once a still camera's cut has settled, frames allocate
// nothing, so nothing grows however long the viewer stays open.
#include "stream/streamer.h"

#include "stream_fixture.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <thread>

namespace {
std::atomic<long long> g_allocations{0};
std::atomic<long long> g_live_bytes{0};  ///< bytes held through operator new, on every thread
constexpr std::size_t kHeader = 16;      ///< keeps the block's size; malloc's alignment is kept
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n + kHeader)) {
    *static_cast<std::size_t*>(p) = n;
    g_live_bytes += (long long)n;
    return static_cast<char*>(p) + kHeader;
  }
  throw std::bad_alloc();
}
// GCC cannot see that the operator new above is malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
  if (!p) return;
  char* block = static_cast<char*>(p) - kHeader;
  g_live_bytes -= (long long)*reinterpret_cast<std::size_t*>(block);
  std::free(block);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
// Every other form that shares these blocks goes through the two above. libstdc++'s own nothrow and
// array forms call them anyway; a sanitizer runtime replaces those forms itself, and its nothrow new
// (std::stable_sort's temporary buffer) handed our delete a block it had not made (found by ASan).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new[](std::size_t n, const std::nothrow_t& tag) noexcept { return operator new(n, tag); }
void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete(p); }
#pragma GCC diagnostic pop

namespace ps {
namespace {

using stream::StreamConfig;

/// Budgets far below the store (whose payloads total `total` bytes), so that a walk must evict.
StreamConfig small_budgets(bool deterministic, std::uint64_t total) {
  StreamConfig c;
  c.deterministic = deterministic;
  c.sse_px = 0.7;
  c.budgets.splats = 20000;
  c.budgets.gpu_bytes = total / 6;
  c.budgets.upload_bytes = 48 << 10;
  c.budgets.cache_bytes = total / 16;
  return c;
}

std::uint64_t total_bytes(const stream::Hierarchy& h) {
  std::uint64_t t = 0;
  for (const stream::StreamNode& n : h.nodes()) t += n.bytes();
  return t;
}

TEST(Soak, RandomWalkNeverExceedsABudget) {
  const Store store(test::terrain_store());
  const stream::Hierarchy h(store);
  const auto walk = test::random_walk(h[h.root()].bounds, 1500, 7);
  for (bool deterministic : {true, false}) {
    StreamConfig c = small_budgets(deterministic, total_bytes(h));
    if (c.budgets.cache_bytes < h.largest_node_bytes()) c.budgets.cache_bytes = h.largest_node_bytes();
    stream::Streamer s(store, c);
    stream::FramePlan plan;
    while (s.prime(plan)) {
    }
    std::uint64_t loads = 0, evicting_frames = 0, last_gpu = 0;
    long long held_after_warmup = 0, most_held = 0;
    for (std::size_t i = 0; i < walk.size(); ++i) {
      s.frame(test::view_of(walk[i], 160, 120), plan);
      // Threaded: frames do not wait for reads, so on a loaded machine (ctest -j, a sanitizer build) the
      // walk could outrun loaders that never got a core, and stream nothing. A frame still missing nodes
      // gives them a millisecond.
      if (!deterministic && !plan.stats.complete) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (i == 100) held_after_warmup = g_live_bytes.load();
      if (i > 100) most_held = std::max(most_held, g_live_bytes.load());
      const stream::StreamStats& st = plan.stats;
      ASSERT_LE(st.splats_drawn, c.budgets.splats) << "frame " << i;
      ASSERT_LE(st.gpu_bytes, c.budgets.gpu_bytes) << "frame " << i;
      ASSERT_LE(plan.pool_bytes_needed, c.budgets.gpu_bytes) << "frame " << i;
      ASSERT_LE(st.upload_bytes, c.budgets.upload_bytes) << "frame " << i;
      ASSERT_LE(st.cache_bytes, c.budgets.cache_bytes) << "frame " << i;
      loads += !plan.uploads.empty();
      evicting_frames += st.gpu_bytes < last_gpu;
      last_gpu = st.gpu_bytes;
    }
    // Payloads evicted from the cache must give their memory back (a vector assigned {} keeps it), and a
    // node being read must not be read again before its result is taken (two buffers, one reservation):
    // past the warm-up, what the runtime holds grows by at most the cache budget, per-node working
    // storage and a fixed allowance for the loader's queues.
    const long long bound = (long long)c.budgets.cache_bytes + 64 * (long long)h.size() + (64 << 10);
    std::printf("%s: held +%lld bytes past warm-up (bound %lld: cache %llu, %zu nodes; store %llu bytes)\n",
                deterministic ? "deterministic" : "threaded", most_held - held_after_warmup, bound,
                (unsigned long long)c.budgets.cache_bytes, h.size(), (unsigned long long)total_bytes(h));
    EXPECT_LE(most_held - held_after_warmup, bound) << "memory held beyond the cache budget";
    EXPECT_GT(loads, 50u) << "the walk keeps streaming";
    EXPECT_GT(evicting_frames, 10u) << "and evicting";
  }
}

TEST(Soak, SettledFramesAllocateNothing) {
  const Store store(test::terrain_store());
  const render::Camera still = test::terrain_camera(300, 350, 160, 520, 560);
  for (bool deterministic : {true, false}) {
    stream::Streamer s(store, small_budgets(deterministic, total_bytes(stream::Hierarchy(store))));
    stream::FramePlan plan;
    while (s.prime(plan)) {
    }
    const stream::StreamView view = test::view_of(still, 320, 240);
    int settled = 0;
    for (int i = 0; i < 2000 && settled < 20; ++i) {
      s.frame(view, plan);
      const bool done = plan.stats.complete && plan.stats.upload_bytes == 0 && plan.stats.nodes_fading == 0;
      settled = done ? settled + 1 : 0;
      if (!deterministic) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let the loaders work
    }
    ASSERT_EQ(settled, 20) << "the still camera's cut settles";
    const long long before = g_allocations.load();
    for (int i = 0; i < 500; ++i) s.frame(view, plan);
    EXPECT_EQ(g_allocations.load() - before, 0) << (deterministic ? "deterministic" : "threaded")
                                                 << ": allocations in 500 settled frames";
  }
}

}  // namespace
}  // namespace ps
