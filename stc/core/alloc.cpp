// Allocation through the host allocator with live/peak byte accounting.
#include "stc/core/alloc.h"

#include <cstdint>
#include <cstdlib>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace stc {
namespace {

// Large blocks (the columns of a million-hex STC) are first touched page by page; on Linux the
// kernel is asked to back their 2 MiB-aligned interior with huge pages: one fault per 2 MiB
// instead of per 4 KiB, and fewer TLB misses in the walks over them (100^3 box: 163.7k ->
// 142k page faults by this alone; 4 or 8 MiB as the threshold made no difference). Only
// advice: memory the host allocator gave stays its own, contents and results do not change.
constexpr size_t kHugeBlock = size_t(8) << 20;

void advise_huge(void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes < kHugeBlock) return;
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t a = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t e = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (e > a) (void)madvise(reinterpret_cast<void*>(a), e - a, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace

void* Alloc::allocate(size_t bytes) {
  if (bytes == 0) bytes = 1;
  if (limit_ && live_ + bytes > limit_) {
    limit_hit_ = true;
    return nullptr;
  }
  void* p = host_.alloc ? host_.alloc(host_.user, bytes) : std::malloc(bytes);
  if (!p) return nullptr;
  advise_huge(p, bytes);
  live_ += bytes;
  if (live_ > peak_) peak_ = live_;
  return p;
}

void* Alloc::reallocate(void* p, size_t old_bytes, size_t new_bytes) {
  if (!p) return allocate(new_bytes);
  if (new_bytes == 0) new_bytes = 1;
  if (limit_ && new_bytes > old_bytes && live_ + (new_bytes - old_bytes) > limit_) {
    limit_hit_ = true;
    return nullptr;
  }
  void* q = nullptr;
  if (host_.realloc) {
    q = host_.realloc(host_.user, p, new_bytes);
  } else if (host_.alloc) {
    // Host gave no realloc: allocate, copy, free.
    q = host_.alloc(host_.user, new_bytes);
    if (q) {
      const size_t n = old_bytes < new_bytes ? old_bytes : new_bytes;
      for (size_t i = 0; i < n; ++i) static_cast<char*>(q)[i] = static_cast<char*>(p)[i];
      if (host_.free) host_.free(host_.user, p);
    }
  } else {
    q = std::realloc(p, new_bytes);
  }
  if (!q) return nullptr;
  if (new_bytes > old_bytes) advise_huge(q, new_bytes);
  live_ = live_ - old_bytes + new_bytes;
  if (live_ > peak_) peak_ = live_;
  return q;
}

void Alloc::release(void* p, size_t bytes) {
  if (!p) return;
  if (bytes == 0) bytes = 1;
  if (host_.free) host_.free(host_.user, p);
  else if (!host_.alloc) std::free(p);
  live_ -= bytes;
}

Alloc& default_alloc() {
  // One per thread: its byte counters are plain integers, and objects made without a context
  // (tests, tools) on different threads must not race on them.
  static thread_local Alloc a;
  return a;
}

}  // namespace stc
