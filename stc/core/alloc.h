// The context's allocator: the host's functions (or malloc), with byte accounting and a limit.
// Every container in stc/ allocates through one of these, so a context frees everything it owns
// and a failing host allocator surfaces as Status::out_of_memory, never as an abort.
#pragma once
#include <cstddef>
#include <cstdint>

namespace stc {

struct HostAllocator {
  void* user = nullptr;
  void* (*alloc)(void* user, size_t size) = nullptr;
  void* (*realloc)(void* user, void* ptr, size_t size) = nullptr;
  void (*free)(void* user, void* ptr) = nullptr;
};

class Alloc {
 public:
  Alloc() = default;
  explicit Alloc(const HostAllocator& host) : host_(host) {}
  Alloc(const Alloc&) = delete;
  Alloc& operator=(const Alloc&) = delete;

  // Returns nullptr on failure or when the byte limit would be exceeded.
  void* allocate(size_t bytes);
  void* reallocate(void* p, size_t old_bytes, size_t new_bytes);
  void release(void* p, size_t bytes);

  size_t live_bytes() const { return live_; }
  size_t peak_bytes() const { return peak_; }
  void reset_peak() { peak_ = live_; }
  // 0 means no limit. Exceeding it makes allocate() fail (reported as out of memory or, by
  // callers that check limit_hit(), as limit_exceeded).
  void set_limit(size_t bytes) { limit_ = bytes; }
  size_t limit() const { return limit_; }
  bool limit_hit() const { return limit_hit_; }
  void clear_limit_hit() { limit_hit_ = false; }

 private:
  HostAllocator host_{};
  size_t live_ = 0, peak_ = 0, limit_ = 0;
  bool limit_hit_ = false;
};

// Default used by objects created outside a context (tests, tools); one per thread.
Alloc& default_alloc();

}  // namespace stc
