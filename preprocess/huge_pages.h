// Whether this thread's large allocations should get transparent huge pages now. The phongsplat
// executable's operator new (src/app/huge_pages.cpp) reads it; build_chunk turns it on while it builds
// the chunk's k-d tree and estimates normals, whose arrays (positions, k-NN lists, fits) are filled whole
// right after they are allocated. Not everywhere: vectors that grow while they fill (the distribution's
// buffers, the subtree's partitions) would hold a huge page behind each one's unfilled end (everywhere,
// the 10M city's peak resident memory rose 3.5%, for no time saved). Tests and tools, without that
// operator new, ignore it.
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
