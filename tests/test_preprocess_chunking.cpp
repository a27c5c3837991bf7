// The chunk plan (preprocess/chunking.h) judged by a brute force that shares no code with it: the samples
// are counted per cell of the plan's counting level by hand (the cell rule of docs/FORMAT.md, "Octree":
// key (l, x, y, z) is origin + size / 2^l * [x, x+1) x [y, y+1) x [z, z+1)), and every claim of the plan
// is checked against those counts on small random inputs: every sample in exactly one chunk, every
// counted cell under exactly one chunk, the counts right, no chunk over chunk_max, no chunk that could
// have been its parent, the leaf level as documented, and the cube around the bounds.
#include "preprocess/chunking.h"
#include "preprocess/inputs.h"

#include "geom/random.h"

#include "test_tmp.h"
#include "xyz_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace ps {
namespace {

using Cell = std::tuple<int, std::uint32_t, std::uint32_t, std::uint32_t>;  // (level, x, y, z)

Cell cell_of(const NodeKey& k) { return {int(k.level), k.x, k.y, k.z}; }

// The cell at `level` holding the local position q (the cube's own frame: positions minus its origin),
// from the definition: floor(q / (size / 2^level)) per axis, clamped into the cube.
Cell cell_at(const glm::dvec3& q, double size, int level) {
  const double side = size / double(1u << level);
  std::uint32_t c[3];
  for (int k = 0; k < 3; ++k) {
    const double i = std::floor(q[k] / side);
    c[k] = std::uint32_t(std::clamp(i, 0.0, double((1u << level) - 1)));
  }
  return {level, c[0], c[1], c[2]};
}

// Does the key `outer` hold the key `inner` (itself or a descendant)?
bool holds(const Cell& outer, const Cell& inner) {
  const auto [lo, xo, yo, zo] = outer;
  const auto [li, xi, yi, zi] = inner;
  if (lo > li) return false;
  const int shift = li - lo;
  return (xi >> shift) == xo && (yi >> shift) == yo && (zi >> shift) == zo;
}

struct Planned {
  PointSet points;
  ChunkPlan plan;
  InputScan scan;
};

Planned plan_for(const PointSet& points, const std::string& name, std::uint64_t chunk_max, std::uint64_t leaf_max) {
  Planned p;
  p.points = points;
  const std::string path = test::scratch_for_test(name + ".xyz");
  test::write_xyz(path, points);  // 17 digits: read back as the same doubles
  const InputSet inputs = expand_inputs({path}, MeshSampling{});
  p.scan = stream_inputs(inputs, [](const PointSet&) {});
  p.plan = plan_chunks(inputs, p.scan, chunk_max, leaf_max);
  return p;
}

// Every claim of the plan against the brute force. `what` names the case in failures.
void expect_plan_holds(const Planned& p, std::uint64_t chunk_max, std::uint64_t leaf_max, const std::string& what) {
  SCOPED_TRACE(what);
  const ChunkPlan& plan = p.plan;
  const StoreCube& cube = plan.cube;
  const int L = plan.count_level;
  ASSERT_GE(L, 0);
  ASSERT_LE(L, 12) << "the counting grid stops at level 12";
  ASSERT_EQ(p.scan.points, p.points.size());

  // The cube holds every sample: origin <= p < origin + size on every axis.
  std::size_t outside = 0;
  for (const glm::dvec3& x : p.points.positions)
    for (int k = 0; k < 3; ++k) outside += !(x[k] >= cube.origin[k] && x[k] < cube.origin[k] + cube.size);
  EXPECT_EQ(outside, 0u) << "samples outside the root cube";

  // The brute force: samples per counting cell, and per cell of every level above it.
  std::vector<Cell> sample_cell(p.points.size());
  std::map<Cell, std::uint64_t> count;  // every level 0..L
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    const glm::dvec3 q = p.points.positions[i] - cube.origin;  // the local frame, as the builder subtracts it
    sample_cell[i] = cell_at(q, cube.size, L);
    for (int l = 0; l <= L; ++l) ++count[cell_at(q, cube.size, l)];
  }
  std::vector<Cell> counted;  // the occupied counting cells
  for (const auto& [c, n] : count)
    if (std::get<0>(c) == L) counted.push_back(c);

  ASSERT_EQ(plan.counts.size(), plan.chunks.size());
  ASSERT_FALSE(plan.chunks.empty());
  std::vector<Cell> chunks;
  for (const NodeKey& k : plan.chunks) chunks.push_back(cell_of(k));
  // Sorted (NodeKey order: level, then Morton) and no key twice.
  for (std::size_t i = 1; i < plan.chunks.size(); ++i)
    EXPECT_TRUE(plan.chunks[i - 1] < plan.chunks[i]) << "chunks " << i - 1 << " and " << i << " out of order";
  // Disjoint: no chunk holds another.
  std::size_t nested = 0;
  for (std::size_t i = 0; i < chunks.size(); ++i)
    for (std::size_t j = 0; j < chunks.size(); ++j) nested += i != j && holds(chunks[i], chunks[j]);
  EXPECT_EQ(nested, 0u) << "chunks inside other chunks";
  for (const Cell& c : chunks) EXPECT_LE(std::get<0>(c), L) << "a chunk below the counting level";

  // Every counted cell under exactly one chunk.
  std::size_t orphan_cells = 0, shared_cells = 0;
  for (const Cell& c : counted) {
    const auto owners = std::count_if(chunks.begin(), chunks.end(), [&](const Cell& k) { return holds(k, c); });
    orphan_cells += owners == 0;
    shared_cells += owners > 1;
  }
  EXPECT_EQ(orphan_cells, 0u) << "counted cells in no chunk";
  EXPECT_EQ(shared_cells, 0u) << "counted cells in several chunks";

  // Every sample in exactly one chunk's box (the boxes worked out here), and the per-chunk counts.
  std::vector<std::uint64_t> in_chunk(chunks.size(), 0);
  std::size_t homeless = 0, doubled = 0;
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    const glm::dvec3 q = p.points.positions[i] - cube.origin;
    int owners = 0;
    for (std::size_t c = 0; c < chunks.size(); ++c) {
      const auto [l, x, y, z] = chunks[c];
      const double side = cube.size / double(1u << l);
      const glm::dvec3 lo = side * glm::dvec3(x, y, z);
      bool inside = true;
      for (int k = 0; k < 3; ++k) inside = inside && q[k] >= lo[k] && q[k] < lo[k] + side;
      if (inside) ++owners, ++in_chunk[c];
    }
    homeless += owners == 0;
    doubled += owners > 1;
  }
  EXPECT_EQ(homeless, 0u) << "samples in no chunk's box";
  EXPECT_EQ(doubled, 0u) << "samples in several chunks' boxes";
  std::uint64_t total = 0;
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    total += plan.counts[c];
    EXPECT_EQ(plan.counts[c], in_chunk[c]) << "chunk " << plan.chunks[c].name();
    EXPECT_EQ(plan.counts[c], count.count(chunks[c]) ? count.at(chunks[c]) : 0u) << plan.chunks[c].name();
    EXPECT_GT(plan.counts[c], 0u) << "an empty chunk " << plan.chunks[c].name();
    // Within the budget: no counting cell is over it (else the pass goes finer, or throws at level 12).
    EXPECT_LE(plan.counts[c], chunk_max) << "chunk " << plan.chunks[c].name();
    // As coarse as the budget allows: the parent of every chunk is over it, or it would be the chunk.
    if (std::get<0>(chunks[c]) > 0) {
      const NodeKey parent = plan.chunks[c].parent();
      EXPECT_GT(count.at(cell_of(parent)), chunk_max) << "chunk " << plan.chunks[c].name() << ": its parent fits";
    }
  }
  EXPECT_EQ(total, p.points.size());
  for (const auto& [c, n] : count)
    if (std::get<0>(c) == L) {
      EXPECT_LE(n, chunk_max) << "a counting cell over the budget";
    }

  // leaf_level (chunking.h): per counting cell, the first level at which its ancestor holds at most
  // leaf_max samples; where even the cell holds more, the counting level plus the levels it takes at a
  // quarter of the samples per level to get there; the maximum over the cells.
  int leaf_level = 0;
  for (const Cell& c : counted) {
    int l = 0;
    while (l <= L) {
      const auto [cl, x, y, z] = c;
      const int shift = L - l;
      if (count.at(Cell{l, x >> shift, y >> shift, z >> shift}) <= leaf_max) break;
      ++l;
    }
    if (l > L) {  // the cell itself holds more than leaf_max
      const std::uint64_t n = count.at(c);
      l = L;
      for (std::uint64_t cap = leaf_max; cap < n; cap *= 4) ++l;
    }
    leaf_level = std::max(leaf_level, l);
  }
  EXPECT_EQ(plan.leaf_level, leaf_level);
}

// Random inputs of a few thousand samples: uniform boxes of random aspect, dense blobs (which push the
// counting level down), a curved surface, far from the origin or near it.
PointSet random_input(SplitMix64& rng, int kind, std::size_t n) {
  PointSet p;
  const glm::dvec3 offset = rng.uniform() < 0.5 ? glm::dvec3(0.0)
                                                  : glm::dvec3(rng.uniform(-1e6, 1e6), rng.uniform(-1e3, 1e3), 0.5);
  const glm::dvec3 extent(std::exp(rng.uniform(-2, 3)), std::exp(rng.uniform(-2, 3)), std::exp(rng.uniform(-2, 3)));
  for (std::size_t i = 0; i < n; ++i) {
    glm::dvec3 x;
    if (kind == 0) {  // a box
      x = glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform()) * extent;
    } else if (kind == 1) {  // blobs: most samples in a few tight clusters, some spread out
      const int blob = int(rng.next() % 4);
      const double r = rng.uniform() < 0.8 ? 1e-3 * (blob + 1) : 1.0;
      const glm::dvec3 c(0.1 + 0.25 * blob, 0.3 * (blob % 2), 0.7 - 0.2 * blob);
      x = (c + r * glm::dvec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))) * extent;
    } else {  // a sphere's surface
      const double t = rng.uniform(0, 6.283185307179586), z = rng.uniform(-1, 1), s = std::sqrt(1 - z * z);
      x = glm::dvec3(s * std::cos(t), s * std::sin(t), z) * extent;
    }
    p.positions.push_back(x + offset);
  }
  return p;
}

TEST(Chunking, PlansOfRandomInputsAgreeWithABruteForce) {
  SplitMix64 rng(20240613);
  int refined = 0, many_chunks = 0, deep_leaves = 0;
  for (int trial = 0; trial < 36; ++trial) {
    const int kind = trial % 3;
    const std::size_t n = 300 + std::size_t(rng.next() % 3000);
    const std::uint64_t chunk_max = 20 + rng.next() % (n / 3);
    const std::uint64_t leaf_max = 5 + rng.next() % 200;
    const PointSet pts = random_input(rng, kind, n);
    const Planned p = plan_for(pts, "trial" + std::to_string(trial), chunk_max, leaf_max);
    expect_plan_holds(p, chunk_max, leaf_max,
                      "trial " + std::to_string(trial) + ": kind " + std::to_string(kind) + ", " + std::to_string(n) +
                          " samples, chunk_max " + std::to_string(chunk_max) + ", leaf_max " + std::to_string(leaf_max));
    std::cout << "trial " << trial << ": kind " << kind << ", " << n << " samples, chunk_max " << chunk_max
              << ", leaf_max " << leaf_max << ": count level " << p.plan.count_level << ", " << p.plan.chunks.size()
              << " chunks, leaf level " << p.plan.leaf_level << "\n";
    many_chunks += p.plan.chunks.size() >= 8;
    deep_leaves += p.plan.leaf_level > p.plan.count_level;
    // A plan whose chunks are not all at one level came from the top-down selection, not the grid alone.
    refined += std::any_of(p.plan.chunks.begin(), p.plan.chunks.end(),
                           [&](const NodeKey& k) { return k.level != p.plan.chunks.front().level; });
  }
  // The cases must exercise the rules: chunks merged above the counting level, many chunks, leaves
  // below the counting level.
  EXPECT_GT(refined, 5);
  EXPECT_GT(many_chunks, 5);
  EXPECT_GT(deep_leaves, 0);
}

// A budget larger than the data: one chunk, the root, holding everything.
TEST(Chunking, EverythingWithinTheBudgetIsOneChunk) {
  SplitMix64 rng(3);
  const PointSet pts = random_input(rng, 0, 500);
  const Planned p = plan_for(pts, "one", 500, 500);
  expect_plan_holds(p, 500, 500, "500 samples, chunk_max 500, leaf_max 500");
  ASSERT_EQ(p.plan.chunks.size(), 1u);
  EXPECT_EQ(p.plan.chunks[0], NodeKey{});
  EXPECT_EQ(p.plan.counts[0], 500u);
  EXPECT_EQ(p.plan.leaf_level, 0) << "the root holds at most leaf_max (exactly as many)";
}

// The leaf level's extrapolation below the counting level at its exact steps: a counting cell of
// 4 leaf_max samples needs one level more (a quarter per level), one of 4 leaf_max + 1 needs two.
TEST(Chunking, LeafLevelBelowTheCountAtExactlyAQuarterPerLevel) {
  for (const int stack : {200, 201}) {
    PointSet pts;
    for (int i = 0; i < stack; ++i) pts.positions.push_back({0.0, 0.0, 0.0});
    pts.positions.push_back({1.0, 1.0, 1.0});
    const Planned p = plan_for(pts, "stack" + std::to_string(stack), 1000, 50);
    expect_plan_holds(p, 1000, 50, std::to_string(stack) + " samples at one point");
    EXPECT_EQ(p.plan.leaf_level, p.plan.count_level + (stack == 200 ? 1 : 2)) << stack;
  }
}

// A tight blob of more than chunk_max samples inside one coarse counting cell: the count goes finer until
// no cell is over the budget, and the chunks stay within it.
TEST(Chunking, ACellOverTheBudgetMakesTheCountFiner) {
  SplitMix64 rng(8);
  PointSet pts;
  for (int i = 0; i < 400; ++i) pts.positions.push_back({rng.uniform(), rng.uniform(), rng.uniform()});
  for (int i = 0; i < 1000; ++i)  // a blob of side 1e-3
    pts.positions.push_back(glm::dvec3(0.3, 0.6, 0.2) + 1e-3 * glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform()));
  const Planned p = plan_for(pts, "blob", 100, 50);
  expect_plan_holds(p, 100, 50, "a blob of 1000 in a cube of 400, chunk_max 100");
  // The cube is a little over 1 wide. Down to level 9 its cells are wider than the blob, which then meets
  // at most 8 of them: one holds at least 125 > 100 samples, so the count must go to level 10 or finer.
  EXPECT_GE(p.plan.count_level, 10);
}

// The one case where a cell must exceed the budget: more samples than chunk_max at one point (or within
// 1/4096 of the cube). The plan refuses instead of making a chunk over the budget.
TEST(Chunking, MoreSamplesAtOnePointThanAChunkHoldsIsRefused) {
  PointSet pts;
  for (int i = 0; i < 300; ++i) pts.positions.push_back({double(i % 10), double(i / 10 % 10), 1.0});
  for (int i = 0; i < 150; ++i) pts.positions.push_back({4.25, 4.25, 1.0});
  EXPECT_THROW(plan_for(pts, "stack", 100, 50), std::runtime_error);
  const Planned p = plan_for(pts, "stack_fits", 160, 50);  // the stack of 150 fits a chunk of 160
  expect_plan_holds(p, 160, 50, "a stack of 150, chunk_max 160");
}

// cube_around (chunking.h): slightly larger than the box's longest side, holding the box, and the same
// box moved by whole units gives the same cube moved by the same amount, exactly.
TEST(Chunking, TheCubeHoldsTheBoundsAndMovesWithWholeUnits) {
  SplitMix64 rng(17);
  for (int t = 0; t < 200; ++t) {
    Bounds b;
    // Coordinates on a grid of 2^-20, so that whole-unit moves of up to 1e4 are exact.
    auto grid = [](double v) { return std::ldexp(std::round(std::ldexp(v, 20)), -20); };
    const glm::dvec3 lo(grid(rng.uniform(-1e4, 1e4)), grid(rng.uniform(-1e4, 1e4)), grid(rng.uniform(-10, 10)));
    const glm::dvec3 ext(grid(std::exp(rng.uniform(-5, 8))), grid(std::exp(rng.uniform(-5, 8))),
                         grid(std::exp(rng.uniform(-5, 8))));
    b.extend(lo);
    b.extend(lo + ext);
    const StoreCube c = cube_around(b);
    const double side = std::max({b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z});
    EXPECT_GE(c.size, side) << t;
    EXPECT_LE(c.size, side * (1.0 + 1e-5) + 1e-6) << t << ": only a little larger";
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(c.origin[k], b.min[k]) << t;
      EXPECT_GT(c.origin[k] + c.size, b.max[k]) << t;
    }
    const glm::dvec3 shift(double(std::int64_t(rng.next() % 20001) - 10000), 7.0, -3.0);
    Bounds moved;
    moved.extend(b.min + shift);
    moved.extend(b.max + shift);
    ASSERT_EQ(moved.min - shift, b.min) << t << ": the move itself rounded";
    ASSERT_EQ(moved.max - shift, b.max) << t;
    const StoreCube m = cube_around(moved);
    EXPECT_EQ(m.size, c.size) << t;
    EXPECT_EQ(m.origin - shift, c.origin) << t;
  }
}

}  // namespace
}  // namespace ps
