// The out-of-core LOD builder on generated inputs split into many chunks: the finest level covers every
// sample within epsilon, levels shrink, normal fields beat constant normals on every level, the occupancy
// grid agrees with the leaves, and builds are byte-identical for any thread count.
#include "preprocess/build_store.h"
#include "preprocess/chunk_job.h"
#include "preprocess/lod_builder.h"
#include "preprocess/store_verify.h"
#include "preprocess/vdb_grids.h"

#include "geom/analytic_surfaces.h"
#include "geom/kdtree.h"
#include "geom/procedural.h"
#include "io/point_source.h"
#include "io/store_reader.h"
#include "splat/field_quality.h"

#include "splat_oracle.h"
#include "test_tmp.h"
#include "xyz_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <set>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) { return test::scratch("preprocess_" + name); }

/// `count` area-weighted samples (with normals) of libcgal-demo's data/meshes/NAME.off.
PointSet cgal_mesh_samples(const std::string& name, std::uint64_t count) {
  const std::string mesh = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/" + name + ".off";
  if (!fs::exists(mesh)) throw std::runtime_error(mesh + " is missing: run tools/fetch-data.sh");
  MeshSampling sampling;
  sampling.samples = count;
  auto source = open_point_source(mesh, sampling);
  return read_all(*source);
}

using test::write_xyz;

// Every store this suite builds passes `verify` (checksums, structure, decoded splats, occupancy).
void expect_verifies(const std::string& store) {
  const VerifyReport r = verify_store(store);
  EXPECT_TRUE(r.ok()) << store << ": " << r.problems.size() << " problems, the first: "
                      << (r.problems.empty() ? "" : r.problems.front().what);
}

struct Fixture {
  PointSet samples;
  std::string input, store;
  double epsilon = 0.0;
};

// 150k torus samples, built with a 16 MiB budget: a few thousand samples per chunk, so many chunks.
const Fixture& torus_store() {
  static const Fixture f = [] {
    Fixture x;
    x.samples = sample_analytic(AnalyticSurface::torus, 150000, 77);
    x.input = tmp("torus.xyz");
    write_xyz(x.input, x.samples);
    x.store = tmp("torus.store");
    BuildOptions o;
    o.inputs = {x.input};
    o.output = x.store;
    o.memory_bytes = 16ull << 20;
    o.threads = 2;
    o.force = true;
    o.epsilon = 1e-3;
    x.epsilon = 1e-3;
    const BuildReport r = build_store(o);
    expect_verifies(o.output);
    std::cout << "torus store: " << r.chunks << " chunks, " << r.nodes << " nodes, " << r.splats << " splats\n";
    return x;
  }();
  return f;
}

// The samples that no splat covers within `epsilon`, judged by the independent oracle (splat_oracle.h:
// the paper's ellipse and clip lines from the splat's fields, not Splat::covers, which cut_coverage and
// the builder's covers use). Candidates come from k-d trees over the centres, one per power of two of the
// splats' reach (a few huge coarse splats would otherwise make every query return thousands of small ones).
std::size_t oracle_uncovered(const std::vector<Splat>& splats, const PointSet& samples, double epsilon) {
  if (splats.empty()) return samples.size();
  struct SizeClass {
    std::vector<std::size_t> splat;
    std::vector<glm::dvec3> centers;
    double reach = 0.0;
    std::unique_ptr<KdTree> tree;
  };
  std::map<int, SizeClass> classes;
  for (std::size_t i = 0; i < splats.size(); ++i) {
    const Splat& s = splats[i];
    const double reach = std::max(glm::length(glm::dvec3(s.axis_u)), glm::length(glm::dvec3(s.axis_v)));
    SizeClass& c = classes[std::ilogb(std::max(reach, 1e-300))];
    c.splat.push_back(i);
    c.centers.push_back(s.center);
    c.reach = std::max(c.reach, reach);
  }
  for (auto& [k, c] : classes) c.tree = std::make_unique<KdTree>(c.centers);
  std::vector<Neighbor> nb;
  std::size_t missing = 0;
  for (const glm::dvec3& p : samples.positions) {
    bool covered = false;
    for (auto it = classes.begin(); it != classes.end() && !covered; ++it) {
      const SizeClass& c = it->second;
      c.tree->radius(p, c.reach * (1.0 + 1e-6) + 2.0 * epsilon, nb);
      covered = std::any_of(nb.begin(), nb.end(), [&](const Neighbor& x) {
        return test::oracle_covers(splats[c.splat[x.index]], p, epsilon);
      });
    }
    missing += !covered;
  }
  return missing;
}

TEST(Build, FinestLevelCoversEverySampleWithinEpsilon) {
  const Fixture& f = torus_store();
  const Store store(f.store);
  const std::vector<Splat> finest = store.read_cut(-1);
  const CutCoverage c = cut_coverage(finest, f.samples, f.epsilon);
  const std::size_t oracle = oracle_uncovered(finest, f.samples, f.epsilon);
  std::cout << "finest level: " << finest.size() << " splats, " << c.uncovered << " samples uncovered (oracle: "
            << oracle << ")\n";
  EXPECT_EQ(c.uncovered, 0u);
  EXPECT_EQ(oracle, 0u);
}

// Every level is a complete surface (docs/FORMAT.md, "Octree": each node is fitted with the tolerance its
// record holds as geometric_error, never less than its children's): the samples are covered within the
// level's own tolerance, the largest geometric error of its cut (5% over it for the float record and the
// quantization). The finest level is fitted to every sample, so it misses none; a coarser node is fitted
// over one representative per cell of size/128 of its children's, so a sample between representatives
// near a splat's rim may miss: the suite's bound for that is 1 in 1000 samples (as
// LevelsShrinkWhereCreasesBoundFlatFaces; 2 of 150k miss on levels 0 and 1 here). Broken contracts that
// fail it (tried on lod_builder.cpp): inner nodes recording half the tolerance they were fitted with (469
// and 560 samples uncovered on levels 0 and 1), or fitted over one representative per cell of size/16
// instead of size/128 (7244 and 4953).
TEST(Build, EachLevelHasAtMostTwoFifthsOfTheSplatsBelowAndBetterThanConstantNormals) {
  const Fixture& f = torus_store();
  const Store store(f.store);
  std::vector<std::size_t> counts;
  ASSERT_GE(store.depth(), 2) << "the fixture should have coarse levels to judge";
  for (int level = 0; level <= store.depth(); ++level) {
    double err = 0.0;
    const std::vector<Splat> cut = store.read_cut(level, &err);
    counts.push_back(cut.size());
    EXPECT_GE(err, f.epsilon) << "level " << level << ": no node is fitted finer than the leaves";
    const double tolerance = std::max(err, f.epsilon) * 1.05;
    const CutCoverage c = cut_coverage(cut, f.samples, tolerance);
    const std::size_t oracle = oracle_uncovered(cut, f.samples, tolerance);
    const double deg = 180.0 / std::numbers::pi;
    std::cout << "level " << level << ": " << cut.size() << " splats, tolerance " << err << ", uncovered "
              << c.uncovered << " (oracle: " << oracle << "), RMS normal error linear " << c.rms_linear * deg
              << " deg, constant " << c.rms_constant * deg << " deg\n";
    EXPECT_LE(double(oracle), 1e-3 * double(f.samples.size())) << "level " << level << ", by the oracle";
    EXPECT_LE(double(c.uncovered), 1e-3 * double(f.samples.size())) << "level " << level << ", by cut_coverage";
    if (level == store.depth()) {
      EXPECT_EQ(oracle, 0u) << "the finest level, by the oracle";
      EXPECT_EQ(c.uncovered, 0u) << "the finest level, by cut_coverage";
    }
    if (cut.size() >= 50) {
      EXPECT_LT(3.0 * c.rms_linear, c.rms_constant) << "level " << level;
    }
  }
  for (std::size_t l = 1; l < counts.size(); ++l)
    if (counts[l - 1] >= 50) {
      EXPECT_LE(2.5 * double(counts[l - 1]), double(counts[l])) << "level " << l - 1;
    }
}

// Flat faces bounded by creases (a generated city of box buildings, the fandisk CAD part) are where
// refitting alone does not shrink a level: every face keeps at least one splat per node. The levels must
// shrink there too (LodParams::reduction), every level must stay a complete surface within its own
// geometric error, and errors must grow towards the root (what screen-space-error selection assumes).
void expect_levels_shrink(const std::string& name, const PointSet& samples) {
  const std::string input = tmp(name + ".xyz");
  write_xyz(input, samples);
  BuildOptions o;
  o.inputs = {input};
  o.output = tmp(name + ".store");
  o.memory_bytes = 16ull << 20;
  o.force = true;
  const BuildReport r = build_store(o);
  expect_verifies(o.output);
  EXPECT_GT(r.chunks, 4u);
  const Store store(o.output);
  const OverhangMeter overhang(samples);
  std::vector<std::size_t> counts;
  for (int level = 0; level <= store.depth(); ++level) {
    double err = 0.0;
    const std::vector<Splat> cut = store.read_cut(level, &err);
    counts.push_back(cut.size());
    const CutCoverage c = cut_coverage(cut, samples, err * 1.05);
    const std::size_t oracle = oracle_uncovered(cut, samples, err * 1.05);
    // The other side of the error: how much of the splats' area lies farther than it (plus the samples'
    // own gaps) from every sample. Crease-free coarse splats overhang roofs and the tile's edge unless
    // boundary clip lines cut them back (1M city, level 0: 3% of the area, 58 m at the 99th percentile
    // for a 31 m error, before them).
    const Overhang over = overhang.measure(cut, err * 1.05);
    std::cout << name << " level " << level << ": " << cut.size() << " splats, error " << err << ", uncovered "
              << c.uncovered << " (oracle: " << oracle << "), area beyond the error " << 100.0 * over.area_beyond / over.area << "%\n";
    if (level < store.depth()) {
      EXPECT_LE(over.area_beyond, 0.01 * over.area) << name << " level " << level;
    }
    if (level == store.depth()) {
      EXPECT_EQ(c.uncovered, 0u) << name << ": the finest level";
      EXPECT_EQ(oracle, 0u) << name << ": the finest level, by the oracle";
    }
    EXPECT_LE(double(c.uncovered), 1e-3 * double(samples.size())) << name << " level " << level;
    EXPECT_LE(double(oracle), 1e-3 * double(samples.size())) << name << " level " << level << ", by the oracle";
  }
  for (std::size_t l = 1; l < counts.size(); ++l)
    if (counts[l] >= 50) {
      EXPECT_LE(2.5 * double(counts[l - 1]), double(counts[l])) << name << " level " << l - 1;
    }
  for (const NodeRecord& n : store.nodes())
    for (int octant = 0; octant < 8; ++octant)
      if (n.child_mask >> octant & 1) {
        const long c = store.find(n.key.child(octant));
        ASSERT_GE(c, 0);
        EXPECT_GE(n.geometric_error, store.nodes()[std::size_t(c)].geometric_error) << n.key.name();
      }
}

TEST(Build, LevelsShrinkWhereCreasesBoundFlatFaces) {
  PointSet city;
  ProceduralSampler(ProceduralSurface::city, 3).sample(0, 300000, city);
  expect_levels_shrink("city", city);
  expect_levels_shrink("fandisk", cgal_mesh_samples("fandisk", 300000));
}

// An open box corner (libcgal-demo's patch-30.off: faces meeting at creases, open edges all round). Its
// coarse splats met one face's crease as two groups of witnesses and held the same line twice, which
// left no slot for the boundary: the root hung half-discs over the open edges, 1.25% of its area beyond
// its error (plus the samples' gap) from every sample, and 14 of the store's 117 splats with two lines
// held one side twice. Now no
// splat of any level holds two lines within 5 degrees of each other (the oracle: the angle between
// their (a, b), computed here), and the root keeps to the samples. (Its levels 1 and 2 keep 1.1% and
// 1.4% of their area beyond, and level 1 holds half of level 2's splats: flat faces that creases bound,
// as LevelsShrinkWhereCreasesBoundFlatFaces; neither changed, so neither is asserted here.)
TEST(Build, LevelsOfAnOpenBoxCornerKeepToItsEdges) {
  const PointSet samples = cgal_mesh_samples("patch-30", 100000);
  const std::string input = tmp("patch30.xyz");
  write_xyz(input, samples);
  BuildOptions o;
  o.inputs = {input};
  o.output = tmp("patch30.store");
  o.memory_bytes = 16ull << 20;
  o.force = true;
  build_store(o);
  const Store store(o.output);
  ASSERT_GE(store.depth(), 2);
  std::size_t clipped = 0, doubled = 0;
  for (const NodeRecord& n : store.nodes())
    for (const Splat& sp : store.read_splats(n)) {
      if (!sp.clip[0].active() || !sp.clip[1].active()) continue;
      ++clipped;
      const double angle = std::acos(std::clamp(
          (double(sp.clip[0].a) * sp.clip[1].a + double(sp.clip[0].b) * sp.clip[1].b) /
              std::hypot(double(sp.clip[0].a), double(sp.clip[0].b)) / std::hypot(double(sp.clip[1].a), double(sp.clip[1].b)),
          -1.0, 1.0));
      doubled += angle < 5.0 * std::numbers::pi / 180.0;
    }
  std::cout << clipped << " splats with two clip lines, " << doubled << " of them the same side twice\n";
  EXPECT_GT(clipped, 50u) << "the fixture has corners";
  EXPECT_EQ(doubled, 0u);
  double err = 0.0;
  const std::vector<Splat> root = store.read_cut(0, &err);
  const Overhang over = OverhangMeter(samples).measure(root, err * 1.05);
  std::cout << "root: " << root.size() << " splats, error " << err << ", " << 100.0 * over.area_beyond / over.area
            << "% of the area beyond\n";
  EXPECT_LE(over.area_beyond, 0.005 * over.area);
}

TEST(Build, OccupancyGridAgreesWithTheLeaves) {
  const Fixture& f = torus_store();
  const Store store(f.store);
  const SparseIntGrid occ = SparseIntGrid::read(f.store + "/occupancy.vdb", "occupancy");
  const int level = int(store.meta()["parameters"]["occupancy_level"].number());
  std::set<std::tuple<int, int, int>> voxels;
  std::size_t wrong = 0;
  for (const glm::dvec3& p : f.samples.positions) {
    const NodeKey v = store.cube().key_at(p, level);
    const glm::ivec3 c(int(v.x), int(v.y), int(v.z));
    voxels.insert({c.x, c.y, c.z});
    const std::int32_t leaf = occ.get(c);
    if (!occ.is_active(c) || leaf < 0 || std::size_t(leaf) >= store.nodes().size()) {
      ++wrong;
      continue;
    }
    const NodeRecord& n = store.nodes()[std::size_t(leaf)];
    wrong += store.find(n.key) != long(leaf);  // lookup by key agrees with the index
    const Bounds b = store.cube().box(n.key);
    const bool inside = glm::all(glm::greaterThanEqual(p, b.min)) && glm::all(glm::lessThanEqual(p, b.max));
    wrong += !n.is_leaf() || !inside;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(occ.active_count(), voxels.size()) << "a voxel is active without samples";
}

// Format version 2: every payload is grouped by child octant as its record counts them, an inner node
// holds splats only in octants that have a child, and the record's bounds hold every decoded ellipse
// (points on its rim, c + cos t axis_u + sin t axis_v) and are tight around them.
TEST(Build, PayloadsAreGroupedByOctantAndInsideTheirNodesBounds) {
  const Fixture& f = torus_store();
  const Store store(f.store);
  EXPECT_EQ(store.damaged_nodes(), 0u);
  std::size_t unsorted = 0, miscounted = 0, childless = 0, outside = 0, loose = 0, inner_splats = 0;
  for (const NodeRecord& n : store.nodes()) {
    std::vector<std::uint8_t> octants;
    const std::vector<Splat> splats = store.read_splats(n, &octants);
    std::array<std::uint32_t, 8> counts{};
    for (std::size_t i = 0; i < splats.size(); ++i) {
      ++counts[octants[i]];
      unsorted += i > 0 && octants[i] < octants[i - 1];
      if (!n.is_leaf()) {
        ++inner_splats;
        childless += !(n.child_mask >> octants[i] & 1);
      }
    }
    miscounted += counts != n.octant_count;
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const Splat& s : splats)
      for (int k = 0; k < 64; ++k) {
        const double t = 2.0 * std::numbers::pi * k / 64.0;
        const glm::dvec3 p = s.center + std::cos(t) * glm::dvec3(s.axis_u) + std::sin(t) * glm::dvec3(s.axis_v);
        outside += glm::any(glm::lessThan(p, n.bounds.min)) || glm::any(glm::greaterThan(p, n.bounds.max));
        lo = glm::min(lo, p), hi = glm::max(hi, p);
      }
    if (splats.empty()) continue;
    // 64 rim points reach within 1 - cos(pi / 64) = 0.12% of the extent; the rest is float rounding.
    double radius = 0.0;
    for (const Splat& s : splats) radius = std::max({radius, s.radius_u(), s.radius_v()});
    const double size = store.cube().size / double(1u << n.key.level);
    const double slack = 1.3e-3 * radius + 1e-6 * size;
    loose += glm::any(glm::greaterThan(lo - n.bounds.min, glm::dvec3(slack))) ||
             glm::any(glm::greaterThan(n.bounds.max - hi, glm::dvec3(slack)));
  }
  EXPECT_GT(inner_splats, 0u);
  EXPECT_EQ(unsorted, 0u);
  EXPECT_EQ(miscounted, 0u);
  EXPECT_EQ(childless, 0u) << "splats of inner nodes in octants without a child";
  EXPECT_EQ(outside, 0u) << "rim points outside their node's bounds";
  EXPECT_EQ(loose, 0u) << "bounds larger than their splats";
}

// The octant rule of an inner node, on a subtree built in core: samples on a cylinder's arc around the
// vertical edge x = y = 1/2 of the root cube, left out where x and y are both above it, so octant 3 (+x +y)
// and the upper half have no child, while coarse splats fitted across the arc centre on its chords, in
// octant 3. Each splat must be in its centre's octant where that has a child, and otherwise in the
// existing child whose cell is nearest to its centre (brute force over the cells, ties to the lowest).
TEST(Build, InnerNodeSplatsGoToTheNearestExistingChild) {
  PointSet samples;
  const double r = 0.12, a = r / std::sqrt(2.0) - 0.001;  // the arc passes 0.001 from the edge
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 40; ++j) {
      const double t = 2.0 * std::numbers::pi * (i + 0.5) / 400.0;
      const glm::dvec3 p(0.5 + a + r * std::cos(t), 0.5 + a + r * std::sin(t), 0.1 + 0.3 * (j + 0.5) / 40.0);
      if (p.x >= 0.5 && p.y >= 0.5) continue;
      samples.positions.push_back(p);
      samples.normals.push_back(glm::vec3(std::cos(t), std::sin(t), 0.0));
    }
  const StoreCube cube{{0.0, 0.0, 0.0}, 1.0};
  LodParams params;
  params.epsilon = 5e-3;
  params.leaf_max = 5000;
  params.reduction = 0.0;
  const SubtreeOutput tree = build_subtree(cube, NodeKey{}, samples, params);
  std::size_t inner = 0, reassigned = 0, wrong = 0, copied = 0;
  for (const NodeOutput& n : tree.nodes) {
    ASSERT_EQ(n.octants.size(), n.splats.size());
    EXPECT_TRUE(std::is_sorted(n.octants.begin(), n.octants.end())) << n.key.name();
    if (n.child_mask == 0) continue;
    const Bounds box = cube.box(n.key);
    const glm::dvec3 mid = box.center();
    for (std::size_t i = 0; i < n.splats.size(); ++i) {
      ++inner;
      const glm::dvec3 c = n.splats[i].center;
      const int own = int(c.x >= mid.x) | int(c.y >= mid.y) << 1 | int(c.z >= mid.z) << 2;
      int expected = own;
      if (!(n.child_mask >> own & 1)) {
        ++reassigned;
        double best = 1e300;
        for (int o = 0; o < 8; ++o) {
          if (!(n.child_mask >> o & 1)) continue;
          const Bounds b = cube.box(n.key.child(o));
          double d2 = 0.0;
          for (int k = 0; k < 3; ++k) {
            const double d = c[k] < b.min[k] ? b.min[k] - c[k] : c[k] > b.max[k] ? c[k] - b.max[k] : 0.0;
            d2 += d * d;
          }
          if (d2 < best) best = d2, expected = o;
        }
      }
      // A splat may also be copied into other octants whose samples only it covers (group_by_octant):
      // one of its occurrences is in the expected octant, each in a different octant with a child.
      int home = 0, copies = 0;
      std::uint8_t seen = 0;
      for (std::size_t j = 0; j < n.splats.size(); ++j) {
        const Splat& o = n.splats[j];
        if (o.center != c || o.axis_u != n.splats[i].axis_u || o.axis_v != n.splats[i].axis_v) continue;
        home += n.octants[j] == expected;
        copies += n.octants[j] != expected;
        wrong += (seen >> n.octants[j] & 1) || !(n.child_mask >> n.octants[j] & 1);
        seen = std::uint8_t(seen | (1u << n.octants[j]));
      }
      wrong += home != 1;
      copied += copies > 0;
    }
  }
  std::cout << inner << " splats in inner nodes, " << reassigned << " of them centred in an octant without a child, "
            << copied << " with copies in other octants\n";
  EXPECT_GT(reassigned, 0u) << "the fixture no longer exercises the rule";
  EXPECT_EQ(wrong, 0u);
}

std::map<std::string, std::vector<std::uint8_t>> files_of(const std::string& dir) {
  std::map<std::string, std::vector<std::uint8_t>> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "meta.json") {
      std::ifstream in(e.path(), std::ios::binary);
      out[fs::relative(e.path(), dir).string()] = std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
    }
  return out;
}

// build_subtree's speculative refits run the root's refits at once, uncapped, and must choose exactly
// what the one-after-another schedule chooses. On a city, whose creases keep the root's first fit over
// its budget (checked: with LodParams::reduction the root ends with fewer splats than its first fit, so
// the refits ran and decided), every node's encoded splats must be the same bytes both ways.
TEST(Build, SpeculativeRefitsChooseWhatTheSequentialScheduleChooses) {
  PointSet city;
  ProceduralSampler(ProceduralSurface::city, 7).sample(0, 40000, city);
  const Bounds box = bounds_of(city.positions);
  const glm::dvec3 extent = box.extent();
  const StoreCube cube{box.min, 1.001 * std::max({extent.x, extent.y, extent.z})};
  LodParams params;
  params.epsilon = cube.size / 1000.0;
  params.leaf_max = 4096;  // two levels of inner nodes
  auto payload = [&](const SubtreeOutput& t) {
    std::vector<NodeRecord> records;
    std::vector<std::uint8_t> bytes;
    encode_nodes(t.nodes, cube, 0, records, bytes);
    return bytes;
  };
  auto root_splats = [](const SubtreeOutput& t) {
    for (const NodeOutput& n : t.nodes)
      if (n.key == NodeKey{}) return n.splats.size();
    return std::size_t(0);
  };
  const SubtreeOutput sequential = build_subtree(cube, NodeKey{}, city, params);
  const SubtreeOutput speculative = build_subtree(cube, NodeKey{}, city, params, nullptr, {}, false, true);
  LodParams first_fit_only = params;
  first_fit_only.reduction = 0.0;
  const SubtreeOutput unrefitted = build_subtree(cube, NodeKey{}, city, first_fit_only);
  ASSERT_GT(sequential.nodes.size(), 9u);
  EXPECT_LT(root_splats(sequential), root_splats(unrefitted)) << "the root's refits did not run";
  EXPECT_EQ(root_splats(speculative), root_splats(sequential));
  EXPECT_EQ(speculative.nodes.size(), sequential.nodes.size());
  EXPECT_TRUE(payload(speculative) == payload(sequential));
}

TEST(Build, OneAndTwoThreadsGiveByteIdenticalStores) {
  const Fixture& f = torus_store();
  BuildOptions o;
  o.inputs = {f.input};
  o.output = tmp("torus_1thread.store");
  o.memory_bytes = 16ull << 20;
  o.threads = 1;
  o.force = true;
  o.epsilon = f.epsilon;
  build_store(o);
  expect_verifies(o.output);
  const auto one = files_of(o.output);
  EXPECT_EQ(one, files_of(f.store));
  EXPECT_GT(one.size(), 5u);
}

}  // namespace
}  // namespace ps

namespace ps {
namespace {

// Out-of-core normal estimation: inputs without normals, split over many chunks (halos carry the
// neighbours across chunk borders). The splats' centre normals must follow the true surface normals.
double fraction_within_10_degrees(AnalyticSurface surface, const std::string& name) {
  PointSet pts = sample_analytic(surface, 80000, 31);
  const std::string input = tmp(name + "_positions.xyz");
  {
    std::ofstream f(input);
    f.precision(17);
    for (const auto& p : pts.positions) f << p.x << ' ' << p.y << ' ' << p.z << '\n';
  }
  BuildOptions o;
  o.inputs = {input};
  o.output = tmp(name + "_positions.store");
  o.memory_bytes = 16ull << 20;
  o.force = true;
  o.epsilon = 1e-3;
  const BuildReport r = build_store(o);
  expect_verifies(o.output);
  EXPECT_EQ(r.normals_estimated, pts.size());
  EXPECT_GT(r.chunks, 4u);
  const Store store(o.output);
  std::size_t good = 0, counted = 0, oriented = 0;
  for (const Splat& s : store.read_cut(-1)) {
    const glm::dvec3 truth = analytic_normal(surface, s.center);
    if (surface == AnalyticSurface::cube) {  // sharp edges excepted: centres within 0.02 of an edge
      const glm::dvec3 a = glm::abs(s.center);
      int near_face = 0;
      for (int k = 0; k < 3; ++k) near_face += a[k] > 0.48;
      if (near_face > 1) continue;
    }
    ++counted;
    good += std::abs(glm::dot(glm::dvec3(s.normal), truth)) > std::cos(10.0 * std::numbers::pi / 180.0);
    oriented += glm::dot(glm::dvec3(s.normal), truth) > 0.0;
  }
  // A closed surface has one outside, which the exterior grid shows every chunk: the estimated normals
  // point out of it in all of them (each chunk alone guessed its own side: fandisk was 71% outward).
  EXPECT_GE(double(oriented), 0.99 * double(counted)) << name << ": splats whose normal points inwards";
  const double fraction = double(good) / double(std::max<std::size_t>(counted, 1));
  std::cout << name << ": " << 100.0 * fraction << "% of " << counted << " splats within 10 degrees, " << r.chunks
            << " chunks\n";
  return fraction;
}

TEST(Build, NormalsEstimatedOutOfCoreFollowTheSurface) {
  EXPECT_GE(fraction_within_10_degrees(AnalyticSurface::sphere, "sphere"), 0.95);
  EXPECT_GE(fraction_within_10_degrees(AnalyticSurface::cube, "cube"), 0.95);
}

TEST(Build, NormalsEstimatedOutOfCoreOnFandisk) {
  // fandisk samples stripped of their normals; the truth is the sampled (crease-aware) mesh normal of the
  // sample nearest each splat centre, and splats near a sharp edge (true normals within the splat's reach
  // differing by more than 30 degrees) are excepted.
  const PointSet truth = cgal_mesh_samples("fandisk", 80000);
  const std::string input = tmp("fandisk_positions.xyz");
  {
    std::ofstream f(input);
    f.precision(17);
    for (const auto& p : truth.positions) f << p.x << ' ' << p.y << ' ' << p.z << '\n';
  }
  BuildOptions o;
  o.inputs = {input};
  o.output = tmp("fandisk_positions.store");
  o.memory_bytes = 16ull << 20;
  o.force = true;
  const BuildReport r = build_store(o);
  expect_verifies(o.output);
  EXPECT_GT(r.chunks, 4u);
  const KdTree tree(truth.positions);
  std::vector<Neighbor> nb;
  const Store store(o.output);
  std::size_t good = 0, counted = 0, oriented = 0;
  for (const Splat& s : store.read_cut(-1)) {
    tree.radius(s.center, std::max(s.radius_u(), s.radius_v()), nb);
    if (nb.empty()) tree.knn(s.center, 1, nb);
    const glm::dvec3 t(truth.normals[nb[0].index]);
    bool sharp = false;
    for (const Neighbor& x : nb)
      sharp |= std::abs(glm::dot(glm::dvec3(truth.normals[x.index]), t)) < std::cos(30.0 * std::numbers::pi / 180.0);
    if (sharp) continue;
    ++counted;
    good += std::abs(glm::dot(glm::dvec3(s.normal), t)) > std::cos(10.0 * std::numbers::pi / 180.0);
    oriented += glm::dot(glm::dvec3(s.normal), t) > 0.0;
  }
  EXPECT_GE(double(oriented), 0.99 * double(counted)) << "fandisk: splats whose normal points inwards";
  const double fraction = double(good) / double(std::max<std::size_t>(counted, 1));
  std::cout << "fandisk: " << 100.0 * fraction << "% of " << counted
            << " splats away from sharp edges within 10 degrees, " << r.chunks << " chunks\n";
  EXPECT_GT(counted, 200u);
  EXPECT_GE(fraction, 0.95);
}

}  // namespace
}  // namespace ps
