// The phongsplat executable's allocation policy.
//
// 1. A fixed mmap threshold of 16 MiB (mallopt M_MMAP_THRESHOLD): every block of that size or more is its
//    own mapping, handed back to the kernel when freed. glibc's default threshold follows the largest
//    block freed so far (up to 32 MiB, with a trim threshold of twice that), so after the first chunk a
//    build's arrays of up to 32 MiB came from the threads' malloc arenas, which kept them once freed:
//    the 10M city's peak resident memory was 231 MiB with it, 204 MiB with 16 MiB (180 MiB with 4 MiB,
//    but the 10M terrain then took 7% longer, re-faulting what it freed; with 16 MiB 1%;
//    docs/PERFORMANCE.md).
// 2. Global operator new and delete (C++'s replaceable allocation functions): malloc and free, as the
//    defaults are, and while ps::huge_pages_wanted() (a thread building a chunk, preprocess/huge_pages.h)
//    an allocation of 4 MiB or more is marked for transparent huge pages (madvise MADV_HUGEPAGE) before
//    anything touches it. A chunk allocates and fills arrays of tens of megabytes (positions, k-NN lists,
//    the k-d tree) and hands them back when done; with 4 KiB pages the kernel's page faults on that fresh
//    memory took 8% of a build (perf, a 500k-point terrain), and 2 MiB pages made the 10M terrain's build
//    11% faster (49.7 -> 44.1 s, the same peak memory). Where the kernel's THP setting is `never` madvise
//    fails and nothing changes; PHONGSPLAT_HUGE_PAGES=0 turns it off.
// Only the executable has this: tests and tools keep the defaults, and sanitizer builds (which replace
// the allocation functions themselves) leave it out.
#include "preprocess/huge_pages.h"

#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#include "geom/sanitizers.h"

#ifndef PHONGSPLAT_SANITIZED
namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kAdviseFrom = std::size_t(4) << 20;
constexpr int kMmapFrom = 16 << 20;

bool enabled() {  // PHONGSPLAT_HUGE_PAGES=0 turns it off (A/B runs, odd kernels)
  static const bool on = [] {
    const char* v = std::getenv("PHONGSPLAT_HUGE_PAGES");
    return !(v && v[0] == '0' && v[1] == 0);
  }();
  return on;
}

void* allocate(std::size_t bytes) {
  void* p = std::malloc(bytes ? bytes : 1);
  if (!p) throw std::bad_alloc();
  if (bytes >= kAdviseFrom && ps::huge_pages_wanted() && enabled()) {
    // The whole 2 MiB pages inside the block; the kernel backs each with one page on its first touch.
    const std::uintptr_t begin = (std::uintptr_t(p) + kHugePage - 1) & ~(kHugePage - 1);
    const std::uintptr_t end = (std::uintptr_t(p) + bytes) & ~(kHugePage - 1);
    if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
  return p;
}

// Before main: blocks allocated earlier keep their kind, which is all the threshold decides.
[[maybe_unused]] const bool mmap_threshold_fixed = ::mallopt(M_MMAP_THRESHOLD, kMmapFrom) == 1;

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
