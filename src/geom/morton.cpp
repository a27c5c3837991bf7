#include "geom/morton.h"

#include "geom/point_set.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <utility>

namespace ps {
namespace {

// Bits 0, 3, 6, ... of the result are bits 0, 1, 2, ... of the low 21 bits of x.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffffu;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

}  // namespace

std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2;
}

std::vector<std::uint32_t> morton_order(const std::vector<glm::dvec3>& positions) {
  const Bounds box = bounds_of(positions);
  const glm::dvec3 extent = box.extent();
  const double longest = std::max({extent.x, extent.y, extent.z});
  const double scale = longest > 0.0 ? double(0x1fffff) / longest : 0.0;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(positions.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, positions.size(), 1 << 14),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const glm::dvec3 q = glm::clamp((positions[i] - box.min) * scale, 0.0, double(0x1fffff));
                        keyed[i] = {morton_code(std::uint32_t(q.x), std::uint32_t(q.y), std::uint32_t(q.z)),
                                    std::uint32_t(i)};
                      }
                    });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(positions.size());
  for (std::size_t r = 0; r < order.size(); ++r) order[r] = keyed[r].second;
  return order;
}

}  // namespace ps
