#include "preprocess/chunk_job.h"
#include "preprocess/huge_pages.h"

#include "geom/morton.h"
#include "geom/normal_estimation.h"
#include "splat/compact_splat.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace ps {
namespace {

// Grows `box` by the splat's whole ellipse: per axis, c +- sqrt(axis_u[i]^2 + axis_v[i]^2) is the exact
// extent of c + cos t axis_u + sin t axis_v; the relative 1e-15 and the step outwards cover the rounding
// of this bound and of points computed on the rim in double.
void extend_by_ellipse(Bounds& box, const Splat& s) {
  const glm::dvec3 half = s.half_extent() * (1.0 + 1e-15);
  for (int k = 0; k < 3; ++k) {
    box.min[k] = std::min(box.min[k], std::nextafter(s.center[k] - half[k], -std::numeric_limits<double>::infinity()));
    box.max[k] = std::max(box.max[k], std::nextafter(s.center[k] + half[k], std::numeric_limits<double>::infinity()));
  }
}

// The samples in octree order: by the Morton code of their cell at the deepest level the keys hold
// (StoreCube::key_at, the rule nodes split by), ties in input order. Every node's samples are then a
// range, and neighbours in space mostly neighbours in memory.
std::vector<std::uint32_t> octree_order(const std::vector<glm::dvec3>& positions, const StoreCube& cube) {
  constexpr int kDeepest = 21;  // 21 bits per axis fill morton_code's 63
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const NodeKey k = cube.key_at(positions[i], kDeepest);
    keyed[i] = {morton_code(k.x, k.y, k.z), std::uint32_t(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(positions.size());
  for (std::size_t r = 0; r < order.size(); ++r) order[r] = keyed[r].second;
  return order;
}

// `v` permuted into `order` (one array at a time, so at most one extra copy exists at once).
template <class T>
void permute(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  if (v.empty()) return;
  std::vector<T> out(v.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[i] = v[order[i]];
  v = std::move(out);
}

// The samples permuted into `order` (default: Morton order of their bounding box, morton_order).
PointSet permuted(PointSet s, const std::vector<std::uint32_t>* given = nullptr) {
  if (s.empty()) return s;
  std::vector<std::uint32_t> computed;
  if (!given) computed = morton_order(s.positions);
  const std::vector<std::uint32_t>& order = given ? *given : computed;
  permute(s.positions, order);
  permute(s.normals, order);
  permute(s.colors, order);
  return s;
}

}  // namespace

void encode_nodes(const std::vector<NodeOutput>& nodes, const StoreCube& cube, std::uint32_t file_index,
                  std::vector<NodeRecord>& records, std::vector<std::uint8_t>& payload) {
  for (const NodeOutput& n : nodes) {
    NodeRecord r;
    r.key = n.key;
    r.child_mask = n.child_mask;
    r.file = file_index;
    r.offset = payload.size();
    r.splat_count = std::uint32_t(n.splats.size());
    r.geometric_error = n.geometric_error;
    r.spacing = n.spacing;
    const Bounds box = cube.box(n.key);
    const NodeFrame frame{box.min, box.max};
    r.bounds = n.splats.empty() ? Bounds{box.min, box.min} : Bounds{};
    for (std::size_t i = 0; i < n.splats.size(); ++i) {
      const CompactSplat c = encode_splat(n.splats[i], frame, n.octants[i]);
      payload.insert(payload.end(), c.bytes, c.bytes + sizeof c.bytes);
      std::uint8_t octant = 0;
      extend_by_ellipse(r.bounds, decode_splat(c, frame, &octant));
      ++r.octant_count[octant];
    }
    r.checksum = crc32(payload.data() + r.offset, payload.size() - r.offset);
    records.push_back(r);
  }
}

ChunkResult build_chunk(PointSet samples, PointSet halo, const NodeKey& key, const StoreCube& cube,
                        const LodParams& params, std::uint32_t file_index, const ExteriorGrid& exterior,
                        bool speculative_refits) {
  const HugePagesScope huge_pages;  // the chunk's large arrays (preprocess/huge_pages.h)
  ChunkResult result;
  // Counted over every sample read (as a resumed build counts the chunks it finished before).
  result.normals_estimated = samples.has_normals() ? std::size_t(std::count(samples.normals.begin(), samples.normals.end(),
                                                                            glm::vec3(0.0f)))
                                                   : samples.size();
  // Repeated positions (the same position is always in the same chunk): the first of each is kept.
  drop_duplicate_positions(samples);
  drop_duplicate_positions(halo);
  const std::size_t own = samples.size();
  // Own samples, then the halo's, each in Morton order: one k-d tree over both serves normal estimation
  // (which needs the neighbours across the chunk's faces) and the covers' context, and every search
  // below walks memory in order. The halo only lends its positions and normals; the subtree gets the
  // chunk's own samples.
  {
    const std::vector<std::uint32_t> order = octree_order(samples.positions, cube);
    samples = permuted(std::move(samples), &order);
  }
  PointSet lent = permuted(std::move(halo));
  std::vector<glm::dvec3> around;
  around.reserve(own + lent.size());
  around.insert(around.end(), samples.positions.begin(), samples.positions.end());
  around.insert(around.end(), lent.positions.begin(), lent.positions.end());
  lent.positions = {}, lent.colors = {};  // the halo's positions live on in `around`; its normals until copied
  const KdTree around_tree(around);
  std::vector<std::uint32_t> lists;  // normal estimation's k-NN lists, for the leaves' neighbour graphs
  NormalEstimation estimation;
  // Every sample's normal, the halo's too: the covers' context witnesses creases with them.
  std::vector<glm::vec3> normals(around.size(), glm::vec3(0.0f));
  {
    if (samples.has_normals()) std::copy(samples.normals.begin(), samples.normals.end(), normals.begin());
    if (lent.has_normals()) std::copy(lent.normals.begin(), lent.normals.end(), normals.begin() + std::ptrdiff_t(own));
    lent = PointSet{};  // nothing of the halo is needed past here but `around`
    if (exterior.known())
      estimation.side = [&exterior](const glm::dvec3& p, const glm::dvec3& n) { return exterior.side(p, n); };
    // Nothing estimated: every sample had its normal, and samples.normals already holds them.
    if (estimate_normals(around, normals, estimation, &around_tree, &lists).estimated > 0)
      samples.normals.assign(normals.begin(), normals.begin() + std::ptrdiff_t(own));
  }
  // Every node's cover sees the chunk's samples and its halo around its own: node faces inside the chunk,
  // and the chunk's faces as far as the halo reaches, are not edges of the data, and creases along them
  // are witnessed by the samples beyond: for the leaves, all of them; for the nodes above, every
  // kWitnessStride-th (a coarse splat's footprint holds thousands: searching and judging all of them
  // there made a 1M city's build 11% slower; with the sparse sample the witnesses cost 3-6% in all).
  // The own samples lead `around` in octree order: the leaves borrow the tree and the lists.
  constexpr std::size_t kWitnessStride = 8;
  std::vector<std::uint32_t> packed(around.size());  // 4 bytes a sample (12 as floats)
  for (std::size_t i = 0; i < around.size(); ++i) packed[i] = pack_normal(normals[i]);
  std::vector<glm::vec3>().swap(normals);
  std::vector<glm::dvec3> sparse;
  std::vector<std::uint32_t> sparse_normals;
  for (std::size_t i = 0; i < around.size(); i += kWitnessStride)
    sparse.push_back(around[i]), sparse_normals.push_back(packed[i]);
  const KdTree sparse_tree(sparse);
  const CoverContext context{&around,  &around_tree, &lists,       int(std::min<std::size_t>(estimation.k, around.size())),
                             &packed,  &sparse,      &sparse_tree, &sparse_normals};
  SubtreeOutput tree = build_subtree(cube, key, std::move(samples), params, nullptr, context, true, speculative_refits);
  encode_nodes(tree.nodes, cube, file_index, result.nodes, result.payload);
  result.cube = cube;
  result.root = std::move(tree.root);
  return result;
}

void write_chunk_result(const std::string& dir, const std::string& name, const ChunkResult& result) {
  write_file_atomic(dir + "/" + name + ".bin", result.payload.data(), result.payload.size());
  std::vector<std::uint8_t> reps;
  append_raw_points(reps, result.root.representatives, 0, result.root.representatives.size());
  write_file_atomic(dir + "/" + name + ".reps", reps.data(), reps.size());
  const std::vector<std::uint8_t> nodes = encode_node_records(result.nodes, result.cube);
  write_file_atomic(dir + "/" + name + ".nodes", nodes.data(), nodes.size());
}

bool chunk_result_complete(const std::string& dir, const std::string& name) {
  return std::filesystem::exists(dir + "/" + name + ".nodes");
}

std::vector<NodeRecord> read_chunk_nodes(const std::string& dir, const std::string& name, const StoreCube& cube) {
  const std::string path = dir + "/" + name + ".nodes";
  return decode_node_records(read_file_bytes(path), path, cube);
}

namespace {

// The splats a node was fitted with: its payload less the copies that lend a splat to another octant
// (lod_builder.cpp, group_by_octant), which are the same splat decoded. What the parent's budget counts,
// as when the subtree is built in memory.
std::size_t fitted_splats(const std::string& bin, const NodeRecord& r, const StoreCube& cube) {
  std::ifstream in(bin, std::ios::binary);
  std::vector<CompactSplat> packed(r.splat_count);
  in.seekg(std::streamoff(r.offset));
  if (!in.read(reinterpret_cast<char*>(packed.data()), std::streamsize(packed.size() * sizeof(CompactSplat))))
    throw std::runtime_error(bin + ": cannot read the chunk root's " + std::to_string(r.splat_count) + " splats");
  const Bounds box = cube.box(r.key);
  const NodeFrame frame{box.min, box.max};
  std::vector<std::array<double, 9>> geometry;
  geometry.reserve(packed.size());
  for (const CompactSplat& c : packed) {
    const Splat s = decode_splat(c, frame);
    geometry.push_back({s.center.x, s.center.y, s.center.z, s.axis_u.x, s.axis_u.y, s.axis_u.z, s.axis_v.x,
                        s.axis_v.y, s.axis_v.z});
  }
  std::sort(geometry.begin(), geometry.end());
  return std::size_t(std::unique(geometry.begin(), geometry.end()) - geometry.begin());
}

}  // namespace

SubtreeRoot read_chunk_root(const std::string& dir, const std::string& name, const StoreCube& cube,
                            const LodParams& params) {
  SubtreeRoot root;
  root.representatives = read_raw_points(dir + "/" + name + ".reps");
  // The chunk root is the chunk's shallowest node; its record holds the tolerance it was fitted at.
  std::vector<NodeRecord> nodes = read_chunk_nodes(dir, name, cube);
  std::sort(nodes.begin(), nodes.end(), [](const NodeRecord& a, const NodeRecord& c) { return a.key < c.key; });
  if (!nodes.empty()) {
    const NodeRecord& r = nodes.front();
    root.tolerance = r.geometric_error;
    root.splats = fitted_splats(dir + "/" + name + ".bin", r, cube);
    root.natural = natural_tolerance(nodes, nodes.front().key, cube, params);
  }
  return root;
}

}  // namespace ps
