// A counting host allocator for tests and benchmarks (header-only): live and peak bytes,
// blocks, and failure from the Nth allocation on.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "stc/stc.h"

namespace testheap {

// A host allocator that counts live and peak bytes (a size header before each block) and can
// fail from the Nth allocation on. Bytes counted are the sizes stc asked for.
struct Heap {
  long fail_after = -1;  // allocations allowed before failing; -1: never fail
  long calls = 0;
  long blocks = 0;
  size_t live = 0, peak = 0;
};
inline constexpr size_t kHeader = alignof(std::max_align_t) > sizeof(size_t) ? alignof(std::max_align_t)
                                                                      : sizeof(size_t);
inline void* heap_alloc(void* u, size_t n) {
  Heap* h = static_cast<Heap*>(u);
  ++h->calls;
  if (h->fail_after >= 0 && h->calls > h->fail_after) return nullptr;
  char* p = static_cast<char*>(std::malloc(n + kHeader));
  if (!p) return nullptr;
  std::memcpy(p, &n, sizeof n);
  ++h->blocks;
  h->live += n;
  if (h->live > h->peak) h->peak = h->live;
  return p + kHeader;
}
inline void heap_free(void* u, void* ptr) {
  if (!ptr) return;
  Heap* h = static_cast<Heap*>(u);
  char* p = static_cast<char*>(ptr) - kHeader;
  size_t n;
  std::memcpy(&n, p, sizeof n);
  --h->blocks;
  h->live -= n;
  std::free(p);
}
inline void* heap_realloc(void* u, void* ptr, size_t n) {
  if (!ptr) return heap_alloc(u, n);
  Heap* h = static_cast<Heap*>(u);
  ++h->calls;
  if (h->fail_after >= 0 && h->calls > h->fail_after) return nullptr;
  char* p = static_cast<char*>(ptr) - kHeader;
  size_t old;
  std::memcpy(&old, p, sizeof old);
  char* q = static_cast<char*>(std::realloc(p, n + kHeader));
  if (!q) return nullptr;
  std::memcpy(q, &n, sizeof n);
  h->live = h->live - old + n;
  if (h->live > h->peak) h->peak = h->live;
  return q + kHeader;
}

// An stc_allocator over h (user, alloc, realloc, free).
inline stc_allocator allocator_of(Heap* h) { return stc_allocator{h, heap_alloc, heap_realloc, heap_free}; }

}  // namespace testheap
