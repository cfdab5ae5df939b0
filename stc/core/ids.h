// Typed 32-bit handles for every STC and mesh entity. A handle converts to an index only
// through idx(), and containers (IdVec) accept only their own handle type.
#pragma once
#include <cstdint>

namespace stc {

template <class Tag>
class Id {
 public:
  static constexpr uint32_t kInvalid = 0xffffffffu;
  constexpr Id() : v_(kInvalid) {}
  constexpr explicit Id(uint32_t v) : v_(v) {}
  constexpr uint32_t idx() const { return v_; }
  constexpr bool valid() const { return v_ != kInvalid; }
  static constexpr Id invalid() { return Id(); }
  constexpr bool operator==(Id o) const { return v_ == o.v_; }
  constexpr bool operator!=(Id o) const { return v_ != o.v_; }
  constexpr bool operator<(Id o) const { return v_ < o.v_; }

 private:
  uint32_t v_;
};

// Primal names on the left, STC (dual) names in the comment (the paper's Table 1).
using NodeId = Id<struct NodeTag>;          // mesh node      = STC 3-cell
using EdgeId = Id<struct EdgeTag>;          // mesh edge      = STC 2-cell
using FaceId = Id<struct FaceTag>;          // mesh face      = STC edge
using HexId = Id<struct HexTag>;            // hex element    = STC centroid
using HalfFaceId = Id<struct HalfFaceTag>;  // side of a hex: 6*hex + local face; opposite = ^1
using CornerId = Id<struct CornerTag>;      // corner of a hex: 8*hex + local corner (Exodus order)
using QuadId = Id<struct QuadTag>;          // surface quad   = 2D centroid / whisker root
using ChordId = Id<struct ChordTag>;        // column of hexes
using SheetId = Id<struct SheetTag>;        // dual surface
using LoopId = Id<struct LoopTag>;          // chord of the surface quad mesh
using WedgeId = Id<struct WedgeTag>;
using BlockId = Id<struct BlockTag>;

inline HalfFaceId half_face(HexId h, uint32_t f) { return HalfFaceId(h.idx() * 6u + f); }
inline HexId hex_of(HalfFaceId hf) { return HexId(hf.idx() / 6u); }
inline uint32_t local_face(HalfFaceId hf) { return hf.idx() % 6u; }
inline CornerId corner(HexId h, uint32_t c) { return CornerId(h.idx() * 8u + c); }
inline HexId hex_of(CornerId c) { return HexId(c.idx() / 8u); }
inline uint32_t local_corner(CornerId c) { return c.idx() % 8u; }
// The face across the hex: the next STC edge along the same chord.
inline HalfFaceId opposite(HalfFaceId hf) { return HalfFaceId(hf.idx() ^ 1u); }
// Axis 0,1,2 of a local face (faces 2a and 2a+1 are opposite): the chord of the hex through it.
inline uint32_t axis_of(uint32_t local_face) { return local_face >> 1; }

template <class IdT>
class IdRange {
 public:
  explicit IdRange(uint32_t n) : n_(n) {}
  struct It {
    uint32_t i;
    IdT operator*() const { return IdT(i); }
    It& operator++() {
      ++i;
      return *this;
    }
    bool operator!=(const It& o) const { return i != o.i; }
  };
  It begin() const { return It{0}; }
  It end() const { return It{n_}; }

 private:
  uint32_t n_;
};

}  // namespace stc
