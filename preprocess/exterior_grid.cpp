#include "preprocess/exterior_grid.h"

#include <stdexcept>
#include "io/little_endian.h"

#include "io/input_error.h"

#include <algorithm>
#include <cstring>

namespace ps {
namespace {

std::size_t cell_index(const glm::uvec3& c, int level) {
  return (std::size_t(c.z) << (2 * level)) | (std::size_t(c.y) << level) | std::size_t(c.x);
}

bool bit(const std::vector<std::uint64_t>& bits, std::size_t i) {
  return bits[i >> 6] >> (i & 63) & 1u;
}
void set_bit(std::vector<std::uint64_t>& bits, std::size_t i) {
  bits[i >> 6] |= std::uint64_t(1) << (i & 63);
}

constexpr char kMagic[8] = {'P', 'S', 'E', 'X', 'T', '0', '0', '1'};

}  // namespace

OccupancyPyramid::OccupancyPyramid(const StoreCube& cube) : cube_(cube) {
  for (int l = kMinLevel; l <= kMaxLevel; ++l) bits_.emplace_back(((std::size_t(1) << (3 * l)) + 63) / 64, 0);
}

void OccupancyPyramid::add(const glm::dvec3& p) {
  const NodeKey k = cube_.key_at(p, kMaxLevel);
  for (int l = kMinLevel; l <= kMaxLevel; ++l) {
    const int shift = kMaxLevel - l;
    set_bit(bits_[std::size_t(l - kMinLevel)], cell_index(glm::uvec3(k.x, k.y, k.z) >> glm::uvec3(shift), l));
  }
}

bool OccupancyPyramid::occupied(int level, const glm::uvec3& cell) const {
  return bit(bits_[std::size_t(level - kMinLevel)], cell_index(cell, level));
}

std::uint64_t OccupancyPyramid::occupied_count(int level) const {
  std::uint64_t n = 0;
  for (const std::uint64_t w : bits_[std::size_t(level - kMinLevel)]) n += std::uint64_t(__builtin_popcountll(w));
  return n;
}

std::vector<std::uint64_t> OccupancyPyramid::words() const {
  std::vector<std::uint64_t> out;
  for (const auto& level : bits_) out.insert(out.end(), level.begin(), level.end());
  return out;
}

void OccupancyPyramid::add_words(const std::vector<std::uint64_t>& words) {
  std::size_t at = 0;
  for (auto& level : bits_)
    for (std::uint64_t& w : level) {
      if (at == words.size()) throw std::invalid_argument("OccupancyPyramid::add_words: too few words");
      w |= words[at++];
    }
  if (at != words.size()) throw std::invalid_argument("OccupancyPyramid::add_words: too many words");
}

int OccupancyPyramid::choose_level(std::uint64_t points, double per_cell) const {
  for (int l = kMaxLevel; l >= kMinLevel; --l) {
    const std::uint64_t n = occupied_count(l);
    if (n > 0 && double(points) >= per_cell * double(n)) return l;
  }
  return -1;
}

ExteriorGrid ExteriorGrid::flood(const OccupancyPyramid& occupancy, int level) {
  ExteriorGrid g;
  if (level < OccupancyPyramid::kMinLevel || level > OccupancyPyramid::kMaxLevel) return g;
  g.cube_ = occupancy.cube();
  g.level_ = level;
  const std::uint32_t n = 1u << level;
  const std::size_t cells = std::size_t(1) << (3 * level);
  g.outside_.assign((cells + 63) / 64, 0);
  std::vector<std::uint32_t> queue;
  auto visit = [&](const glm::uvec3& c) {
    const std::size_t i = cell_index(c, level);
    if (bit(g.outside_, i) || occupancy.occupied(level, c)) return;
    set_bit(g.outside_, i);
    queue.push_back(std::uint32_t(i));
  };
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = 0; b < n; ++b) {
      visit({0, a, b}), visit({n - 1, a, b});
      visit({a, 0, b}), visit({a, n - 1, b});
      visit({a, b, 0}), visit({a, b, n - 1});
    }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t i = queue[head];
    const glm::uvec3 c(i & (n - 1), (i >> level) & (n - 1), i >> (2 * level));
    if (c.x > 0) visit(c - glm::uvec3(1, 0, 0));
    if (c.x + 1 < n) visit(c + glm::uvec3(1, 0, 0));
    if (c.y > 0) visit(c - glm::uvec3(0, 1, 0));
    if (c.y + 1 < n) visit(c + glm::uvec3(0, 1, 0));
    if (c.z > 0) visit(c - glm::uvec3(0, 0, 1));
    if (c.z + 1 < n) visit(c + glm::uvec3(0, 0, 1));
  }
  g.enclosed_ = cells - occupancy.occupied_count(level) - queue.size();
  return g;
}

bool ExteriorGrid::outside(const glm::dvec3& p) const {
  if (!known()) return false;
  const glm::dvec3 q = (p - cube_.origin) / cube_.size;
  if (q.x < 0.0 || q.y < 0.0 || q.z < 0.0 || q.x >= 1.0 || q.y >= 1.0 || q.z >= 1.0) return true;
  const NodeKey k = cube_.key_at(p, level_);
  return bit(outside_, cell_index({k.x, k.y, k.z}, level_));
}

int ExteriorGrid::side(const glm::dvec3& p, const glm::dvec3& n) const {
  if (!known() || enclosed_ == 0) return 0;
  const double step = 1.5 * cube_.size / double(1u << level_);
  const bool ahead = outside(p + step * n), behind = outside(p - step * n);
  return ahead == behind ? 0 : ahead ? 1 : -1;
}

std::vector<std::uint8_t> ExteriorGrid::encode() const {
  std::vector<std::uint8_t> out(kMagic, kMagic + 8);
  append_le(out, std::int32_t(level_));
  append_le(out, enclosed_);
  for (int k = 0; k < 3; ++k) append_le(out, double(cube_.origin[k]));
  append_le(out, double(cube_.size));
  for (const std::uint64_t w : outside_) append_le(out, w);
  return out;
}

ExteriorGrid ExteriorGrid::decode(const std::vector<std::uint8_t>& bytes, const std::string& path) {
  ExteriorGrid g;
  constexpr std::size_t header = 8 + 4 + 8 + 24 + 8;
  if (bytes.size() < header || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw InputError(path, 0, 0, "an exterior grid (PSEXT001 header)");
  const std::int32_t level = load_le<std::int32_t>(bytes.data() + 8);
  g.enclosed_ = load_le<decltype(g.enclosed_)>(bytes.data() + 12);
  for (int k = 0; k < 3; ++k) g.cube_.origin[k] = load_le<double>(bytes.data() + 20 + 8 * k);
  g.cube_.size = load_le<double>(bytes.data() + 44);
  if (level < 0) return ExteriorGrid{};
  if (level < OccupancyPyramid::kMinLevel || level > OccupancyPyramid::kMaxLevel)
    throw InputError(path, 8, 0, "a level between 3 and 7");
  const std::size_t words = ((std::size_t(1) << (3 * level)) + 63) / 64;
  if (bytes.size() != header + 8 * words) throw InputError(path, bytes.size(), 0, "the exterior grid's cells");
  g.level_ = level;
  g.outside_.resize(words);
  for (std::size_t w = 0; w < words; ++w) g.outside_[w] = load_le<std::uint64_t>(bytes.data() + header + 8 * w);
  return g;
}

}  // namespace ps
