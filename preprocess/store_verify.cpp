#include "preprocess/store_verify.h"

#include "io/input_error.h"
#include "io/json_io.h"
#include "io/store_reader.h"
#include "preprocess/vdb_grids.h"
#include "splat/compact_splat.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <mutex>
#include <optional>
#include <limits>

namespace ps {
namespace {

struct LevelCount {
  std::uint64_t nodes = 0, leaves = 0, splats = 0;
};

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The decoded splats of one node against its record (the payload's CRC-32 already matched).
// `slack`: the rounding of the frame they were decoded in, per axis (the builder bounds them in the cube's
// own frame, where the origin is 0; decoded at the store's origin, 1e7 m say, a centre and a bound can
// each round by an ulp of the coordinates, 2e-9 m there).
std::string check_splats(const NodeRecord& n, const std::vector<Splat>& splats, const std::vector<std::uint8_t>& octants,
                         const glm::dvec3& slack) {
  std::array<std::uint32_t, 8> counts{};
  for (std::size_t i = 0; i < splats.size(); ++i) {
    const Splat& s = splats[i];
    const std::string which = "splat " + std::to_string(i) + ": ";
    if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z) || !finite(s.axis_u) ||
        !finite(s.axis_v) || !finite(s.normal) || !std::isfinite(s.alpha) || !std::isfinite(s.beta))
      return which + "finite values";
    if (i > 0 && octants[i] < octants[i - 1]) return which + "splats sorted by octant (octant " +
                                                     std::to_string(octants[i]) + " after " + std::to_string(octants[i - 1]) + ")";
    ++counts[octants[i]];
    // The record's bounds hold every decoded ellipse: per axis c +- sqrt(u_i^2 + v_i^2) (store_format.h).
    const glm::dvec3 half = s.half_extent();
    for (int k = 0; k < 3; ++k)
      if (s.center[k] - half[k] < n.bounds.min[k] - slack[k] || s.center[k] + half[k] > n.bounds.max[k] + slack[k])
        return which + "an ellipse inside the node's recorded bounds (axis " + std::to_string(k) + ": " +
               std::to_string(s.center[k] - half[k]) + " .. " + std::to_string(s.center[k] + half[k]) + " outside " +
               std::to_string(n.bounds.min[k]) + " .. " + std::to_string(n.bounds.max[k]) + ")";
  }
  for (int o = 0; o < 8; ++o)
    if (counts[std::size_t(o)] != n.octant_count[std::size_t(o)])
      return "octant " + std::to_string(o) + " holding the record's " + std::to_string(n.octant_count[std::size_t(o)]) +
             " splats (the payload's tags give " + std::to_string(counts[std::size_t(o)]) + ")";
  return {};
}

// meta.json against the hierarchy: counts.nodes and counts.splats, the levels[] summary (nodes, leaves and
// splats of every level, in order, none missing), and parameters.occupancy_level against the grid.
void check_meta(const Store& store, VerifyReport& report) {
  const JsonField meta = store.meta();
  auto fail = [&](const std::string& what) { report.problems.push_back({"", meta.file() + ": " + what}); };
  const auto& nodes = store.nodes();
  std::map<int, LevelCount> levels;
  std::uint64_t splats = 0;
  for (const NodeRecord& n : nodes) {
    LevelCount& l = levels[n.key.level];
    ++l.nodes;
    l.leaves += n.is_leaf();
    l.splats += n.splat_count;
    splats += n.splat_count;
  }
  // counts.chunks names the payload files; a build writes a chunk file only for a chunk with nodes, so a
  // chunk file that no record points into means counts.chunks is wrong (or the hierarchy lost nodes).
  std::set<std::uint32_t> used;
  for (const NodeRecord& n : nodes) used.insert(n.file);
  for (std::uint32_t f = 1; f < store.payload_file_count(); ++f)
    if (!used.count(f)) {  // found within used.size() + 1 steps whatever counts.chunks says
      fail("counts.chunks " + std::to_string(store.payload_file_count() - 1) + " chunk files each holding nodes (" +
           store.payload_path(f) + " holds no node of the hierarchy)");
      break;
    }
  try {
    const std::uint64_t meta_nodes = meta["counts"]["nodes"].whole(0, ~0ull);
    if (meta_nodes != nodes.size())
      fail("counts.nodes " + std::to_string(meta_nodes) + " equal to the hierarchy's " + std::to_string(nodes.size()) +
           " records");
    const std::uint64_t meta_splats = meta["counts"]["splats"].whole(0, ~0ull);
    if (meta_splats != splats)
      fail("counts.splats " + std::to_string(meta_splats) + " equal to the hierarchy's " + std::to_string(splats));
    const JsonField list = meta["levels"];
    if (list.size() != levels.size())
      fail("levels[] with one entry per level of the hierarchy (" + std::to_string(levels.size()) + ", found " +
           std::to_string(list.size()) + ")");
    std::size_t i = 0;
    for (const auto& [level, count] : levels) {
      if (i >= list.size()) break;
      const JsonField entry = list[i++];
      const std::string at = "levels[" + std::to_string(i - 1) + "]";
      const std::uint64_t got_level = entry["level"].whole(0, 64);
      if (got_level != std::uint64_t(level)) {
        fail(at + ".level " + std::to_string(level) + " (found " + std::to_string(got_level) + ")");
        continue;
      }
      const std::uint64_t got_nodes = entry["nodes"].whole(0, ~0ull), got_leaves = entry["leaves"].whole(0, ~0ull),
                          got_splats = entry["splats"].whole(0, ~0ull);
      if (got_nodes != count.nodes || got_leaves != count.leaves || got_splats != count.splats)
        fail(at + " of level " + std::to_string(level) + " with the hierarchy's " + std::to_string(count.nodes) +
             " nodes, " + std::to_string(count.leaves) + " leaves, " + std::to_string(count.splats) + " splats (found " +
             std::to_string(got_nodes) + ", " + std::to_string(got_leaves) + ", " + std::to_string(got_splats) + ")");
    }
  } catch (const InputError& e) {  // a member missing or mistyped: named by the message
    report.problems.push_back({"", e.what()});
  }
}

// The occupancy grid: every active voxel names a leaf whose cell holds it; every leaf with splats has one.
void check_occupancy(const Store& store, VerifyReport& report) {
  const std::string path = store.dir() + "/occupancy.vdb";
  auto fail = [&](const std::string& what) { report.problems.push_back({"", path + ": " + what}); };
  SparseIntGrid grid;
  try {
    grid = SparseIntGrid::read(path, "occupancy", store.occupancy_digest());
  } catch (const std::exception& e) {
    fail(std::string("an OpenVDB file with the Int32 grid \"occupancy\" (") + e.what() + ")");
    return;
  }
  const double levels = std::log2(store.cube().size / grid.voxel_size());
  const int level = int(std::lround(levels));
  if (!(std::abs(levels - level) < 1e-9) || level < 0 || level > 21) {
    fail("a voxel size of the cube's size over a power of two (found " + std::to_string(grid.voxel_size()) + ")");
    return;
  }
  try {
    const JsonField recorded = store.meta()["parameters"]["occupancy_level"];
    if (recorded.exists() && recorded.whole(0, 64) != std::uint64_t(level))
      fail("voxels of level " + std::to_string(recorded.whole(0, 64)) + ", as meta.json's parameters.occupancy_level "
           "says (the grid's are of level " + std::to_string(level) + ")");
  } catch (const InputError& e) {
    report.problems.push_back({"", e.what()});
  }
  const auto& nodes = store.nodes();
  std::vector<bool> has_voxel(nodes.size(), false);
  std::uint64_t bad = 0;
  std::string first;
  const std::int64_t side = std::int64_t(1) << level;
  grid.for_each_active([&](const glm::ivec3& c, std::int32_t value) {
    std::string why;
    if (c.x < 0 || c.y < 0 || c.z < 0 || c.x >= side || c.y >= side || c.z >= side) {
      why = "inside the cube";
    } else if (value < 0 || std::size_t(value) >= nodes.size() || !nodes[std::size_t(value)].is_leaf()) {
      why = "the index of a leaf (found " + std::to_string(value) + ")";
    } else {
      const NodeRecord& leaf = nodes[std::size_t(value)];
      const NodeKey voxel{std::uint8_t(level), std::uint32_t(c.x), std::uint32_t(c.y), std::uint32_t(c.z)};
      if (leaf.key.level > level || !(voxel.ancestor(leaf.key.level) == leaf.key))
        why = "inside the cell of the leaf it names, " + leaf.key.name();
      else
        has_voxel[std::size_t(value)] = true;
    }
    if (!why.empty() && bad++ == 0)
      first = "voxel (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z) + "): " + why;
  });
  if (bad) fail(std::to_string(bad) + " active voxels wrong, the first: expected " + first);
  std::uint64_t bare = 0;
  std::string first_bare;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].is_leaf() && nodes[i].splat_count > 0 && !has_voxel[i] && bare++ == 0) first_bare = nodes[i].key.name();
  if (bare) fail(std::to_string(bare) + " leaves with splats but no voxel naming them, the first: " + first_bare);
}

}  // namespace

VerifyReport verify_store(const std::string& dir, const std::function<void(std::size_t, std::size_t)>& progress) {
  VerifyReport report;
  report.store = dir;
  std::optional<Store> opened;
  try {
    opened.emplace(dir, StoreOpen::collect);
  } catch (const std::exception& e) {
    report.problems.push_back({"", e.what()});
    return report;
  }
  const Store& store = *opened;
  report.opened = true;
  const auto& nodes = store.nodes();
  report.nodes = nodes.size();

  std::vector<std::string> found(nodes.size());
  std::vector<std::uint64_t> splats(nodes.size(), 0);
  std::atomic<std::size_t> done{0};
  const PayloadFiles files(store);
  tbb::parallel_for(std::size_t(0), nodes.size(), [&](std::size_t i) {
    const NodeRecord& n = nodes[i];
    if (!store.damage(i).empty()) {
      found[i] = store.damage(i);
    } else {
      std::vector<std::uint8_t> bytes(std::size_t(n.splat_count) * kCompactSplatBytes);
      const PayloadStatus status = files.read(n, bytes.data());
      if (status != PayloadStatus::ok) {
        found[i] = describe(status, n, store.payload_path(n.file));
      } else {
        const Bounds box = store.cube().box(n.key);
        const NodeFrame frame{box.min, box.max};
        std::vector<Splat> decoded(n.splat_count);
        std::vector<std::uint8_t> octants(n.splat_count);
        for (std::size_t k = 0; k < decoded.size(); ++k) {
          CompactSplat c;
          std::copy_n(bytes.data() + k * kCompactSplatBytes, kCompactSplatBytes, c.bytes);
          decoded[k] = decode_splat(c, frame, &octants[k]);
        }
        // Four ulps of the largest coordinate of the cell, per axis.
        const glm::dvec3 slack = 4.0 * std::numeric_limits<double>::epsilon() * glm::max(glm::abs(box.min), glm::abs(box.max));
        const std::string why = check_splats(n, decoded, octants, slack);
        if (!why.empty()) found[i] = store.payload_path(n.file) + ": node " + n.key.name() + ": expected " + why;
        splats[i] = n.splat_count;
      }
    }
    const std::size_t d = ++done;
    if (progress && (d % 256 == 0 || d == nodes.size())) progress(d, nodes.size());
  });
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    report.splats += splats[i];
    if (found[i].empty()) {
      report.payload_bytes += std::uint64_t(nodes[i].splat_count) * kCompactSplatBytes;
      continue;
    }
    report.problems.push_back({nodes[i].key.name(), found[i]});
    report.damaged_nodes.push_back(nodes[i].key.name());
  }
  // Structural problems beyond a node's first (its first is its damage(), reported above).
  std::map<std::size_t, int> seen;
  for (const auto& [i, message] : store.structural_problems())
    if (seen[i]++ > 0) report.problems.push_back({nodes[i].key.name(), message});
  check_meta(store, report);
  check_occupancy(store, report);
  return report;
}

}  // namespace ps
