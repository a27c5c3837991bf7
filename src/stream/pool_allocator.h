// Space in the GPU splat pool, as offsets only (the GL buffer lives in render/): first fit at the lowest
// address, neighbours coalesced on release, so the used range stays compact and the buffer's high-water
// mark stays near what is resident.
#pragma once

#include <cstdint>
#include <map>
#include <optional>

namespace ps::stream {

class PoolAllocator {
 public:
  explicit PoolAllocator(std::uint64_t capacity);

  /// Offset of a free block of `size` units (> 0), or nothing when no free block is large enough.
  std::optional<std::uint64_t> allocate(std::uint64_t size);
  /// Returns a block from allocate() (same offset and size).
  void release(std::uint64_t offset, std::uint64_t size);

  std::uint64_t capacity() const { return capacity_; }
  std::uint64_t used() const { return used_; }
  /// One past the highest unit ever allocated (what the GPU buffer must hold).
  std::uint64_t high_water() const { return high_water_; }
  std::uint64_t largest_free() const;

 private:
  std::uint64_t capacity_, used_ = 0, high_water_ = 0;
  std::map<std::uint64_t, std::uint64_t> free_;  ///< offset -> size, disjoint, never adjacent
};

}  // namespace ps::stream
