// Fallible growable arrays of trivially copyable values, and IdVec: a column indexed only by
// one typed id (OpenVolumeMesh style), so a HexId can never index a face column by mistake.
#pragma once
#include <cstring>
#include <type_traits>

#include "stc/core/alloc.h"
#include "stc/core/ids.h"

namespace stc {

template <class T>
class Vec {
  static_assert(std::is_trivially_copyable<T>::value, "Vec holds trivially copyable values");

 public:
  Vec() : alloc_(&default_alloc()) {}
  explicit Vec(Alloc& a) : alloc_(&a) {}
  Vec(const Vec&) = delete;
  Vec& operator=(const Vec&) = delete;
  Vec(Vec&& o) noexcept : alloc_(o.alloc_), p_(o.p_), n_(o.n_), cap_(o.cap_) {
    o.p_ = nullptr;
    o.n_ = o.cap_ = 0;
  }
  Vec& operator=(Vec&& o) noexcept {
    if (this != &o) {
      reset();
      alloc_ = o.alloc_;
      p_ = o.p_;
      n_ = o.n_;
      cap_ = o.cap_;
      o.p_ = nullptr;
      o.n_ = o.cap_ = 0;
    }
    return *this;
  }
  ~Vec() { reset(); }

  void set_alloc(Alloc& a) {
    reset();
    alloc_ = &a;
  }
  Alloc& alloc() const { return *alloc_; }

  [[nodiscard]] bool reserve(size_t cap) {
    if (cap <= cap_) return true;
    void* q = alloc_->reallocate(p_, cap_ * sizeof(T), cap * sizeof(T));
    if (!q) return false;
    p_ = static_cast<T*>(q);
    cap_ = cap;
    return true;
  }
  // Growing a non-empty array reserves geometrically, as push_back does: arrays grown a few
  // items at a time through resize (6 links per new hex) are not reallocated at every step.
  [[nodiscard]] bool resize(size_t n) {
    if (n > cap_ && !reserve(n > cap_ + cap_ / 2 || cap_ == 0 ? n : cap_ + cap_ / 2)) return false;
    n_ = n;
    return true;
  }
  [[nodiscard]] bool resize(size_t n, const T& fill) {
    const size_t old = n_;
    if (!resize(n)) return false;
    for (size_t i = old; i < n; ++i) p_[i] = fill;
    return true;
  }
  [[nodiscard]] bool assign(size_t n, const T& fill) {
    n_ = 0;
    return resize(n, fill);
  }
  [[nodiscard]] bool push_back(const T& v) {
    // v may be an element of this array (v.push_back(v[0])): copied before a growth frees it.
    const T keep = v;
    if (n_ == cap_ && !reserve(cap_ < 8 ? 8 : cap_ + cap_ / 2)) return false;
    p_[n_++] = keep;
    return true;
  }
  [[nodiscard]] bool append(const T* v, size_t count) {
    if (n_ + count > cap_ && !reserve(n_ + count > cap_ + cap_ / 2 ? n_ + count : cap_ + cap_ / 2))
      return false;
    if (count) memcpy(p_ + n_, v, count * sizeof(T));
    n_ += count;
    return true;
  }
  [[nodiscard]] bool copy_from(const Vec& o) {
    n_ = 0;
    return append(o.data(), o.size());
  }
  // Gives back the capacity past size() in place (the allocator's realloc shrinks a block
  // without copying it). False when the allocator fails; the array is unchanged then.
  [[nodiscard]] bool shrink_to_fit() {
    if (n_ == cap_) return true;
    if (n_ == 0) {
      reset();
      return true;
    }
    void* q = alloc_->reallocate(p_, cap_ * sizeof(T), n_ * sizeof(T));
    if (!q) return false;
    p_ = static_cast<T*>(q);
    cap_ = n_;
    return true;
  }
  void pop_back() { --n_; }
  void clear() { n_ = 0; }
  void reset() {
    if (p_) alloc_->release(p_, cap_ * sizeof(T));
    p_ = nullptr;
    n_ = cap_ = 0;
  }
  void swap(Vec& o) {
    Vec t(static_cast<Vec&&>(o));
    o = static_cast<Vec&&>(*this);
    *this = static_cast<Vec&&>(t);
  }
  // Takes over o's block (items of another type of the same size), empty: a scratch array
  // whose pages are already touched serves again under another item type. o is left empty.
  template <class U>
  void adopt_storage(Vec<U>& o) {
    static_assert(sizeof(U) == sizeof(T), "adopt_storage keeps the block's item size");
    reset();
    alloc_ = o.alloc_;
    p_ = reinterpret_cast<T*>(o.p_);
    cap_ = o.cap_;
    o.p_ = nullptr;
    o.n_ = o.cap_ = 0;
  }

  size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  size_t capacity_bytes() const { return cap_ * sizeof(T); }
  T* data() { return p_; }
  const T* data() const { return p_; }
  T& operator[](size_t i) { return p_[i]; }
  const T& operator[](size_t i) const { return p_[i]; }
  T& back() { return p_[n_ - 1]; }
  T* begin() { return p_; }
  T* end() { return p_ + n_; }
  const T* begin() const { return p_; }
  const T* end() const { return p_ + n_; }

 private:
  template <class U>
  friend class Vec;
  Alloc* alloc_;
  T* p_ = nullptr;
  size_t n_ = 0, cap_ = 0;
};

// A structure-of-arrays column: values indexed by one id type only.
template <class IdT, class T>
class IdVec {
 public:
  IdVec() = default;
  explicit IdVec(Alloc& a) : v_(a) {}
  void set_alloc(Alloc& a) { v_.set_alloc(a); }

  T& operator[](IdT id) { return v_[id.idx()]; }
  const T& operator[](IdT id) const { return v_[id.idx()]; }
  [[nodiscard]] bool resize(size_t n) { return v_.resize(n); }
  [[nodiscard]] bool resize(size_t n, const T& fill) { return v_.resize(n, fill); }
  [[nodiscard]] bool assign(size_t n, const T& fill) { return v_.assign(n, fill); }
  [[nodiscard]] bool reserve(size_t n) { return v_.reserve(n); }
  // Appends and returns the new id through `out` (invalid id when out of memory).
  [[nodiscard]] bool push_back(const T& v, IdT* out = nullptr) {
    const uint32_t i = static_cast<uint32_t>(v_.size());
    if (!v_.push_back(v)) return false;
    if (out) *out = IdT(i);
    return true;
  }
  [[nodiscard]] bool copy_from(const IdVec& o) { return v_.copy_from(o.v_); }
  void clear() { v_.clear(); }
  void reset() { v_.reset(); }
  size_t size() const { return v_.size(); }
  bool empty() const { return v_.empty(); }
  IdRange<IdT> ids() const { return IdRange<IdT>(static_cast<uint32_t>(v_.size())); }
  T* data() { return v_.data(); }
  const T* data() const { return v_.data(); }
  size_t capacity_bytes() const { return v_.capacity_bytes(); }
  Vec<T>& raw() { return v_; }
  const Vec<T>& raw() const { return v_; }

 private:
  Vec<T> v_;
};

// A read-only view of n consecutive items (a Csr row), for range-for.
template <class T>
struct Span {
  const T* p = nullptr;
  uint32_t n = 0;
  const T* begin() const { return p; }
  const T* end() const { return p + n; }
  uint32_t size() const { return n; }
  bool empty() const { return n == 0; }
  const T& operator[](uint32_t i) const { return p[i]; }
};

// Compressed rows: row r holds items [start[r], start[r+1]) of `items` (chords' hex lists,
// loops' quad lists, 2-cells' STC edge cycles). Rows are addressed by RowId, items are Item.
template <class RowId, class Item>
struct Csr {
  Vec<uint32_t> start;  // size rows+1
  Vec<Item> items;
  void set_alloc(Alloc& a) {
    start.set_alloc(a);
    items.set_alloc(a);
  }
  size_t rows() const { return start.size() ? start.size() - 1 : 0; }
  uint32_t row_size(RowId r) const { return start[r.idx() + 1] - start[r.idx()]; }
  const Item* row(RowId r) const { return items.data() + start[r.idx()]; }
  Item* row(RowId r) { return items.data() + start[r.idx()]; }
  Span<Item> span(RowId r) const { return Span<Item>{row(r), row_size(r)}; }
  uint32_t max_row_size() const {
    uint32_t m = 0;
    for (size_t r = 0; r + 1 < start.size(); ++r) m = start[r + 1] - start[r] > m ? start[r + 1] - start[r] : m;
    return m;
  }
  void clear() {
    start.clear();
    items.clear();
  }
  [[nodiscard]] bool begin_rows() {
    clear();
    return start.push_back(0);
  }
  [[nodiscard]] bool push_item(Item it) { return items.push_back(it); }
  [[nodiscard]] bool end_row() { return start.push_back(static_cast<uint32_t>(items.size())); }
};

}  // namespace stc
