// The runtime draws an inner node one octant at a time (the octants whose child is not drawn: a mixed
// cut, docs/ARCHITECTURE.md "Drawn cut"), so each octant's splats must cover, on their own, the samples
// in that child's cell as well as all of the node's splats do. Assigned by centre alone they did not: a
// splat centred across the cell's face covered samples beside it, and those showed as holes while the
// neighbouring child was drawn (libcgal-demo's patch-30.off, an open box corner: 21,344 of its 100,000
// samples were covered in their octant only by another octant's splats; fandisk 1,911). The builder now
// copies such splats into the octants they are needed in (preprocess/lod_builder.cpp, group_by_octant).
// The judge is the brute-force oracle of splat_oracle.h, over every sample of the input (the nodes were
// fitted to representatives of them, so a few samples between representatives may be missed by both).
#include "geom/point_set.h"
#include "io/point_source.h"
#include "io/store_reader.h"
#include "preprocess/build_store.h"
#include "splat_oracle.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

namespace ps {
namespace {

struct OctantGaps {
  std::size_t samples = 0;  // samples in inner nodes' octants that have a child, summed over nodes
  std::size_t gaps = 0;     // of which covered by the node's splats but not by that octant's own
};

OctantGaps octant_gaps(const Store& store, const PointSet& samples) {
  OctantGaps out;
  for (const NodeRecord& n : store.nodes()) {
    if (n.is_leaf()) continue;
    std::vector<std::uint8_t> octants;
    const std::vector<Splat> splats = store.read_splats(n, &octants);
    const double tolerance = double(n.geometric_error) * 1.05;  // the float record and quantization
    for (int o = 0; o < 8; ++o) {
      if (!(n.child_mask >> o & 1)) continue;
      const Bounds box = store.cube().box(n.key.child(o));
      std::vector<glm::dvec3> in;
      for (const glm::dvec3& p : samples.positions)
        if (glm::all(glm::greaterThanEqual(p, box.min)) && glm::all(glm::lessThan(p, box.max))) in.push_back(p);
      std::vector<Splat> own;
      for (std::size_t i = 0; i < splats.size(); ++i)
        if (octants[i] == o) own.push_back(splats[i]);
      const std::size_t by_all = test::oracle_uncovered(in, splats, tolerance);
      const std::size_t by_own = test::oracle_uncovered(in, own, tolerance);
      out.samples += in.size();
      out.gaps += by_own - std::min(by_own, by_all);
    }
  }
  return out;
}

TEST(OctantCover, EachOctantCoversItsOwnCell) {
  for (const char* name : {"patch-30", "fandisk"}) {
    const std::string mesh = std::string(PHONGSPLAT_DATA_DIR) + "/cgal/data/meshes/" + name + ".off";
    ASSERT_TRUE(std::filesystem::exists(mesh)) << mesh << " is missing: run tools/fetch-data.sh";
    MeshSampling sampling;
    sampling.samples = 100000;
    auto source = open_point_source(mesh, sampling);
    const PointSet samples = read_all(*source);
    BuildOptions o;
    o.inputs = {mesh};
    o.output = std::string(PHONGSPLAT_TEST_TMP) + "/octant_cover_" + name + ".store";
    o.force = true;
    o.sampling = sampling;
    build_store(o);
    const Store store(o.output);
    ASSERT_GE(store.depth(), 1) << name;
    const OctantGaps g = octant_gaps(store, samples);
    std::cout << name << ": " << g.gaps << " of " << g.samples
              << " samples of inner nodes' octants covered only by another octant's splats\n";
    EXPECT_GT(g.samples, samples.size() / 2) << name << ": the store should have inner nodes to judge";
    EXPECT_LE(double(g.gaps), 1e-3 * double(samples.size())) << name;
  }
}

}  // namespace
}  // namespace ps
