// Degree-2 2-cells (two hexes sharing two faces around an interior edge, paper Section 5, left to
// future work there): counting them, and removing them by pillowing a chord column.
//
// A pillow of a set S of hexes (Mitchell & Tautges, "Pillowing doublets", 1995) shrinks S: every
// node on S's boundary gets an inner copy used by S's hexes, and one new hex joins each boundary
// face of S to its inner copy (a new sheet around S). It adds a hex around every edge of S's
// boundary and changes nothing outside S, so it never lowers an edge degree, and the surface is
// unchanged (a pillow hex on a surface face takes over the surface quad).
//
// Why a column and not the pair itself: when hexes H1, H2 share faces F, G around edge e = u-v,
// their corners at v have the same three edges, so the third faces of H1 and H2 at v (K1, K2)
// share two edges too; a pillow keeps every existing face, so pillowing H1 (or both hexes) fixes
// the degree of e but leaves K1 and K2 sharing two edges, which no hex mesh check accepts
// (hexcheck.py builds vertex links from node pairs). K1 and K1' (H1's third face at u) are the
// faces of H1 across the axis of e: the chord of H1 along that axis goes through both. Pillowing
// the three hexes of that column around H1 (H1 and its neighbours across K1 and K1') puts K1 and
// K1' inside the shrink set, where their nodes are replaced by the inner copies: e gets three
// hexes around it, and no two faces share two edges.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "stc/check/check.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace {

inline bool alive(const Stc& s, HexId h) { return s.hex_flags[h] & kHexAlive; }

struct SideKey {
  uint32_t n[4];
  HalfFaceId hf;
};

bool key_less(const SideKey& a, const SideKey& b) {
  const int c = memcmp(a.n, b.n, sizeof a.n);
  return c != 0 ? c < 0 : a.hf < b.hf;
}

// A face corner: the node and the two neighbours along the face (sorted), and the face.
struct CornerKey {
  uint32_t v, a, b;
  HalfFaceId hf;
};

bool corner_less(const CornerKey& x, const CornerKey& y) {
  if (x.v != y.v) return x.v < y.v;
  if (x.a != y.a) return x.a < y.a;
  if (x.b != y.b) return x.b < y.b;
  return x.hf < y.hf;
}

// Face digons: distinct faces (interior ones once, by their smaller half-face) with the same
// corner key. Each digon reported by one of its half-faces: out gets pairs (hf1, hf2).
Status face_digons(const Stc& s, Vec<HalfFaceId>& out, uint32_t* surface, Diag& d) {
  out.clear();
  *surface = 0;
  Vec<CornerKey> keys(s.alloc());
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    for (uint32_t f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(h, f);
      const Link l = s.link[hf];
      if (l.is_half_face() && l.half_face() < hf) continue;
      const Hex8& hx = s.hex_nodes[h];
      for (int k = 0; k < 4; ++k) {
        const uint32_t v = hx.n[hex::kFaceCorners[f][k]].idx();
        uint32_t a = hx.n[hex::kFaceCorners[f][(k + 1) & 3]].idx(), b = hx.n[hex::kFaceCorners[f][(k + 3) & 3]].idx();
        if (b < a) {
          const uint32_t t = a;
          a = b;
          b = t;
        }
        if (!keys.push_back(CornerKey{v, a, b, hf})) return d.fail(Status::out_of_memory, "out of memory");
      }
    }
  }
  std::sort(keys.begin(), keys.end(), corner_less);
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    const CornerKey &x = keys[i], &y = keys[i + 1];
    if (x.v != y.v || x.a != y.a || x.b != y.b || x.hf == y.hf) continue;
    if (!out.push_back(x.hf) || !out.push_back(y.hf)) return d.fail(Status::out_of_memory, "out of memory");
    *surface += !s.link[x.hf].is_half_face() && !s.link[y.hf].is_half_face();
  }
  return Status::ok;
}

}  // namespace

Status count_degree2(const Stc& s, Degree2Count& out, Diag& d, bool with_digons) {
  out = Degree2Count{};
  if (!s.dual_valid) return d.fail(Status::invalid_argument, "count_degree2 needs the dual");
  const DualIndex& D = s.dual;
  Vec<uint32_t> count(s.alloc());
  if (!count.assign(D.num_edges(), 0u))
    return d.fail(Status::out_of_memory, "out of memory counting 2-cells");
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    for (uint32_t e = 0; e < 12; ++e) ++count[D.hex_edge[h.idx() * 12 + e].idx()];
  }
  for (EdgeId e : D.edge_boundary.ids())
    if (D.edge_boundary[e] == kTwoCellCycle && count[e.idx()] <= 2) ++out.two_cells;
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    HexId nb[6];
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(h, f)];
      nb[f] = l.is_half_face() ? hex_of(l.half_face()) : HexId();
    }
    for (uint32_t f = 0; f < 6; ++f) {
      if (!nb[f].valid() || !(h < nb[f])) continue;
      bool first = true, twice = false;
      for (uint32_t g = 0; g < f; ++g) first &= nb[g] != nb[f];
      for (uint32_t g = f + 1; g < 6; ++g) twice |= nb[g] == nb[f];
      out.hex_pairs += first && twice;
    }
  }
  if (with_digons) {
    Vec<HalfFaceId> digons(s.alloc());
    STC_TRY(face_digons(s, digons, &out.surface_digons, d));
    out.face_digons = static_cast<uint32_t>(digons.size() / 2);
  }
  return Status::ok;
}

Status pillow_hexes(Stc& s, const HexId* set, size_t n, const WedgeOptions& o, WedgeStep& step,
                    Diag& d) {
  const size_t nh0 = s.hex_nodes.size(), nn0 = s.node_xyz.size();
  Vec<uint8_t> in(s.alloc());
  if (!in.assign(nh0, uint8_t(0))) return d.fail(Status::out_of_memory, "out of memory");
  for (size_t i = 0; i < n; ++i) {
    const HexId h = set[i];
    if (!h.valid() || h.idx() >= nh0 || !alive(s, h))
      return d.fail(Status::invalid_argument, "pillow: hex %u is not a live hex", h.idx() + 1);
    in[h.idx()] = 1;
  }
  if (n == 0) return d.fail(Status::invalid_argument, "pillow: no hexes");
  begin_step(step, WedgeOp::pillow);
  step.hex = set[0];
  step.resolved = true;
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  // Boundary faces of S and the nodes on them. The open z face of a wedge in S is not one: the
  // wedge stays a wedge inside the pillow, on the inner copies of its nodes.
  auto boundary = [&](HexId h, uint32_t f) {
    const Link l = s.link[half_face(h, f)];
    return l.is_quad() || (l.is_half_face() && !in[hex_of(l.half_face()).idx()]);
  };
  Vec<uint32_t> copy(s.alloc());
  Vec<Vec3> sum(s.alloc());
  Vec<uint32_t> cnt(s.alloc());
  if (!copy.assign(nn0, 0xffffffffu) || !sum.assign(nn0, Vec3{0, 0, 0}) || !cnt.assign(nn0, 0u))
    return d.fail(Status::out_of_memory, "out of memory");
  Vec<HalfFaceId> faces(s.alloc());
  for (size_t i = 0; i < n; ++i) {
    const HexId h = set[i];
    const Hex8& hx = s.hex_nodes[h];
    Vec3 c{0, 0, 0};
    for (int k = 0; k < 8; ++k) {
      const Vec3 p = s.node_xyz[hx.n[k]];
      c = Vec3{c.x + p.x / 8, c.y + p.y / 8, c.z + p.z / 8};
    }
    for (int k = 0; k < 8; ++k) {
      Vec3& a = sum[hx.n[k].idx()];
      a = Vec3{a.x + c.x, a.y + c.y, a.z + c.z};
      ++cnt[hx.n[k].idx()];
    }
    for (uint32_t f = 0; f < 6; ++f) {
      if (!boundary(h, f)) continue;
      if (!faces.push_back(half_face(h, f))) return d.fail(Status::out_of_memory, "out of memory");
      for (int k = 0; k < 4; ++k) copy[hx.n[hex::kFaceCorners[f][k]].idx()] = 0;
    }
  }
  // Inner copies half way toward the mean centre of S's hexes at the node.
  Status st = Status::ok;
  for (uint32_t v = 0; v < nn0 && st == Status::ok; ++v) {
    if (copy[v] != 0) continue;
    const Vec3 p = s.node_xyz[NodeId(v)], c{sum[v].x / cnt[v], sum[v].y / cnt[v], sum[v].z / cnt[v]};
    NodeId id;
    st = append_node(s, Vec3{0.5 * (p.x + c.x), 0.5 * (p.y + c.y), 0.5 * (p.z + c.z)}, &id, d);
    copy[v] = id.idx();
  }
  // One pillow hex per boundary face: bottom ring the inner copies of the face's corners, top
  // ring the corners (its z+ is the old face, facing the same way).
  Vec<HexId> pil(s.alloc());
  Vec<Link> around(s.alloc());
  for (size_t i = 0; i < faces.size() && st == Status::ok; ++i) {
    const HexId h = hex_of(faces[i]);
    const uint32_t f = local_face(faces[i]);
    Hex8 ph;
    for (int k = 0; k < 4; ++k) {
      const NodeId v = s.hex_nodes[h].n[hex::kFaceCorners[f][k]];
      ph.n[k] = NodeId(copy[v.idx()]);
      ph.n[4 + k] = v;
    }
    HexId id;
    st = append_hex(s, ph, s.hex_block[h], uint8_t(kHexAlive), &id, d);
    if (st == Status::ok && (!pil.push_back(id) || !around.push_back(s.link[faces[i]])))
      st = d.fail(Status::out_of_memory, "out of memory");
  }
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  for (size_t i = 0; i < n; ++i) {
    Hex8& hx = s.hex_nodes[set[i]];
    for (int k = 0; k < 8; ++k)
      if (copy[hx.n[k].idx()] != 0xffffffffu && hx.n[k].idx() < nn0) hx.n[k] = NodeId(copy[hx.n[k].idx()]);
  }
  for (size_t i = 0; i < faces.size(); ++i) {
    s.link[faces[i]] = Link::open();
    if (!around[i].is_open()) link_sides(s, half_face(pil[i], 5), around[i]);
    link_sides(s, half_face(pil[i], 4), Link::to(faces[i]));
  }
  // The pillow hexes' side faces meet pairwise along the edges of S's boundary.
  Vec<SideKey> keys(s.alloc());
  for (HexId p : pil)
    for (uint32_t f = 0; f < 4; ++f) {
      SideKey k;
      for (int j = 0; j < 4; ++j) k.n[j] = s.hex_nodes[p].n[hex::kFaceCorners[f][j]].idx();
      std::sort(k.n, k.n + 4);
      k.hf = half_face(p, f);
      if (!keys.push_back(k)) {
        Diag scratch;
        (void)snap.restore(s, scratch);
        return d.fail(Status::out_of_memory, "out of memory");
      }
    }
  std::sort(keys.begin(), keys.end(), key_less);
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && memcmp(keys[j].n, keys[i].n, sizeof keys[i].n) == 0) ++j;
    if (j - i != 2) {
      Diag scratch;
      (void)snap.restore(s, scratch);
      return d.fail(Status::invalid_argument,
                    "pillow: the boundary of the %zu hexes is not a closed surface (an edge in %zu "
                    "boundary faces)",
                    n, j - i);
    }
    link_sides(s, keys[i].hf, Link::to(keys[i + 1].hf));
    i = j;
  }
  step.node_a = NodeId(uint32_t(nn0));
  return finish_wedge_step(s, snap, o, step, d);
}

Status pillow_hex(Stc& s, HexId h, const WedgeOptions& o, WedgeStep& step, Diag& d) {
  return pillow_hexes(s, &h, 1, o, step, d);
}

Status remove_degree2(Stc& s, const WedgeOptions& o, uint32_t* found, uint32_t* pillows, Diag& d) {
  *found = 0;
  *pillows = 0;
  if (!s.dual_valid) STC_TRY(build_wedge_dual(s, d));
  Degree2Count dc;
  STC_TRY(count_degree2(s, dc, d, true));
  *found = dc.two_cells;
  // One pair at a time (the first, in 2-cell order): its column pillowed, the dual rebuilt. A
  // column pillow fixes every degree-2 2-cell along it, and never makes one.
  for (uint32_t round = 0; round < 4 * dc.two_cells + 4 && dc.two_cells; ++round) {
    const DualIndex& D = s.dual;
    Vec<uint32_t> count(s.alloc()), who(s.alloc());
    if (!count.assign(D.num_edges(), 0u) || !who.assign(D.num_edges() * 2, 0xffffffffu))
      return d.fail(Status::out_of_memory, "out of memory finding degree-2 2-cells");
    for (HexId h : s.hex_nodes.ids()) {
      if (!alive(s, h)) continue;
      for (uint32_t e = 0; e < 12; ++e) {
        const uint32_t id = D.hex_edge[h.idx() * 12 + e].idx();
        if (count[id] < 2) who[id * 2 + count[id]] = h.idx() * 12 + e;
        ++count[id];
      }
    }
    bool done = false;
    for (EdgeId e : D.edge_boundary.ids()) {
      if (done || D.edge_boundary[e] != kTwoCellCycle || count[e.idx()] != 2) continue;
      // A segment of either hex's chord column along the axis of the shared edge: the hex and
      // its neighbours across its two faces perpendicular to that axis (both must be interior
      // faces: a surface face cannot be moved inside the shrink set), free of wedges and of the
      // other hex of the pair.
      for (int k = 0; k < 2 && !done; ++k) {
        const uint32_t inc = who[e.idx() * 2 + k], other = who[e.idx() * 2 + 1 - k] / 12;
        const HexId h(inc / 12);
        const uint32_t axis = uint32_t(hex::edge_axis(int(inc % 12)));
        HexId col[3] = {h, HexId(), HexId()};
        bool usable = !(s.hex_flags[h] & kHexWedge);
        for (uint32_t side = 0; side < 2 && usable; ++side) {
          const Link l = s.link[half_face(h, 2 * axis + side)];
          usable = l.is_half_face();
          if (!usable) break;
          const HexId x = hex_of(l.half_face());
          usable = !(s.hex_flags[x] & kHexWedge) && x.idx() != other && x != h && x != col[1];
          col[1 + side] = x;
        }
        if (!usable) continue;
        WedgeStep step;
        step.index = *pillows;
        STC_TRY(pillow_hexes(s, col, 3, o, step, d));
        ++*pillows;
        done = true;
      }
    }
    if (!done) break;
    STC_TRY(count_degree2(s, dc, d, true));
  }
  // Face digons left: the two hexes across an interior face of the digon are pillowed, which
  // moves that face inside the shrink set.
  for (uint32_t round = 0; round < 64 && !dc.two_cells && dc.face_digons > dc.surface_digons; ++round) {
    Vec<HalfFaceId> digons(s.alloc());
    uint32_t surface = 0;
    STC_TRY(face_digons(s, digons, &surface, d));
    bool done = false;
    for (size_t i = 0; i < digons.size() && !done; ++i) {
      const HalfFaceId hf = digons[i];
      const Link l = s.link[hf];
      if (!l.is_half_face()) continue;
      const HexId pair[2] = {hex_of(hf), hex_of(l.half_face())};
      if ((s.hex_flags[pair[0]] & kHexWedge) || (s.hex_flags[pair[1]] & kHexWedge) || pair[0] == pair[1])
        continue;
      WedgeStep step;
      step.index = *pillows;
      STC_TRY(pillow_hexes(s, pair, 2, o, step, d));
      ++*pillows;
      done = true;
    }
    if (!done) break;
    STC_TRY(count_degree2(s, dc, d, true));
  }
  if (!dc.two_cells && dc.face_digons)
    return d.fail(Status::unsupported,
                  "%u pairs of faces share two edges (%u of them pairs of surface quads, which only "
                  "a change of the surface removes)",
                  dc.face_digons, dc.surface_digons);
  if (dc.two_cells)
    return d.fail(Status::unsupported,
                  "%u degree-2 2-cells are left: neither hex of a pair has a column segment to "
                  "pillow (a surface face across it, or a wedge or the other hex of the pair in it)",
                  dc.two_cells);
  return Status::ok;
}

}  // namespace stc
