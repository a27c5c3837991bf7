#include "stream/pool_allocator.h"

#include <algorithm>
#include <iterator>
#include <stdexcept>

namespace ps::stream {

PoolAllocator::PoolAllocator(std::uint64_t capacity) : capacity_(capacity) {
  if (capacity) free_[0] = capacity;
}

std::optional<std::uint64_t> PoolAllocator::allocate(std::uint64_t size) {
  if (size == 0) throw std::invalid_argument("PoolAllocator::allocate: size 0");
  for (auto it = free_.begin(); it != free_.end(); ++it) {
    if (it->second < size) continue;
    const std::uint64_t offset = it->first, rest = it->second - size;
    free_.erase(it);
    if (rest) free_[offset + size] = rest;
    used_ += size;
    high_water_ = std::max(high_water_, offset + size);
    return offset;
  }
  return std::nullopt;
}

void PoolAllocator::release(std::uint64_t offset, std::uint64_t size) {
  if (size == 0 || offset + size > capacity_ || size > used_)
    throw std::invalid_argument("PoolAllocator::release: not an allocated block");
  used_ -= size;
  auto next = free_.lower_bound(offset);
  if (next != free_.end() && next->first < offset + size)
    throw std::invalid_argument("PoolAllocator::release: block overlaps free space");
  if (next != free_.begin()) {
    auto prev = std::prev(next);
    if (prev->first + prev->second > offset)
      throw std::invalid_argument("PoolAllocator::release: block overlaps free space");
    if (prev->first + prev->second == offset) {
      offset = prev->first;
      size += prev->second;
      free_.erase(prev);
    }
  }
  if (next != free_.end() && next->first == offset + size) {
    size += next->second;
    free_.erase(next);
  }
  free_[offset] = size;
}

std::uint64_t PoolAllocator::largest_free() const {
  std::uint64_t m = 0;
  for (const auto& [o, s] : free_) m = std::max(m, s);
  return m;
}

}  // namespace ps::stream
