// Whether this thread's large allocations should get transparent huge pages now. The phongsplat
// executable's operator new (src/app/allocation.cpp) reads it; build_chunk turns it on while it builds a
// chunk, whose large arrays (positions, k-NN lists, fits, the k-d tree) are filled whole right after they
// are allocated. Not everywhere: vectors that grow while they fill (the distribution's buffers) would
// hold a huge page behind each one's unfilled end (everywhere, the 10M city's peak resident memory rose
// 3.5%, for no time saved). Tests and tools, without that operator new, ignore it.
#pragma once

namespace ps {

bool huge_pages_wanted();

/// Turns huge_pages_wanted() on for the calling thread for its lifetime (scopes may nest).
class HugePagesScope {
 public:
  HugePagesScope();
  ~HugePagesScope();
  HugePagesScope(const HugePagesScope&) = delete;
  HugePagesScope& operator=(const HugePagesScope&) = delete;
};

}  // namespace ps
