#pragma once
// PHONGSPLAT_SANITIZED: defined when this translation unit is built with a sanitizer that replaces the
// allocator (AddressSanitizer, MemorySanitizer, ThreadSanitizer; clang's __has_feature or gcc's
// __SANITIZE_*__). glibc's allocator internals (malloc_trim, mallopt) and replaced operator new are then
// not the heap's, and code that tunes them stays out.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define PHONGSPLAT_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PHONGSPLAT_SANITIZED 1
#endif
