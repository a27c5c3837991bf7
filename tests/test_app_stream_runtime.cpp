// The streaming runtime without GL (src/stream): selection, budgets, convergence, determinism and damage,
// judged by oracles of their own: every region of the tree drawn exactly once is checked leaf by leaf
// from the drawn ranges alone; budgets against the plain numbers; determinism by comparing whole plans.
#include "stream/selection.h"
#include "stream/streamer.h"

#include "io/store_format.h"
#include "stream_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

namespace ps {
namespace {

namespace fs = std::filesystem;
using stream::Hierarchy;
using stream::StreamConfig;
using stream::Streamer;

/// Octant of splat `i` of node `n` from the node's octant counts.
int octant_of(const stream::StreamNode& n, std::uint32_t i) {
  for (int o = 0; o < 8; ++o)
    if (i < n.octant_begin(o) + n.octant_count[std::size_t(o)]) return o;
  return -1;
}

/// For every leaf whose chain of nodes meets the view's frustum: exactly one node of the chain is
/// responsible for its region (the leaf itself when active; an active ancestor whose child towards the
/// leaf is not active). And the ranges agree: an active node draws octant o exactly when its child there is
/// not active (a leaf: everything), all of the octant's splats, and inactive nodes draw nothing.
void expect_each_region_once(const Hierarchy& h, const stream::DrawnCut& cut, const stream::StreamView& view) {
  const std::set<std::int32_t> active(cut.active.begin(), cut.active.end());
  std::map<std::int32_t, std::vector<std::uint32_t>> drawn;  // node -> splats drawn per octant (leaf: [0])
  std::map<std::int32_t, float> weight;  // node -> the weight of its ordinary ranges
  for (const stream::DrawRange& r : cut.ranges)
    if (!r.blend_only) {
      EXPECT_TRUE(!weight.count(r.node) || weight[r.node] == r.weight) << "one weight per node";
      weight[r.node] = r.weight;
    }
  for (const stream::DrawRange& r : cut.ranges) {
    const stream::StreamNode& n = h[r.node];
    ASSERT_LE(r.first + r.count, n.splats);
    ASSERT_TRUE(active.count(r.node)) << "an inactive node draws";
    if (r.blend_only) {
      // A fade: exactly the parent's octant of an active child, whose weight it complements.
      const int o = octant_of(n, r.first);
      ASSERT_GE(o, 0);
      EXPECT_EQ(r.first, n.octant_begin(o));
      EXPECT_EQ(r.count, n.octant_count[std::size_t(o)]);
      const std::int32_t c = n.child[std::size_t(o)];
      ASSERT_GE(c, 0);
      EXPECT_TRUE(active.count(c));
      EXPECT_GT(r.weight, 0.0f);
      EXPECT_LT(r.weight, 1.0f);
      if (weight.count(c)) {
        EXPECT_FLOAT_EQ(r.weight + weight[c], 1.0f);
      }
      continue;
    }
    auto& per = drawn[r.node];
    per.resize(8, 0);
    for (std::uint32_t i = r.first; i < r.first + r.count; ++i) ++per[std::size_t(n.leaf ? 0 : octant_of(n, i))];
  }
  for (std::int32_t a : cut.active) {
    const stream::StreamNode& n = h[a];
    std::vector<std::uint32_t> per = drawn.count(a) ? drawn[a] : std::vector<std::uint32_t>(8, 0);
    if (n.leaf) {
      EXPECT_EQ(per[0], n.splats) << n.key.name();
      continue;
    }
    for (int o = 0; o < 8; ++o) {
      const std::int32_t c = n.child[std::size_t(o)];
      const bool refined = c >= 0 && active.count(c);
      EXPECT_EQ(per[std::size_t(o)], refined ? 0u : n.octant_count[std::size_t(o)]) << n.key.name() << " octant " << o;
    }
  }
  const stream::Frustum frustum = stream::frustum_of(view);
  std::size_t leaves = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const stream::StreamNode& leaf = h[std::int32_t(i)];
    if (!leaf.leaf) continue;
    bool chain_in_view = true;
    for (std::int32_t a = std::int32_t(i); a >= 0; a = h[a].parent)
      chain_in_view &= stream::intersects(frustum, h[a].bounds);
    if (!chain_in_view) continue;  // a node out of view is never refined into: its region is not wanted
    ++leaves;
    int count = active.count(std::int32_t(i)) ? 1 : 0;
    for (std::int32_t c = std::int32_t(i), p = leaf.parent; p >= 0; c = p, p = h[p].parent)
      if (active.count(p) && !active.count(c)) ++count;
    EXPECT_EQ(count, 1) << "leaf " << leaf.key.name() << " is covered by " << count << " nodes";
  }
  EXPECT_GT(leaves, 0u);
}

/// Payload bytes of the whole store.
std::uint64_t total_bytes(const Hierarchy& h) {
  std::uint64_t total = 0;
  for (const auto& n : h.nodes()) total += n.bytes();
  return total;
}

/// Deterministic streaming at `sse` with an upload budget of `upload_kib` KiB.
StreamConfig deterministic_config(double sse, std::uint64_t upload_kib) {
  StreamConfig c;
  c.deterministic = true;
  c.sse_px = sse;
  c.budgets.upload_bytes = upload_kib * 1024;
  return c;
}

std::vector<stream::StreamView> flight_views(int count) {
  std::vector<stream::StreamView> out;
  for (const render::Camera& c : test::terrain_flight(count)) out.push_back(test::view_of(c));
  return out;
}

TEST(StreamSelection, LooserThresholdsGiveSupersetsAndMoreSplats) {
  const Store store(test::terrain_store());
  const Hierarchy h(store);
  const std::vector<std::uint8_t> none(h.size(), 0);
  const stream::StreamView view = test::view_of(test::terrain_camera(100, 100, 150, 500, 500));
  std::set<std::int32_t> previous;
  std::uint64_t previous_splats = 0;
  for (double sse : {16.0, 8.0, 4.0, 2.0, 1.0, 0.5, 0.25}) {
    const stream::WantedCut cut = stream::select_wanted(h, view, {sse, ~0ull, ~0ull}, none);
    const std::set<std::int32_t> nodes(cut.order.begin(), cut.order.end());
    EXPECT_TRUE(std::includes(nodes.begin(), nodes.end(), previous.begin(), previous.end())) << "sse " << sse;
    EXPECT_GE(cut.splats, previous_splats) << "sse " << sse;
    std::cout << "sse " << sse << ": " << cut.order.size() << " nodes, " << cut.splats << " splats\n";
    previous = nodes;
    previous_splats = cut.splats;
  }
  EXPECT_GT(previous.size(), 20u);  // the finest threshold refines far down
  std::uint64_t previous_budget_splats = 0;
  for (std::uint64_t budget : {3000ull, 6000ull, 12000ull, 24000ull, 1000000ull}) {
    const stream::WantedCut cut = stream::select_wanted(h, view, {0.25, budget, ~0ull}, none);
    EXPECT_LE(cut.splats, budget);
    EXPECT_GE(cut.splats, previous_budget_splats);
    previous_budget_splats = cut.splats;
  }
}

TEST(StreamSelection, EveryRegionIsDrawnOnceWhateverIsResident) {
  const Store store(test::terrain_store());
  const Hierarchy h(store);
  const std::vector<std::uint8_t> none(h.size(), 0);
  const stream::StreamView view = test::view_of(test::terrain_camera(100, 100, 150, 500, 500));
  const stream::WantedCut wanted = stream::select_wanted(h, view, {0.5, ~0ull, ~0ull}, none);
  ASSERT_GT(wanted.order.size(), 20u);
  // Residency patterns: everything, the first half of the order, every third node, only the root.
  for (int pattern = 0; pattern < 4; ++pattern) {
    std::vector<std::uint8_t> resident(h.size(), 0);
    for (std::size_t k = 0; k < wanted.order.size(); ++k)
      resident[std::size_t(wanted.order[k])] =
          pattern == 0 || (pattern == 1 && k < wanted.order.size() / 2) || (pattern == 2 && k % 3 == 0) || k == 0;
    const stream::DrawnCut cut = stream::drawn_cut(h, wanted, resident, view, ~0ull);
    SCOPED_TRACE("pattern " + std::to_string(pattern));
    expect_each_region_once(h, cut, view);
    EXPECT_EQ(cut.complete, pattern == 0);
    if (pattern == 1 || pattern == 2) {  // a mixed cut: some parents draw part of their octants
      bool partial = false;
      for (std::int32_t n : cut.nodes) {
        int children_active = 0, children = 0;
        for (std::int32_t c : h[n].child)
          children += c >= 0, children_active += c >= 0 && std::count(cut.nodes.begin(), cut.nodes.end(), c);
        partial |= children_active > 0 && children_active < children;
      }
      EXPECT_TRUE(partial) << "the test wants a parent that is partly refined";
    }
  }
}

/// Runs `views` through a streamer and returns every plan's non-timing content as text.
std::string run_path(const Store& store, const StreamConfig& config, const std::vector<stream::StreamView>& views,
                     const std::function<void(const stream::FramePlan&, std::size_t)>& check = {}) {
  Streamer s(store, config);
  stream::FramePlan plan;
  std::string log;
  while (s.prime(plan))
    for (const stream::UploadOp& u : plan.uploads) log += "prime " + std::to_string(u.node) + "\n";
  for (std::size_t i = 0; i < views.size(); ++i) {
    plan = s.frame(views[i]);
    if (check) check(plan, i);
    const stream::StreamStats& st = plan.stats;
    log += "frame " + std::to_string(i) + " splats " + std::to_string(st.splats_drawn) + " up " +
           std::to_string(st.upload_bytes) + " gpu " + std::to_string(st.gpu_bytes) + " cache " +
           std::to_string(st.cache_bytes) + " wanted " + std::to_string(st.nodes_wanted) + " missing " +
           std::to_string(st.nodes_missing) + " sse " + std::to_string(st.max_sse_px) + "\n";
    for (const stream::UploadOp& u : plan.uploads)
      log += " u " + std::to_string(u.node) + "@" + std::to_string(u.pool_offset) + "+" + std::to_string(u.bytes);
    for (const stream::MoveOp& m : plan.moves) log += " m " + std::to_string(m.from) + ">" + std::to_string(m.to);
    for (const stream::DrawRange& r : plan.cut.ranges)
      log += " d " + std::to_string(r.node) + ":" + std::to_string(r.first) + "+" + std::to_string(r.count) + "@" +
             std::to_string(s.pool_offset(r.node));
    log += "\n";
  }
  return log;
}

TEST(Streamer, BudgetsHoldInEveryFrameOfAFlight) {
  const Store store(test::terrain_store());
  const Hierarchy h(store);
  std::uint64_t finest = 0;
  for (const auto& n : h.nodes()) finest += n.leaf ? n.splats : 0;
  const std::uint64_t total = total_bytes(h);
  for (bool deterministic : {true, false}) {
    StreamConfig config;
    config.deterministic = deterministic;
    config.sse_px = 0.5;
    config.budgets.splats = finest / 3;
    config.budgets.gpu_bytes = total / 3;
    config.budgets.upload_bytes = 64 * 1024;
    config.budgets.cache_bytes = std::max<std::uint64_t>(h.largest_node_bytes(), total / 5);
    const auto views = flight_views(40);
    std::uint64_t max_splats = 0, max_gpu = 0, max_up = 0, max_cache = 0;
    run_path(store, config, views, [&](const stream::FramePlan& p, std::size_t i) {
      const stream::StreamStats& st = p.stats;
      std::uint64_t uploaded = 0, drawn = 0;
      for (const stream::UploadOp& u : p.uploads) {
        uploaded += u.bytes;
        EXPECT_LE(u.pool_offset + u.bytes, config.budgets.gpu_bytes);
      }
      for (const stream::DrawRange& r : p.cut.ranges) drawn += r.count;
      EXPECT_EQ(uploaded, st.upload_bytes);
      EXPECT_EQ(drawn, st.splats_drawn);
      EXPECT_LE(st.splats_drawn, config.budgets.splats) << "frame " << i;
      EXPECT_LE(st.gpu_bytes, config.budgets.gpu_bytes) << "frame " << i;
      EXPECT_LE(p.pool_bytes_needed, config.budgets.gpu_bytes) << "frame " << i;
      EXPECT_LE(st.upload_bytes, config.budgets.upload_bytes) << "frame " << i;
      EXPECT_LE(st.cache_bytes, config.budgets.cache_bytes) << "frame " << i;
      expect_each_region_once(h, p.cut, views[i]);
      max_splats = std::max(max_splats, st.splats_drawn), max_gpu = std::max(max_gpu, st.gpu_bytes);
      max_up = std::max(max_up, st.upload_bytes), max_cache = std::max(max_cache, st.cache_bytes);
      if (!deterministic) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let loads land
    });
    std::cout << (deterministic ? "deterministic" : "threaded") << ": max splats " << max_splats << " of "
              << config.budgets.splats << ", gpu " << max_gpu << " of " << config.budgets.gpu_bytes << ", upload "
              << max_up << " of " << config.budgets.upload_bytes << ", cache " << max_cache << " of "
              << config.budgets.cache_bytes << "\n";
    EXPECT_GT(max_up, 0u);
    EXPECT_GT(max_splats, config.budgets.splats / 4);  // the budgets were actually pressed
  }
}

TEST(Streamer, BudgetsBelowTheRootAreRefusedNamingTheMinimum) {
  const Store store(test::terrain_store());
  const Hierarchy h(store);
  StreamConfig c;
  c.budgets.splats = h[0].splats - 1;
  try {
    Streamer s(store, c);
    FAIL() << "accepted a splat budget below the root's";
  } catch (const stream::BudgetError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(h[0].splats)), std::string::npos) << e.what();
  }
  c = StreamConfig{};
  c.budgets.cache_bytes = h.largest_node_bytes() - 1;
  EXPECT_THROW(Streamer(store, c), stream::BudgetError);
  c = StreamConfig{};
  c.budgets.gpu_bytes = h[0].bytes() - 1;
  EXPECT_THROW(Streamer(store, c), stream::BudgetError);
}

TEST(Streamer, DeterministicRunConvergesWithinTheUploadBound) {
  const Store store(test::terrain_store());
  const Hierarchy h(store);
  const std::uint64_t total = total_bytes(h);
  StreamConfig config = deterministic_config(0.5, 48);
  config.budgets.gpu_bytes = total;  // room for both views: the jump keeps nothing it needs from being evicted
  Streamer s(store, config);
  stream::FramePlan plan;
  while (s.prime(plan)) {
  }
  const stream::StreamView a = test::view_of(test::terrain_camera(100, 100, 80, 300, 300));
  const stream::StreamView b = test::view_of(test::terrain_camera(900, 900, 80, 700, 700));
  for (int i = 0; i < 1000 && !s.frame(a).stats.complete; ++i) {
  }
  // W: the bytes of B's wanted cut; U: the upload budget.
  const stream::WantedCut wanted_b =
      stream::select_wanted(h, b, {config.sse_px, config.budgets.splats, config.budgets.gpu_bytes - s.pinned_bytes()},
                            std::vector<std::uint8_t>(h.size(), 0));
  std::uint64_t W = 0;
  for (std::int32_t n : wanted_b.order) W += h[n].bytes();
  const std::uint64_t U = config.budgets.upload_bytes;
  int frames = 0;
  bool complete = false;
  while (!complete && frames < 1000) complete = s.frame(b).stats.complete, ++frames;
  const std::uint64_t bound = (W + U - 1) / U + 3;
  std::cout << "jump: W = " << W << " bytes, U = " << U << ", complete after " << frames << " frames (bound " << bound
            << ")\n";
  EXPECT_TRUE(complete);
  EXPECT_LE(std::uint64_t(frames), bound);
  EXPECT_GT(frames, 1);  // the jump really needed streaming
}

TEST(Streamer, DeterministicPlansAreIdenticalAcrossRunsAndThreadCounts) {
  const Store store(test::terrain_store());
  const Hierarchy h(store);
  const std::uint64_t total = total_bytes(h);
  StreamConfig config = deterministic_config(0.5, 40);
  config.budgets.gpu_bytes = total / 3;
  config.budgets.cache_bytes = std::max<std::uint64_t>(h.largest_node_bytes(), total / 6);
  const auto views = flight_views(30);
  config.threads = 1;
  const std::string one = run_path(store, config, views);
  for (int run = 0; run < 3; ++run) {
    config.threads = run == 0 ? 1 : 4;
    EXPECT_EQ(run_path(store, config, views), one) << "run " << run << " threads " << config.threads;
  }
  EXPECT_NE(one.find(" u "), std::string::npos);
}

TEST(Streamer, DamagedNodesAreSkippedAndTheirAncestorsDrawn) {
  const std::string original = test::terrain_store();
  const std::string damaged = test::scratch("stream_damaged.store");
  fs::remove_all(damaged);
  fs::copy(original, damaged, fs::copy_options::recursive);
  // Flip a byte in the payload of one deep node, and delete one chunk file.
  const Store before(damaged);
  const std::vector<NodeRecord>& nodes = before.nodes();
  std::size_t flipped = nodes.size(), deleted_file = 0;
  for (std::size_t i = nodes.size(); i-- > 0;)
    if (nodes[i].splat_count > 0 && nodes[i].file > 0) {
      if (flipped == nodes.size())
        flipped = i;
      else if (nodes[i].file != nodes[flipped].file) {
        deleted_file = nodes[i].file;
        break;
      }
    }
  ASSERT_LT(flipped, nodes.size());
  ASSERT_GT(deleted_file, 0u);
  {
    const std::string path = damaged + "/chunks/" + std::to_string(nodes[flipped].file - 1) + ".bin";
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(nodes[flipped].offset + 5));
    char c = 0;
    f.seekg(std::streamoff(nodes[flipped].offset + 5));
    f.get(c);
    f.seekp(std::streamoff(nodes[flipped].offset + 5));
    f.put(char(c ^ 0x40));
  }
  fs::remove(damaged + "/chunks/" + std::to_string(deleted_file - 1) + ".bin");
  const Store store(damaged);
  EXPECT_GT(store.damaged_nodes(), 0u);
  const Hierarchy h(store);
  StreamConfig config = deterministic_config(0.1, 64);  // wants everything in view
  config.budgets.gpu_bytes = total_bytes(h);            // pins only the top levels: the deep nodes stream
  Streamer s(store, config);
  stream::FramePlan plan;
  std::set<std::string> warnings;
  while (s.prime(plan)) warnings.insert(plan.warnings.begin(), plan.warnings.end());
  std::uint32_t skipped = 0;
  // Views over the whole terrain from above, so that both damaged nodes are wanted.
  const stream::StreamView top = test::view_of(test::terrain_camera(500, 499, 1400, 500, 500));
  for (int i = 0; i < 200; ++i) {
    plan = s.frame(top);
    warnings.insert(plan.warnings.begin(), plan.warnings.end());
    skipped = std::max(skipped, plan.stats.nodes_skipped);
    expect_each_region_once(h, plan.cut, top);
    if (plan.stats.complete && plan.stats.upload_bytes == 0) break;
  }
  EXPECT_TRUE(plan.stats.complete);
  EXPECT_GE(plan.stats.nodes_failed, store.damaged_nodes() + 1);
  EXPECT_GT(skipped, 0u);
  bool crc_reported = false;
  for (const std::string& w : warnings) crc_reported |= w.find(nodes[flipped].key.name()) != std::string::npos;
  EXPECT_TRUE(crc_reported) << "no warning names the node with the flipped byte " << nodes[flipped].key.name();
  for (const std::string& w : warnings) std::cout << "warning: " << w << "\n";
  // The flipped node is never drawn; its parent draws its octant instead (expect_each_region_once above).
  for (const stream::DrawRange& r : plan.cut.ranges) EXPECT_NE(std::size_t(r.node), flipped);
}

}  // namespace
}  // namespace ps
