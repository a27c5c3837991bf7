#include "preprocess/chunking.h"

#include "preprocess/vdb_grids.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>

namespace ps {
namespace {

glm::ivec3 cell_of(const NodeKey& k) { return {int(k.x), int(k.y), int(k.z)}; }

// Counting level: a surface of N samples spreads over about 4^level cells; aim for chunk_max / 8 per cell.
int initial_count_level(std::uint64_t points, std::uint64_t chunk_max) {
  const double cells = 8.0 * double(points) / double(std::max<std::uint64_t>(chunk_max, 1));
  return std::clamp(int(std::ceil(std::log(std::max(cells, 1.0)) / std::log(4.0))), 2, 12);
}

}  // namespace

StoreCube cube_around(const Bounds& bounds) {
  StoreCube cube;
  const glm::dvec3 ext = bounds.extent();  // exact for the moved points too (Sterbenz), so is `side`
  const double side = std::max({ext.x, ext.y, ext.z, 1e-9}) * (1.0 + 1e-6) + 1e-9;
  // q: at most 1 (whole-unit shifts are multiples of it) and at least 2^-50 of the largest coordinate (so
  // min / q stays an exact integer in double); about 2^-20 of the side, so the 4 q of margin cost nothing.
  const double far = std::max({std::abs(bounds.min.x), std::abs(bounds.min.y), std::abs(bounds.min.z),
                               std::abs(bounds.max.x), std::abs(bounds.max.y), std::abs(bounds.max.z)});
  const int far_exp = far > 0.0 ? std::ilogb(far) - 50 : -1074;
  const double q = std::ldexp(1.0, std::min(0, std::max(std::ilogb(side) - 20, far_exp)));
  cube.size = side + 4.0 * q;
  // origin = floor(min / q) q - ceil(h / q) q, h = (size - extent) / 2 >= 2 q: every product and the
  // difference are exact multiples of q, so origin <= min - h and origin + size >= max + h - 2 q > max.
  for (int i = 0; i < 3; ++i)
    cube.origin[i] = q * (std::floor(bounds.min[i] / q) - std::ceil(0.5 * (cube.size - ext[i]) / q));
  return cube;
}

ChunkPlan plan_chunks(const InputSet& inputs, const InputScan& scan, std::uint64_t chunk_max, std::uint64_t leaf_max,
                      const std::function<void(std::uint64_t)>& progress, const CountCombiner& combine) {
  ChunkPlan plan;
  plan.cube = cube_around(scan.bounds);
  const StoreCube frame = local_frame(plan.cube);  // the samples arrive in it (stream_inputs' frame_origin)
  OccupancyPyramid occupancy(frame);
  bool first_pass = true;
  for (int level = initial_count_level(scan.points, chunk_max);; ++level) {
    SparseIntGrid counts(0);
    stream_inputs(
        inputs,
        [&](const PointSet& batch) {
          for (const auto& p : batch.positions) {
            counts.add(cell_of(frame.key_at(p, level)), 1);
            if (first_pass) occupancy.add(p);
          }
        },
        progress, plan.cube.origin);
    if (combine) combine(counts, first_pass ? &occupancy : nullptr);
    if (first_pass) {
      // 16 samples per occupied cell: about 4 sample spacings across a cell of a surface.
      plan.exterior = ExteriorGrid::flood(occupancy, occupancy.choose_level(scan.points, 16.0));
      first_pass = false;
    }
    std::int32_t worst = 0;
    std::map<NodeKey, std::uint64_t> cells;
    counts.for_each_active([&](const glm::ivec3& c, std::int32_t n) {
      worst = std::max(worst, n);
      cells[{std::uint8_t(level), std::uint32_t(c.x), std::uint32_t(c.y), std::uint32_t(c.z)}] = std::uint64_t(n);
    });
    if (std::uint64_t(worst) > chunk_max && level < 12) continue;
    if (std::uint64_t(worst) > chunk_max)
      throw std::runtime_error("a cell of 1/4096 of the bounding cube holds " + std::to_string(worst) +
                               " samples, more than a chunk may (" + std::to_string(chunk_max) +
                               " for this --memory): raise --memory, or remove repeated samples (so many in so "
                               "small a cell are usually copies of one position)");
    plan.count_level = level;
    // Sums for every ancestor, then top-down selection.
    std::vector<std::map<NodeKey, std::uint64_t>> sums(std::size_t(level) + 1);
    sums[std::size_t(level)] = cells;
    for (int l = level; l > 0; --l)
      for (const auto& [k, n] : sums[std::size_t(l)]) sums[std::size_t(l) - 1][k.parent()] += n;
    std::vector<NodeKey> stack = {NodeKey{}};
    while (!stack.empty()) {
      const NodeKey k = stack.back();
      stack.pop_back();
      const std::uint64_t n = sums[k.level].at(k);
      if (n <= chunk_max || k.level == level) {
        plan.chunks.push_back(k);
        continue;
      }
      for (int o = 0; o < 8; ++o)
        if (sums[std::size_t(k.level) + 1].count(k.child(o))) stack.push_back(k.child(o));
    }
    std::sort(plan.chunks.begin(), plan.chunks.end());
    for (const auto& [cell, n] : cells) {
      int l = 0;
      while (l < level && sums[std::size_t(l)].at(cell.ancestor(l)) > leaf_max) ++l;
      if (l == level && n > leaf_max)
        l += int(std::ceil(std::log(double(n) / double(std::max<std::uint64_t>(leaf_max, 1))) / std::log(4.0)));
      plan.leaf_level = std::max(plan.leaf_level, l);
    }
    for (const NodeKey& k : plan.chunks) plan.counts.push_back(sums[k.level].at(k));
    return plan;
  }
}

void distribute(const InputSet& inputs, const ChunkPlan& plan, const std::string& dir, std::size_t buffer_bytes,
                const std::vector<double>& halo, const std::function<void(std::uint64_t)>& progress) {
  const int level = plan.count_level;
  const StoreCube frame = local_frame(plan.cube);  // the samples arrive in it (stream_inputs' frame_origin)
  const std::size_t n = plan.chunks.size();
  if (!halo.empty() && halo.size() != n) throw std::invalid_argument("distribute: one halo width per chunk");
  const double widest = halo.empty() ? 0.0 : *std::max_element(halo.begin(), halo.end());
  std::vector<Bounds> boxes;  // the chunks' boxes, for the per-chunk halo test
  if (widest > 0.0)
    for (const NodeKey& k : plan.chunks) boxes.push_back(frame.box(k));
  std::vector<std::vector<std::uint8_t>> buffers(widest > 0.0 ? 2 * n : n);  // [n, 2n): halos
  // The budget split evenly; at least one record each (so a huge chunk count costs flushes, not memory).
  const std::size_t per_buffer = std::max<std::size_t>(kRawPointBytes, buffer_bytes / buffers.size());
  auto flush = [&](std::size_t i) {
    if (buffers[i].empty()) return;
    // Open, append, close: the number of open files stays bounded whatever the chunk count.
    const std::string path = dir + "/" + std::to_string(i % n) + (i < n ? ".raw" : ".halo");
    std::FILE* f = std::fopen(path.c_str(), "ab");
    if (!f) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
    const bool ok = std::fwrite(buffers[i].data(), 1, buffers[i].size(), f) == buffers[i].size();
    if ((std::fclose(f) != 0) || !ok) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    buffers[i].clear();
  };
  // Lookup: the point's counting cell, then its ancestors, until one is a chunk (binary search).
  auto find_chunk = [&](const glm::dvec3& p) -> std::size_t {
    const NodeKey cell = frame.key_at(p, level);
    for (int l = level; l >= 0; --l) {
      const NodeKey a = cell.ancestor(l);
      const auto it = std::lower_bound(plan.chunks.begin(), plan.chunks.end(), a);
      if (it != plan.chunks.end() && *it == a) return std::size_t(it - plan.chunks.begin());
    }
    return n;  // no chunk: an empty region
  };
  const double cell = plan.cube.size / double(1ull << level);
  auto append = [&](std::size_t b, const PointSet& batch, std::size_t i) {
    if (buffers[b].capacity() < per_buffer) buffers[b].reserve(per_buffer);  // exactly: no doubling
    append_raw_points(buffers[b], batch, i, i + 1);
    if (buffers[b].size() + kRawPointBytes > per_buffer) flush(b);
  };
  // Per batch: every sample's chunk and halo chunks looked up in parallel (the lookups are most of the
  // phase's work), then appended in input order, so the files are the same bytes as a serial pass.
  constexpr std::size_t kSlots = 8;  // the chunk, then at most 7 others a halo can reach (a cell corner)
  std::vector<std::uint32_t> targets;
  stream_inputs(inputs, [&](const PointSet& batch) {
    targets.assign(batch.size() * kSlots, std::uint32_t(n));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batch.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const glm::dvec3& p = batch.positions[i];
        std::uint32_t* t = &targets[i * kSlots];
        const std::size_t c = find_chunk(p);
        t[0] = std::uint32_t(c);
        if (widest <= 0.0 || c == n) continue;
        // Near a counting cell's face, the point may sit within the widest halo of other chunks. The
        // probes (a grid of step `widest` over the cube of that half-width) meet every chunk box the cube
        // meets, as boxes are at least a cell wide; each found chunk takes the point if it lies within
        // that chunk's own width. Along an axis whose faces are farther than `widest`, the -1 and +1
        // probes land in the point's own cell row, so only the offsets towards a near face are probed
        // (at most 8 probes instead of 27, the same chunks found).
        const glm::dvec3 f = glm::fract(p / cell) * cell;
        if (glm::all(glm::greaterThan(f, glm::dvec3(widest))) && glm::all(glm::lessThan(f, glm::dvec3(cell - widest)))) continue;
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
          lo[a] = f[a] <= widest ? -1 : 0;
          hi[a] = f[a] >= cell - widest ? 1 : 0;
        }
        std::size_t count = 1;
        for (int dz = lo[2]; dz <= hi[2]; ++dz)
          for (int dy = lo[1]; dy <= hi[1]; ++dy)
            for (int dx = lo[0]; dx <= hi[0]; ++dx) {
              const std::size_t h = find_chunk(p + widest * glm::dvec3(dx, dy, dz));
              if (h == n || std::find(t, t + count, std::uint32_t(h)) != t + count) continue;
              const Bounds& box = boxes[h];
              const glm::dvec3 gap = glm::max(glm::max(box.min - p, p - box.max), glm::dvec3(0.0));
              if (std::max({gap.x, gap.y, gap.z}) > halo[h]) continue;
              if (count < kSlots) t[count++] = std::uint32_t(h);
            }
      }
    });
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const std::uint32_t* t = &targets[i * kSlots];
      if (t[0] == n) throw std::logic_error("a sample outside every chunk");
      append(t[0], batch, i);
      for (std::size_t k = 1; k < kSlots && t[k] != n; ++k) append(n + t[k], batch, i);
    }
  }, progress, plan.cube.origin);
  for (std::size_t i = 0; i < buffers.size(); ++i) flush(i);
}

}  // namespace ps
