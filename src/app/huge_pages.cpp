// The phongsplat executable's global operator new and delete (C++'s replaceable allocation functions):
// malloc and free, as the defaults are, and while ps::huge_pages_wanted() (a chunk's k-d tree and normal
// estimation, preprocess/huge_pages.h) an allocation of 4 MiB or more is marked for transparent huge pages (madvise MADV_HUGEPAGE)
// before anything touches it. A chunk allocates and fills arrays of tens of megabytes (positions, k-NN
// lists, the k-d tree) and hands them back when done; with 4 KiB pages the kernel's page faults on that
// fresh memory took 8% of a build (perf, a 500k-point terrain), and 2 MiB pages made the 10M terrain's
// build 11% faster (49.7 -> 44.1 s, the same peak memory; docs/PERFORMANCE.md). Where the kernel's THP setting is `never` madvise fails and nothing
// changes; PHONGSPLAT_HUGE_PAGES=0 turns it off. Only the executable has this: tests and tools keep the
// defaults, and sanitizer builds (which replace the allocation functions themselves) leave it out.
#include "preprocess/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define PHONGSPLAT_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PHONGSPLAT_SANITIZED 1
#endif

#ifndef PHONGSPLAT_SANITIZED
namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kAdviseFrom = std::size_t(4) << 20;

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
    // The whole 2 MiB pages inside the block (malloc's large blocks are page-aligned mappings plus a
    // small header); the kernel backs each with one page on its first touch.
    const std::uintptr_t begin = (std::uintptr_t(p) + kHugePage - 1) & ~(kHugePage - 1);
    const std::uintptr_t end = (std::uintptr_t(p) + bytes) & ~(kHugePage - 1);
    if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
  return p;
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
