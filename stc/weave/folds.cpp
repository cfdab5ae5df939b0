// count_folds: the pairs of faces of a hex mesh sharing two edges at a node, by sorting the
// faces' node sets and their corners (node with its two neighbours).
#include "stc/weave/folds.h"

#include <algorithm>

#include "stc/core/hex_table.h"
#include "stc/dual/node_hexes.h"

namespace stc {
namespace {

using Key = unsigned __int128;

struct SideKey {
  Key key;       // the face's four nodes, sorted
  uint32_t side; // 6 * hex + local face
};

struct CornerKey {
  Key key;        // (v, min(a, b), max(a, b))
  uint32_t face;  // distinct-face number
  NodeId a, v, b;
};

struct HexKey {
  Key lo;  // sorted nodes 0..3, then 4..7
  Key hi;
};

Key pack4(const uint32_t* n) {
  return (Key(n[0]) << 96) | (Key(n[1]) << 64) | (Key(n[2]) << 32) | Key(n[3]);
}

}  // namespace

Status count_folds(const Hex8* hexes, size_t nh, const NodeId* map, size_t num_nodes,
                   size_t surface_nodes, FoldCount& out, Vec<Fold>* list, size_t list_cap,
                   Alloc& a, Diag& d) {
  out = FoldCount{};
  if (list) list->clear();
  const auto node = [&](NodeId n) { return map ? map[n.idx()] : n; };
  Vec<SideKey> sides(a);
  Vec<HexKey> hk(a);
  Vec<uint32_t> node_hexes(a);
  if (!sides.reserve(6 * nh) || !hk.reserve(nh))
    return d.fail(Status::out_of_memory, "out of memory counting folds of %zu hexes", nh);
  STC_TRY(count_node_hexes(hex_span(hexes, nh, num_nodes), map, node_hexes, d));
  for (size_t h = 0; h < nh; ++h) {
    uint32_t c8[8];
    for (int k = 0; k < 8; ++k) c8[k] = node(hexes[h].n[k]).idx();
    std::sort(c8, c8 + 8);
    if (!hk.push_back(HexKey{pack4(c8), pack4(c8 + 4)}))
      return d.fail(Status::out_of_memory, "out of memory counting folds");
    for (uint32_t f = 0; f < 6; ++f) {
      uint32_t c[4];
      for (int k = 0; k < 4; ++k) c[k] = node(hexes[h].n[hex::kFaceCorners[f][k]]).idx();
      std::sort(c, c + 4);
      if (c[0] == c[1] || c[1] == c[2] || c[2] == c[3]) {
        ++out.degenerate_faces;
        continue;
      }
      if (!sides.push_back(SideKey{pack4(c), uint32_t(6 * h + f)}))
        return d.fail(Status::out_of_memory, "out of memory counting folds");
    }
  }
  for (uint32_t n : node_hexes) out.max_node_hexes = std::max<size_t>(out.max_node_hexes, n);

  // Distinct faces: up to two sides each (a third would be a non-manifold face; its other
  // sides are left out of the same-hex test).
  std::sort(sides.begin(), sides.end(), [](const SideKey& x, const SideKey& y) {
    return x.key != y.key ? x.key < y.key : x.side < y.side;
  });
  Vec<uint32_t> face_side0(a), face_side1(a);
  Vec<CornerKey> corners(a);
  if (!face_side0.reserve(sides.size()) || !face_side1.reserve(sides.size()) ||
      !corners.reserve(2 * sides.size()))
    return d.fail(Status::out_of_memory, "out of memory counting folds");
  for (size_t i = 0; i < sides.size();) {
    size_t j = i + 1;
    while (j < sides.size() && sides[j].key == sides[i].key) ++j;
    const uint32_t fid = uint32_t(face_side0.size());
    const uint32_t s0 = sides[i].side;
    if (!face_side0.push_back(s0) || !face_side1.push_back(j > i + 1 ? sides[i + 1].side : s0))
      return d.fail(Status::out_of_memory, "out of memory counting folds");
    const Hex8& hx = hexes[s0 / 6];
    NodeId c[4];
    for (int k = 0; k < 4; ++k) c[k] = node(hx.n[hex::kFaceCorners[s0 % 6][k]]);
    for (int k = 0; k < 4; ++k) {
      const NodeId p = c[(k + 3) & 3], v = c[k], q = c[(k + 1) & 3];
      const uint32_t lo = std::min(p.idx(), q.idx()), hi = std::max(p.idx(), q.idx());
      const Key key = (Key(v.idx()) << 64) | (Key(lo) << 32) | Key(hi);
      if (!corners.push_back(CornerKey{key, fid, NodeId(lo), v, NodeId(hi)}))
        return d.fail(Status::out_of_memory, "out of memory counting folds");
    }
    i = j;
  }
  out.faces = face_side0.size();

  std::sort(corners.begin(), corners.end(), [](const CornerKey& x, const CornerKey& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  uint32_t last_apex = 0xffffffffu;
  for (size_t i = 0; i < corners.size();) {
    size_t j = i + 1;
    while (j < corners.size() && corners[j].key == corners[i].key) ++j;
    for (size_t x = i; x < j; ++x)
      for (size_t y = x + 1; y < j; ++y) {
        const uint32_t fa = corners[x].face, fb = corners[y].face;
        const uint32_t ha[2] = {face_side0[fa] / 6, face_side1[fa] / 6};
        const uint32_t hb[2] = {face_side0[fb] / 6, face_side1[fb] / 6};
        const bool one_hex = ha[0] == hb[0] || ha[0] == hb[1] || ha[1] == hb[0] || ha[1] == hb[1];
        const int lone = (face_side0[fa] == face_side1[fa]) + (face_side0[fb] == face_side1[fb]);
        ++out.folds;
        if (one_hex) {
          ++out.same_hex;
          continue;
        }
        if (lone == 2) ++out.boundary_both;
        if (lone == 1) ++out.boundary_one;
        const NodeId v = corners[i].v;
        if (v.idx() != last_apex) {
          last_apex = v.idx();
          ++out.apex_nodes;
          if (v.idx() < surface_nodes) ++out.apex_surface;
        }
        if (list && list->size() < list_cap &&
            !list->push_back(Fold{face_side0[fa] / 6, face_side0[fa] % 6, face_side0[fb] / 6,
                                  face_side0[fb] % 6, corners[i].a, v, corners[i].b}))
          return d.fail(Status::out_of_memory, "out of memory listing folds");
      }
    i = j;
  }

  std::sort(hk.begin(), hk.end(), [](const HexKey& x, const HexKey& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
  });
  for (size_t i = 0; i < hk.size();) {
    size_t j = i + 1;
    while (j < hk.size() && hk[j].lo == hk[i].lo && hk[j].hi == hk[i].hi) ++j;
    out.duplicate_hexes += (j - i) * (j - i - 1) / 2;
    i = j;
  }
  return Status::ok;
}

Status count_stc_folds(const Stc& s, size_t surface_nodes, FoldCount& out, Vec<Fold>* list,
                       size_t list_cap, Diag& d) {
  Vec<Hex8> live(s.alloc());
  if (!live.reserve(s.hex_nodes.size()))
    return d.fail(Status::out_of_memory, "out of memory counting folds");
  for (HexId h : s.hex_nodes.ids())
    if ((s.hex_flags[h] & kHexAlive) && !live.push_back(s.hex_nodes[h]))
      return d.fail(Status::out_of_memory, "out of memory counting folds");
  return count_folds(live.data(), live.size(), nullptr, s.node_xyz.size(), surface_nodes, out,
                     list, list_cap, s.alloc(), d);
}

Status fold_trace_step(FoldTrace& t, const Front& f, const Stc& out, OpKind kind, Diag& d) {
  const size_t nh = out.hex_nodes.size();
  size_t nn = f.num_nodes();
  for (size_t h = 0; h < nh; ++h)
    for (NodeId n : out.hex_nodes[HexId(uint32_t(h))].n) nn = std::max<size_t>(nn, n.idx() + 1);
  if (!t.map.resize(nn)) return d.fail(Status::out_of_memory, "out of memory tracing folds");
  for (size_t n = 0; n < nn; ++n)
    t.map[n] = n < f.num_nodes() ? f.find(NodeId(uint32_t(n))) : NodeId(uint32_t(n));
  FoldCount fc;
  STC_TRY(count_folds(out.hex_nodes.data(), nh, t.map.data(), nn, 0, fc, nullptr, 0,
                      t.map.alloc(), d));
  const size_t now = fc.folds - fc.same_hex;
  if (nh < t.last_hexes)  // a way or closing undone: its steps are not the weave's
    while (!t.log.empty() && t.log.back().hexes_after > nh) t.log.pop_back();
  if (!t.log.push_back(FoldTrace::Entry{uint32_t(nh), uint8_t(kind),
                                        int32_t(now) - int32_t(nh < t.last_hexes ? now : t.last)}))
    return d.fail(Status::out_of_memory, "out of memory tracing folds");
  t.last = now;
  t.last_hexes = nh;
  return Status::ok;
}

size_t fold_trace_totals(const FoldTrace& t, long* by_kind) {
  for (int k = 0; k < kOpKinds; ++k) by_kind[k] = 0;
  long total = 0;
  for (const FoldTrace::Entry& e : t.log) {
    by_kind[e.kind] += e.delta;
    total += e.delta;
  }
  return size_t(total < 0 ? 0 : total);
}

}  // namespace stc
