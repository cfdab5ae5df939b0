// check_stc: the validator of every invariant the paper (Section 2) and the design notes state,
// reporting the first broken one by name with 1-based entity ids. It recomputes what it checks
// its own way (2-cells by node pairs, faces by sorted node sets) rather than trusting build_dual.
//
// Invariants, in the order checked (name: meaning):
//  sizes                 column sizes agree (6 links per hex, a quad_link per quad, ...)
//  hex-nodes, quad-nodes node ids in range
//  hex-corners-distinct  a hex repeats no node (wedge hexes, kHexWedge, are exempt)
//  link-range            a link names an existing half-face or quad
//  link-self             a half-face does not link to itself
//  link-dead             no link to a removed hex
//  link-symmetry         link[link[hf]] == hf
//  quad-link-symmetry    link[hf] == quad q  <=>  quad_link[q] == hf
//  no-open-link          (finished) every hex side is linked: boundary = surface
//  quad-linked           (finished) every surface quad is on a hex
//  link-nodes            linked sides are the same quad in opposite orientations
//  quad-nodes-match      a side on a surface quad has its corners in the same cyclic order
//  face-in-two-hexes     a face (node set) is on at most two hex sides, which are linked
//  two-cell-degree       (strict) no interior 2-cell of two hexes; no wedge hex
//  dual-sizes            the dual's columns agree with the primal and each other
//  centroid-slots        each centroid lies on three chords and three sheet slots
//  two-cell-nodes        every incidence of a 2-cell has its two nodes; edge_a < edge_b
//  two-cell-cycle        the STC edges around a 2-cell form one cycle (interior) or one chain
//                        with both ends on the surface (open ends allowed when partial), and
//                        the 2-cell has no other incidences; edge_boundary says which
//  two-cell-distinct     one 2-cell per node pair
//  two-cell-sheet        all incidences of a 2-cell are on its sheet
//  chord-steps           consecutive centroids of a chord share exactly the STC edge the chord
//                        crosses; each slot is on the chord hex_chord says; each slot once
//  chord-ends            open chords end on their two surface quads, blind chords close
//  chord-complete        (finished) no chord ends on an open link
//  chord-sheets          each chord lies in its two sheets (one sheet twice if on a self-sheet)
//  chord-flags           blind / self-intersecting / on-self-sheet flags are right
//  quad-one-chord        every surface quad is the end of exactly one chord
//  sheet-hexes, sheet-chords, sheet-self-intersecting, sheet-euler  the sheet lists and counts
//  loop-quads            each quad slot is on one loop; consecutive quads share the crossed edge
//  loop-closed           (finished) every loop is a cycle
//  loop-sheet            every loop bounds its sheet (each edge it crosses is on that sheet)
//  vertex-link           (finished) the 2-cells around each 3-cell bound a ball: the hexes at a
//                        node are connected through faces at the node, and its link has Euler
//                        characteristic 2 (a sphere, interior node) or 1 (a disk, boundary node)
//  face-digon            (strict) no two distinct faces share the two edges at one of their
//                        corners (three nodes): the link of that node would have two edges
//                        between the same two vertices, which Euler counting cannot see and a
//                        mesh checker building links from node pairs rejects
#include "stc/check/check.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <initializer_list>

namespace stc {
namespace {

constexpr uint32_t kNone = 0xffffffffu;
const char* const kFaceNames[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};

Status broken(Diag& d, const char* name, const char* fmt, ...)
    __attribute__((format(printf, 3, 4)));
Status broken(Diag& d, const char* name, const char* fmt, ...) {
  char buf[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return d.fail(Status::invalid_stc, "invariant '%s' broken: %s", name, buf);
}

// "half-face 17 (hex 3 face 5 z-)", 1-based.
struct HfText {
  char s[80];
  explicit HfText(uint32_t hf) {
    snprintf(s, sizeof s, "half-face %u (hex %u face %u %s)", hf + 1, hf / 6 + 1, hf % 6 + 1,
             kFaceNames[hf % 6]);
  }
};

struct LinkText {
  char s[96];
  explicit LinkText(Link l) {
    if (l.is_open())
      snprintf(s, sizeof s, "nothing (open)");
    else if (l.is_quad())
      snprintf(s, sizeof s, "quad %u", l.quad().idx() + 1);
    else
      snprintf(s, sizeof s, "%s", HfText(l.half_face().idx()).s);
  }
};

inline bool alive(const Stc& s, uint32_t h) { return s.hex_flags[HexId(h)] & kHexAlive; }
inline bool wedge(const Stc& s, uint32_t h) { return s.hex_flags[HexId(h)] & kHexWedge; }

inline void side_nodes(const Stc& s, uint32_t hf, uint32_t* c) {
  const Hex8& hx = s.hex_nodes[HexId(hf / 6)];
  for (int i = 0; i < 4; ++i) c[i] = hx.n[hex::kFaceCorners[hf % 6][i]].idx();
}

inline uint32_t uf_find(uint32_t* p, uint32_t x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

// ---- primal -----------------------------------------------------------------------------

template <class T, class Less>
void sort_small(T* b, T* e, Less less) {
  if (e - b > 32) {
    std::sort(b, e, less);
    return;
  }
  for (T* i = b + 1; i < e; ++i) {
    const T x = *i;
    T* j = i;
    for (; j > b && less(x, j[-1]); --j) *j = j[-1];
    *j = x;
  }
}


// face-digon (strict): faces (interior ones once) keyed by each corner and its two neighbours;
// equal keys of distinct faces are a digon. Gathered around each 2-cell by check_two_cells
// (digons_around) and reported by check_stc in the order of the invariants, after the dual's
// checks; the first in node order, then (a, b), then the two smallest faces.
struct DigonKey {
  uint32_t a, b, hf;
};
struct Digons {
  bool found = false, out_of_memory = false;
  uint32_t v = 0;
  DigonKey x{}, y{};
};

Status check_corners_and_faces(const Stc& s, uint32_t flags, Diag& d) {
  const bool partial = flags & kCheckPartial, strict = flags & kCheckStrict;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    if (wedge(s, h)) {
      if (strict) return broken(d, "two-cell-degree", "hex %u is a wedge", h + 1);
      continue;
    }
    const Hex8& hx = s.hex_nodes[HexId(h)];
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < i; ++j)
        if (hx.n[i] == hx.n[j])
          return broken(d, "hex-corners-distinct", "hex %u has node %u at corners %d and %d", h + 1,
                        hx.n[i].idx() + 1, j + 1, i + 1);
  }
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    for (uint32_t f = 0; f < 6; ++f) {
      const uint32_t hf = h * 6 + f;
      const Link l = s.link[HalfFaceId(hf)];
      if (l.is_open() && !partial)
        return broken(d, "no-open-link", "%s is linked to nothing", HfText(hf).s);
      uint32_t c[4];
      side_nodes(s, hf, c);
      if (l.is_half_face()) {
        const uint32_t t = l.half_face().idx();
        if (t < hf) continue;
        uint32_t e[4];
        side_nodes(s, t, e);
        bool ok = false;
        for (int k = 0; k < 4 && !ok; ++k)
          ok = e[0] == c[k] && e[1] == c[(k + 3) & 3] && e[2] == c[(k + 2) & 3] &&
               e[3] == c[(k + 1) & 3];
        if (!ok)
          return broken(d, "link-nodes",
                        "%s (nodes %u %u %u %u) links to %s (nodes %u %u %u %u): not the same "
                        "quad in opposite orientations",
                        HfText(hf).s, c[0] + 1, c[1] + 1, c[2] + 1, c[3] + 1, HfText(t).s, e[0] + 1,
                        e[1] + 1, e[2] + 1, e[3] + 1);
        if (strict && t / 6 != h) {
          // Two hexes sharing two faces: a degree-2 2-cell around their common edge.
          for (uint32_t g = f + 1; g < 6; ++g) {
            const Link m = s.link[HalfFaceId(h * 6 + g)];
            if (m.is_half_face() && m.half_face().idx() / 6 == t / 6)
              return broken(d, "two-cell-degree", "hexes %u and %u share two faces (%u and %u)",
                            h + 1, t / 6 + 1, f + 1, g + 1);
          }
        }
      } else if (l.is_quad()) {
        const Quad4& q = s.quad_nodes[l.quad()];
        bool ok = false;
        for (int k = 0; k < 4 && !ok; ++k)
          ok = q.n[0].idx() == c[k] && q.n[1].idx() == c[(k + 1) & 3] &&
               q.n[2].idx() == c[(k + 2) & 3] && q.n[3].idx() == c[(k + 3) & 3];
        if (!ok)
          return broken(d, "quad-nodes-match",
                        "%s (nodes %u %u %u %u) is on quad %u (nodes %u %u %u %u): not the same "
                        "quad in the same orientation",
                        HfText(hf).s, c[0] + 1, c[1] + 1, c[2] + 1, c[3] + 1, l.quad().idx() + 1,
                        q.n[0].idx() + 1, q.n[1].idx() + 1, q.n[2].idx() + 1, q.n[3].idx() + 1);
      }
    }
  }
  if (!partial)
    for (uint32_t q = 0; q < nq; ++q)
      if (!s.quad_link[QuadId(q)].valid())
        return broken(d, "quad-linked", "surface quad %u is on no hex", q + 1);
  // face-in-two-hexes: the sides in the order of their sorted node sets (then half-face), node
  // by node: each side is taken at its smallest node, and each node's few sides are sorted in
  // place. Linear: the sides are bucketed by that node with a counting sort, in hex order.
  struct Key {
    uint32_t n[4];
    uint32_t hf;
  };
  const auto key_less = [](const Key& a, const Key& b) {
    if (a.n[1] != b.n[1]) return a.n[1] < b.n[1];
    if (a.n[2] != b.n[2]) return a.n[2] < b.n[2];
    if (a.n[3] != b.n[3]) return a.n[3] < b.n[3];
    return a.hf < b.hf;
  };
  const auto same_nodes = [](const Key& a, const Key& b) {
    return a.n[0] == b.n[0] && a.n[1] == b.n[1] && a.n[2] == b.n[2] && a.n[3] == b.n[3];
  };
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  const Hex8* hxs = s.hex_nodes.data();
  Vec<uint32_t> start(s.alloc()), items(s.alloc());
  const auto smallest = [hxs](uint32_t h, uint32_t f) {
    const uint8_t* fc = hex::kFaceCorners[f];
    const uint32_t a = hxs[h].n[fc[0]].idx(), b = hxs[h].n[fc[1]].idx();
    const uint32_t c = hxs[h].n[fc[2]].idx(), e = hxs[h].n[fc[3]].idx();
    const uint32_t x = a < b ? a : b, y = c < e ? c : e;
    return x < y ? x : y;
  };
  if (!start.assign(size_t(nn) + 1, 0u))
    return d.fail(Status::out_of_memory, "out of memory checking faces");
  uint32_t* st = start.data();
  uint32_t sides = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    for (uint32_t f = 0; f < 6; ++f) ++st[smallest(h, f) + 1];
    sides += 6;
  }
  for (uint32_t v = 0; v < nn; ++v) st[v + 1] += st[v];
  if (!items.resize(sides)) return d.fail(Status::out_of_memory, "out of memory checking faces");
  uint32_t* si = items.data();
  for (uint32_t h = 0; h < nh; ++h) {  // placed through start[v], which ends at bucket v + 1
    if (!alive(s, h)) continue;
    for (uint32_t f = 0; f < 6; ++f) si[st[smallest(h, f)]++] = h * 6 + f;
  }
  for (uint32_t v = nn; v > 0; --v) st[v] = st[v - 1];
  st[0] = 0;
  Vec<Key> keys(s.alloc());
  for (uint32_t v = 0; v < nn; ++v) {
    keys.clear();
    for (uint32_t it = start[v]; it < start[v + 1]; ++it) {
      const uint32_t hf = items[it];
      const uint8_t* fc = hex::kFaceCorners[hf % 6];
      const Hex8& hx = hxs[hf / 6];
      Key k;
      for (int i = 0; i < 4; ++i) k.n[i] = hx.n[fc[i]].idx();
      // Sorting network of four.
      const auto cs = [&](int i, int j) {
        if (k.n[j] < k.n[i]) {
          const uint32_t x = k.n[i];
          k.n[i] = k.n[j];
          k.n[j] = x;
        }
      };
      cs(0, 1);
      cs(2, 3);
      cs(0, 2);
      cs(1, 3);
      cs(1, 2);
      k.hf = hf;
      if (!keys.push_back(k)) return d.fail(Status::out_of_memory, "out of memory checking faces");
    }
    sort_small(keys.begin(), keys.end(), key_less);
    for (size_t i = 0; i < keys.size();) {
      size_t j = i + 1;
      while (j < keys.size() && same_nodes(keys[j], keys[i])) ++j;
      const Key& k = keys[i];
      if (j - i > 2)
        return broken(d, "face-in-two-hexes", "the face %u %u %u %u is on %zu hex sides: %s, %s, %s",
                      k.n[0] + 1, k.n[1] + 1, k.n[2] + 1, k.n[3] + 1, j - i, HfText(k.hf).s,
                      HfText(keys[i + 1].hf).s, HfText(keys[i + 2].hf).s);
      if (j - i == 2) {
        const Link a = s.link[HalfFaceId(k.hf)], b = s.link[HalfFaceId(keys[i + 1].hf)];
        const bool paired = a.is_half_face() && a.half_face().idx() == keys[i + 1].hf;
        const bool front = partial && !a.is_half_face() && !b.is_half_face();
        if (!paired && !front && !wedge(s, k.hf / 6))
          return broken(d, "face-in-two-hexes",
                        "%s and %s are on the same nodes %u %u %u %u but not linked to each other",
                        HfText(k.hf).s, HfText(keys[i + 1].hf).s, k.n[0] + 1, k.n[1] + 1,
                        k.n[2] + 1, k.n[3] + 1);
      }
      i = j;
    }
  }
  return Status::ok;
}

// ---- dual ---------------------------------------------------------------------------------

Status check_dual_sizes(const Stc& s, Diag& d) {
  const DualIndex& D = s.dual;
  const size_t nh = s.hex_nodes.size(), nq = s.quad_nodes.size();
  const size_t ne = D.edge_a.size(), nc = D.chord_flags.size(), ns = D.sheet_euler.size(),
               nl = D.loop_sheet.size();
  struct Row {
    const char* what;
    size_t have, want;
  } rows[] = {
      {"hex_edge", D.hex_edge.size(), nh * 12},
      {"hex_chord", D.hex_chord.size(), nh * 3},
      {"hex_sheet", D.hex_sheet.size(), nh * 3},
      {"edge_b", D.edge_b.size(), ne},
      {"edge_boundary", D.edge_boundary.size(), ne},
      {"chord_steps rows", D.chord_steps.rows(), nc},
      {"chord_sheet_a", D.chord_sheet_a.size(), nc},
      {"chord_sheet_b", D.chord_sheet_b.size(), nc},
      {"chord_end_a", D.chord_end_a.size(), nc},
      {"chord_end_b", D.chord_end_b.size(), nc},
      {"quad_chord", D.quad_chord.size(), nq},
      {"sheet_hexes rows", D.sheet_hexes.rows(), ns},
      {"sheet_chords rows", D.sheet_chords.rows(), ns},
      {"sheet_loops rows", D.sheet_loops.rows(), ns},
      {"sheet_self_intersecting", D.sheet_self_intersecting.size(), ns},
      {"sheet_two_cells", D.sheet_two_cells.size(), ns},
      {"loop_quads rows", D.loop_quads.rows(), nl},
      {"loop_flags", D.loop_flags.size(), nl},
      {"loop_slots", D.loop_slots.size(), D.loop_quads.items.size()},
      {"quad_loop", D.quad_loop.size(), nq * 2},
      {"quad_adj", D.quad_adj.size(), nq * 4},
  };
  for (const Row& r : rows)
    if (r.have != r.want)
      return broken(d, "dual-sizes", "%s has %zu entries, expected %zu", r.what, r.have, r.want);
  // The optional 2-cell index (build_two_cell_index) is empty or complete.
  if (!D.edge_sheet.empty() && D.edge_sheet.size() != ne)
    return broken(d, "dual-sizes", "edge_sheet has %zu entries, expected 0 or %zu",
                  D.edge_sheet.size(), ne);
  if (D.edge_faces.rows() != 0 && D.edge_faces.rows() != ne)
    return broken(d, "dual-sizes", "edge_faces has %zu rows, expected 0 or %zu",
                  D.edge_faces.rows(), ne);
  // Compressed rows must be monotone and end at their item count.
  struct CsrView {
    const char* what;
    const Vec<uint32_t>* start;
    size_t items;
  } csrs[] = {
      {"chord_steps", &D.chord_steps.start, D.chord_steps.items.size()},
      {"sheet_hexes", &D.sheet_hexes.start, D.sheet_hexes.items.size()},
      {"sheet_chords", &D.sheet_chords.start, D.sheet_chords.items.size()},
      {"sheet_loops", &D.sheet_loops.start, D.sheet_loops.items.size()},
      {"loop_quads", &D.loop_quads.start, D.loop_quads.items.size()},
  };
  for (const CsrView& c : csrs) {
    const Vec<uint32_t>& st = *c.start;
    if (st.empty() || st[0] != 0 || st[st.size() - 1] != c.items)
      return broken(d, "dual-sizes", "%s rows do not cover its %zu items", c.what, c.items);
    for (size_t i = 1; i < st.size(); ++i)
      if (st[i] < st[i - 1])
        return broken(d, "dual-sizes", "%s row %zu ends before it starts", c.what, i);
  }
  return Status::ok;
}

// One 2-cell walked by node pairs from incidence (h, e): calls visit(h, e) for each hex edge on
// it and cross(h, e, t, link) for each side it tries to leave a hex through (hex::kEdgeFaces[e]
// [t]: every STC edge around the 2-cell once, and a chain's two end sides), returns the
// TwoCellKind, or -1 if the rotation does not close up within `limit` steps.
template <class Visit, class Cross>
int walk_two_cell(const Stc& s, uint32_t h0, uint32_t e0, size_t limit, Visit visit, Cross cross) {
  const EdgeFaceTable& T = edge_face_table();
  const Hex8& h0x = s.hex_nodes[HexId(h0)];
  const NodeId na = h0x.n[hex::kEdgeCorners[e0][0]], nb = h0x.n[hex::kEdgeCorners[e0][1]];
  int kind = kTwoCellCycle;
  size_t steps = 0;
  for (int dir = 1; dir >= 0; --dir) {
    uint32_t h = h0, e = e0, t = uint32_t(dir);
    if (dir == 1) visit(h, e);
    for (;;) {
      const Link l = s.link[half_face(HexId(h), hex::kEdgeFaces[e][t])];
      cross(h, e, t, l);
      if (!l.is_half_face()) {
        if (l.is_open())
          kind = kTwoCellOpen;
        else if (kind == kTwoCellCycle)
          kind = kTwoCellSurface;
        break;
      }
      const uint32_t o = l.half_face().idx(), h2 = o / 6, f2 = o % 6;
      const Hex8& hx = s.hex_nodes[HexId(h2)];
      uint32_t j = 4;
      for (uint32_t k = 0; k < 4 && j == 4; ++k) {
        const int ek = hex::kFaceEdges[f2][k];
        const NodeId a = hx.n[hex::kEdgeCorners[ek][0]], b = hx.n[hex::kEdgeCorners[ek][1]];
        if ((a == na && b == nb) || (a == nb && b == na)) j = k;
      }
      if (j == 4 || ++steps > limit) return -1;
      h = h2;
      e = uint32_t(hex::kFaceEdges[f2][j]);
      t = T.other_t[f2][j];
      if (h == h0 && e == e0) {
        if (dir == 1) return kTwoCellCycle;
        return -1;  // walking back reached the start: the forward walk should have closed
      }
      visit(h, e);
    }
    if (dir == 1 && kind == kTwoCellCycle) return kind;
  }
  return kind;
}

// face-digon around one 2-cell: a digon's two faces share the mesh edges v-a and v-b, so both
// are sides around the 2-cell of v-a, and so is every face with that key at v. After the
// dual's checks every hex side on the edge v-a is a side of the walked ring, so the digons
// found here are the ones the faces keyed at each node give. Each face is taken once, by its
// smaller side (a boundary or open side is its own), at each end v of the edge, keyed by its
// other neighbour w of v (digon_side); the smallest digon (node, then a < b, then the two smallest faces) is
// kept, as the node order of keys reported it.
struct DigonSide {
  uint32_t w, hf;
};
struct DigonRing {
  // The faces at the edge's smaller node (0) and larger node (1): n[q] of at[q], which is
  // sized beforehand for the 2-cell (one entry per side crossed).
  Vec<DigonSide> at[2];
  uint32_t n[2] = {0, 0};
  explicit DigonRing(Alloc& a) : at{Vec<DigonSide>(a), Vec<DigonSide>(a)} {}
  bool start(uint32_t sides) {
    n[0] = n[1] = 0;
    return (at[0].size() >= sides || at[0].resize(sides)) &&
           (at[1].size() >= sides || at[1].resize(sides));
  }
};
// other_corner[e][t][q]: in face kEdgeFaces[e][t], the neighbour of edge e's corner q that is
// not on e.
struct DigonTable {
  uint8_t other_corner[12][2][2];
  DigonTable() {
    for (int e = 0; e < 12; ++e)
      for (int t = 0; t < 2; ++t) {
        const uint8_t* fc = hex::kFaceCorners[hex::kEdgeFaces[e][t]];
        for (int q = 0; q < 2; ++q) {
          const int c = hex::kEdgeCorners[e][q], o = hex::kEdgeCorners[e][1 - q];
          int pos = 0;
          while (fc[pos] != c) ++pos;
          const int n1 = fc[(pos + 1) & 3], n3 = fc[(pos + 3) & 3];
          other_corner[e][t][q] = uint8_t(n1 == o ? n3 : n1);
        }
      }
  }
};
const DigonTable& digon_table() {
  static const DigonTable t;
  return t;
}

// The face the walk around the 2-cell of nodes lo < hi crosses from incidence (h, e) through
// hex::kEdgeFaces[e][t], named by its smaller side (at most `sides` calls after
// r.start(sides)).
// Only keys with w above the edge's other node are kept: the digon of node v and neighbours
// a < b is then found once, around the 2-cell of v-a.
inline void digon_side(const Stc& s, const DigonTable& T, uint32_t h, uint32_t e, uint32_t t,
                       Link l, uint32_t lo, uint32_t hi, DigonRing& r) {
  const Hex8& hx = s.hex_nodes[HexId(h)];
  const uint32_t q0 = hx.n[hex::kEdgeCorners[e][0]].idx() == lo ? 0u : 1u;
  uint32_t hf = h * 6 + hex::kEdgeFaces[e][t];
  if (l.is_half_face() && l.half_face().idx() < hf) hf = l.half_face().idx();
  for (uint32_t q = 0; q < 2; ++q) {
    const uint32_t end = q ^ q0, w = hx.n[T.other_corner[e][t][q]].idx();
    if (w > (end ? lo : hi)) r.at[end][r.n[end]++] = DigonSide{w, hf};
  }
}

void digons_around(const DigonRing& r, uint32_t lo, uint32_t hi, Digons& dg) {
  for (uint32_t end = 0; end < 2; ++end) {
    const DigonSide* at = r.at[end].data();
    const uint32_t v = end ? hi : lo, other = end ? lo : hi;
    if (dg.found && v > dg.v) continue;
    const size_t n = r.n[end];
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) {
        if (at[i].w != at[j].w || at[i].hf == at[j].hf) continue;
        const uint32_t w = at[i].w;
        const uint32_t a = other < w ? other : w, b = other < w ? w : other;
        if (dg.found && !(v < dg.v || a < dg.x.a || (a == dg.x.a && b < dg.x.b))) continue;
        uint32_t f1 = kNone, f2 = kNone;  // the group's two smallest faces
        for (size_t k = 0; k < n; ++k) {
          const uint32_t hf = at[k].hf;
          if (at[k].w != w || hf == f1 || hf == f2) continue;
          if (hf < f1) {
            f2 = f1;
            f1 = hf;
          } else if (hf < f2) {
            f2 = hf;
          }
        }
        dg.found = true;
        dg.v = v;
        dg.x = DigonKey{a, b, f1};
        dg.y = DigonKey{a, b, f2};
      }
  }
}

Status check_two_cells(const Stc& s, uint32_t flags, Diag& d, Digons& dg) {
  const bool partial = flags & kCheckPartial, strict = flags & kCheckStrict;
  const DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t ne = static_cast<uint32_t>(D.edge_a.size());
  bool any_wedge = false;
  // face-digon (strict: no wedge hex got here): gathered around each 2-cell as it is walked.
  bool digons = strict && !dg.out_of_memory;
  DigonRing ring(s.alloc());
  const DigonTable& dt = digon_table();
  // Per 2-cell: its hex edges counted, and its first incidence (12 * hex + edge). (Kept apart:
  // one array of both and the first incidence's sheet measured slower at 100^3.)
  Vec<uint32_t> count(s.alloc()), first(s.alloc());
  if (!count.assign(ne, 0u) || !first.assign(ne, kNone))
    return d.fail(Status::out_of_memory, "out of memory checking %u 2-cells", ne);
  for (uint32_t h = 0; h < nh; ++h) {
    const bool live = alive(s, h);
    any_wedge |= live && wedge(s, h);
    for (uint32_t a = 0; a < 3 && live; ++a) {
      if (!D.hex_chord[h * 3 + a].valid() || D.hex_chord[h * 3 + a].idx() >= D.num_chords())
        return broken(d, "centroid-slots", "hex %u has no chord along axis %u", h + 1, a + 1);
      if (!D.hex_sheet[h * 3 + a].valid() || D.hex_sheet[h * 3 + a].idx() >= D.num_sheets())
        return broken(d, "centroid-slots", "hex %u has no sheet across axis %u", h + 1, a + 1);
    }
    const Hex8& hx = s.hex_nodes[HexId(h)];
    for (uint32_t e = 0; e < 12; ++e) {
      const EdgeId id = D.hex_edge[h * 12 + e];
      if (!live) {
        if (id.valid())
          return broken(d, "two-cell-nodes", "removed hex %u is on 2-cell %u", h + 1, id.idx() + 1);
        continue;
      }
      if (!id.valid() || id.idx() >= ne)
        return broken(d, "two-cell-nodes", "edge %u of hex %u is on no 2-cell", e + 1, h + 1);
      const NodeId a = hx.n[hex::kEdgeCorners[e][0]], b = hx.n[hex::kEdgeCorners[e][1]];
      const NodeId lo = a < b ? a : b, hi = a < b ? b : a;
      if (D.edge_a[id] != lo || D.edge_b[id] != hi)
        return broken(d, "two-cell-nodes",
                      "edge %u of hex %u (nodes %u-%u) is on 2-cell %u of nodes %u-%u", e + 1,
                      h + 1, lo.idx() + 1, hi.idx() + 1, id.idx() + 1, D.edge_a[id].idx() + 1,
                      D.edge_b[id].idx() + 1);
      // All incidences of a 2-cell are on one sheet (that of its first incidence).
      if (count[id.idx()]++ == 0) first[id.idx()] = h * 12 + e;
      const uint32_t f0 = first[id.idx()];
      const SheetId want = D.hex_sheet[(f0 / 12) * 3 + hex::edge_axis(int(f0 % 12))];
      const SheetId got = D.hex_sheet[h * 3 + hex::edge_axis(int(e))];
      if (got != want || (!D.edge_sheet.empty() && D.edge_sheet[id] != want))
        return broken(d, "two-cell-sheet",
                      "2-cell %u is on sheet %u (edge %u of hex %u) but its edge %u of hex %u is "
                      "on sheet %u%s",
                      id.idx() + 1, want.idx() + 1, f0 % 12 + 1, f0 / 12 + 1, e + 1, h + 1,
                      got.idx() + 1, got == want ? " (edge_sheet disagrees)" : "");
    }
  }
  for (uint32_t id = 0; id < ne; ++id) {
    if (!count[id]) return broken(d, "two-cell-cycle", "2-cell %u has no hex edge", id + 1);
    const uint32_t h0 = first[id] / 12, e0 = first[id] % 12;
    uint32_t seen = 0;
    bool foreign = false;
    uint32_t fh = 0, fe = 0;
    const uint32_t lo = D.edge_a[EdgeId(id)].idx(), hi = D.edge_b[EdgeId(id)].idx();
    // The walk below crosses a side per step, its step limit + 1 = count[id] + 2 at most, and
    // a chain's two ends.
    if (digons && !ring.start(count[id] + 4u)) {
      dg.out_of_memory = true;
      digons = false;
    }
    const int kind = walk_two_cell(s, h0, e0, count[id] + 1u, [&](uint32_t h, uint32_t e) {
      ++seen;
      if (D.hex_edge[h * 12 + e].idx() != id && !foreign) {
        foreign = true;
        fh = h;
        fe = e;
      }
    }, [&](uint32_t h, uint32_t e, uint32_t t, Link l) {
      if (digons) digon_side(s, dt, h, e, t, l, lo, hi, ring);
    });
    if (kind < 0)
      return broken(d, "two-cell-cycle",
                    "rotating around 2-cell %u (edge %u of hex %u, nodes %u-%u) does not close "
                    "up",
                    id + 1, e0 + 1, h0 + 1, D.edge_a[EdgeId(id)].idx() + 1,
                    D.edge_b[EdgeId(id)].idx() + 1);
    if (foreign)
      return broken(d, "two-cell-cycle",
                    "rotating around 2-cell %u reaches edge %u of hex %u, which is on 2-cell %u",
                    id + 1, fe + 1, fh + 1, D.hex_edge[fh * 12 + fe].idx() + 1);
    if (seen != count[id])
      return broken(d, "two-cell-cycle",
                    "2-cell %u (nodes %u-%u) has %u hex edges but rotating around it meets %u: "
                    "its STC edges form more than one cycle or chain",
                    id + 1, D.edge_a[EdgeId(id)].idx() + 1, D.edge_b[EdgeId(id)].idx() + 1,
                    count[id], seen);
    if (D.edge_faces.rows()) {  // the optional cyclic order, when filled
      const uint32_t want = kind == kTwoCellCycle ? seen : seen + 1;
      const uint32_t got = D.edge_faces.row_size(EdgeId(id));
      const HalfFaceId* row = D.edge_faces.row(EdgeId(id));
      bool ok = got == want;
      for (uint32_t i = 0; i < got && ok; ++i) {
        ok = row[i].valid() && row[i].idx() < nh * 6;
        bool has = false;
        for (int j = 0; j < 4 && ok; ++j)
          has |= D.hex_edge[hex_of(row[i]).idx() * 12 + hex::kFaceEdges[local_face(row[i])][j]]
                     .idx() == id;
        ok = ok && has;
      }
      if (!ok)
        return broken(d, "two-cell-cycle",
                      "edge_faces of 2-cell %u lists %u STC edges, not the %u sides around it",
                      id + 1, got, want);
    }
    if (kind != D.edge_boundary[EdgeId(id)])
      return broken(d, "two-cell-cycle", "2-cell %u is a %s but edge_boundary says %u", id + 1,
                    kind == kTwoCellCycle ? "cycle" : "chain", D.edge_boundary[EdgeId(id)]);
    if (kind == kTwoCellOpen && !partial)
      return broken(d, "two-cell-cycle", "the chain of 2-cell %u ends on an open link", id + 1);
    if (strict && kind == kTwoCellCycle && seen <= 2)
      return broken(d, "two-cell-degree", "interior 2-cell %u (nodes %u-%u) has %u hexes", id + 1,
                    D.edge_a[EdgeId(id)].idx() + 1, D.edge_b[EdgeId(id)].idx() + 1, seen);
    if (digons) digons_around(ring, lo, hi, dg);
  }
  count.reset();  // not kept through two-cell-distinct's own scratch
  first.reset();
  ring.at[0].reset();
  ring.at[1].reset();
  if (!any_wedge && ne) {
    // two-cell-distinct: the 2-cells grouped by their smaller node (counting sort), a repeated
    // larger node within a group is a repeated pair; the smallest repeated pair is reported.
    const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
    Vec<uint32_t> start(s.alloc()), other(s.alloc()), mark(s.alloc());
    if (!start.assign(size_t(nn) + 1, 0u) || !other.resize(ne) || !mark.assign(nn, kNone))
      return d.fail(Status::out_of_memory, "out of memory checking 2-cells");
    for (uint32_t id = 0; id < ne; ++id) {
      const uint32_t a = D.edge_a[EdgeId(id)].idx(), b = D.edge_b[EdgeId(id)].idx();
      if (a >= nn || b >= nn)
        return broken(d, "two-cell-nodes", "2-cell %u names nodes %u-%u of %u", id + 1, a + 1,
                      b + 1, nn);
      ++start[a + 1];
    }
    for (uint32_t v = 0; v < nn; ++v) start[v + 1] += start[v];
    for (uint32_t id = 0; id < ne; ++id)
      other[start[D.edge_a[EdgeId(id)].idx()]++] = D.edge_b[EdgeId(id)].idx();
    for (uint32_t a = 0, lo = 0; a < nn; ++a) {
      const uint32_t hi = start[a];
      uint32_t dup = kNone;
      for (uint32_t i = lo; i < hi; ++i) {
        const uint32_t b = other[i];
        if (mark[b] == a && b < dup) dup = b;
        mark[b] = a;
      }
      if (dup != kNone)
        return broken(d, "two-cell-distinct", "the mesh edge %u-%u is on two 2-cells", a + 1,
                      dup + 1);
      lo = hi;
    }
  }
  return Status::ok;
}

Status check_chords(const Stc& s, uint32_t flags, Diag& d) {
  const bool partial = flags & kCheckPartial;
  const DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  const uint32_t nc = static_cast<uint32_t>(D.num_chords());
  Vec<uint32_t> ends(s.alloc());
  Vec<uint8_t> self(s.alloc());
  if (!ends.assign(nq, 0u) || !self.assign(nc, uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory checking %u chords", nc);
  size_t steps_total = 0, slots = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    slots += 3;
    const ChordId c0 = D.hex_chord[h * 3], c1 = D.hex_chord[h * 3 + 1], c2 = D.hex_chord[h * 3 + 2];
    if (c0 == c1 || c0 == c2) self[c0.idx()] = 1;
    if (c1 == c2) self[c1.idx()] = 1;
  }
  for (uint32_t c = 0; c < nc; ++c) {
    const ChordId cid(c);
    const uint32_t n = D.chord_steps.row_size(cid);
    const ChordStep* st = D.chord_steps.row(cid);
    const uint8_t fl = D.chord_flags[cid];
    steps_total += n;
    if (n == 0) return broken(d, "chord-steps", "chord %u has no centroid", c + 1);
    SheetId sa = D.chord_sheet_a[cid], sb = D.chord_sheet_b[cid];
    for (uint32_t i = 0; i < n; ++i) {
      if (i + 8 < n && st[i + 8].hex.idx() < nh) {  // a chord's hexes lie far apart: fetch ahead
        const uint32_t h8 = st[i + 8].hex.idx();
        __builtin_prefetch(D.hex_chord.data() + size_t(h8) * 3);
        __builtin_prefetch(D.hex_sheet.data() + size_t(h8) * 3);
        __builtin_prefetch(s.link.data() + size_t(h8) * 6);
        __builtin_prefetch(s.hex_flags.data() + h8);
      }
      const uint32_t h = st[i].hex.idx(), f = st[i].enter_face;
      if (!st[i].hex.valid() || h >= nh || f > 5 || !alive(s, h))
        return broken(d, "chord-steps", "step %u of chord %u is not a live hex side", i + 1, c + 1);
      if (D.hex_chord[h * 3 + (f >> 1)] != cid)
        return broken(d, "chord-steps",
                      "step %u of chord %u passes hex %u along axis %u, whose chord is %u", i + 1,
                      c + 1, h + 1, (f >> 1) + 1, D.hex_chord[h * 3 + (f >> 1)].idx() + 1);
      // The chord lies in its two sheets: the hex's slots across the two other axes.
      SheetId x = D.hex_sheet[h * 3 + ((f >> 1) + 1) % 3],
              y = D.hex_sheet[h * 3 + ((f >> 1) + 2) % 3];
      if (y < x) {
        const SheetId t = x;
        x = y;
        y = t;
      }
      if (x != sa || y != sb)
        return broken(d, "chord-sheets",
                      "chord %u is on sheets %u and %u but at hex %u (step %u) on %u and %u", c + 1,
                      sa.idx() + 1, sb.idx() + 1, h + 1, i + 1, x.idx() + 1, y.idx() + 1);
      if (i + 1 < n) {
        const Link l = s.link[half_face(st[i].hex, f ^ 1u)];
        const HalfFaceId next = half_face(st[i + 1].hex, st[i + 1].enter_face);
        if (!l.is_half_face() || l.half_face() != next)
          return broken(d, "chord-steps",
                        "chord %u leaves hex %u (step %u) through %s to %s, not to the next "
                        "step's %s",
                        c + 1, h + 1, i + 1, HfText(h * 6 + (f ^ 1u)).s, LinkText(l).s,
                        HfText(next.idx()).s);
      }
    }
    const Link in = s.link[half_face(st[0].hex, st[0].enter_face)];
    const Link out = s.link[half_face(st[n - 1].hex, st[n - 1].enter_face ^ 1u)];
    const bool blind = fl & kChordBlind;
    if (blind) {
      if (!out.is_half_face() || out.half_face() != half_face(st[0].hex, st[0].enter_face))
        return broken(d, "chord-ends",
                      "blind chord %u does not close: its last hex %u leaves to %s", c + 1,
                      st[n - 1].hex.idx() + 1, LinkText(out).s);
      if (D.chord_end_a[cid].valid() || D.chord_end_b[cid].valid())
        return broken(d, "chord-ends", "blind chord %u has an end quad", c + 1);
    } else {
      const Link want_a = D.chord_end_a[cid].valid() ? Link::to(D.chord_end_a[cid]) : Link::open();
      const Link want_b = D.chord_end_b[cid].valid() ? Link::to(D.chord_end_b[cid]) : Link::open();
      if (!(in == want_a) || !(out == want_b))
        return broken(d, "chord-ends",
                      "open chord %u should run from %s to %s but enters from %s and leaves to %s",
                      c + 1, LinkText(want_a).s, LinkText(want_b).s, LinkText(in).s,
                      LinkText(out).s);
      const bool incomplete = in.is_open() || out.is_open();
      if (incomplete && !partial)
        return broken(d, "chord-complete", "chord %u ends on an open link", c + 1);
      if (bool(fl & kChordIncomplete) != incomplete)
        return broken(d, "chord-flags", "chord %u: the incomplete flag is wrong", c + 1);
      for (const Link& l : {in, out})
        if (l.is_quad()) {
          if (++ends[l.quad().idx()] > 1)
            return broken(d, "quad-one-chord", "surface quad %u is the end of two chords",
                          l.quad().idx() + 1);
          if (D.quad_chord[l.quad()] != cid)
            return broken(d, "quad-one-chord",
                          "surface quad %u ends chord %u but quad_chord says %u",
                          l.quad().idx() + 1, c + 1, D.quad_chord[l.quad()].idx() + 1);
        }
    }
    if (bool(fl & kChordOnSelfSheet) != (sa == sb))
      return broken(d, "chord-flags", "chord %u: the on-self-sheet flag is wrong", c + 1);
    if (bool(fl & kChordSelfIntersecting) != bool(self[c]))
      return broken(d, "chord-flags", "chord %u: the self-intersecting flag is wrong", c + 1);
  }
  if (steps_total != slots)
    return broken(d, "chord-steps", "the chords have %zu steps for %zu (hex, axis) slots",
                  steps_total, slots);
  for (uint32_t q = 0; q < nq; ++q) {
    const bool linked = s.quad_link[QuadId(q)].valid();
    if (linked && ends[q] != 1)
      return broken(d, "quad-one-chord", "surface quad %u is the end of no chord", q + 1);
    if (!linked && D.quad_chord[QuadId(q)].valid())
      return broken(d, "quad-one-chord", "uncrossed quad %u has chord %u", q + 1,
                    D.quad_chord[QuadId(q)].idx() + 1);
  }
  return Status::ok;
}

Status check_sheets(const Stc& s, Diag& d) {
  const DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t ns = static_cast<uint32_t>(D.num_sheets());
  Vec<int32_t> chi(s.alloc());
  Vec<uint32_t> cells(s.alloc());
  Vec<uint8_t> selfint(s.alloc());
  Vec<uint32_t> mark(s.alloc());
  if (!chi.assign(ns, 0) || !cells.assign(ns, 0u) || !selfint.assign(ns, uint8_t(0)) ||
      !mark.assign(nh, kNone))
    return d.fail(Status::out_of_memory, "out of memory checking %u sheets", ns);
  size_t listed = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const SheetId a = D.hex_sheet[h * 3], b = D.hex_sheet[h * 3 + 1], c = D.hex_sheet[h * 3 + 2];
    listed += 1 + (b != a) + (c != a && c != b);
    if (a == b || a == c) selfint[a.idx()] = 1;
    if (b == c) selfint[b.idx()] = 1;
    for (uint32_t k = 0; k < 3; ++k) ++chi[D.hex_sheet[h * 3 + k].idx()];  // F
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(HexId(h), f)];
      if (l.is_half_face() && l.half_face().idx() < h * 6 + f) continue;
      for (int j = 0; j < 2; ++j)  // E
        --chi[D.hex_sheet[h * 3 + hex::edge_axis(hex::kFaceEdges[f][j])].idx()];
    }
  }
  {  // V: each 2-cell once, on the sheet of its first incidence
    Vec<uint8_t> seen(s.alloc());
    if (!seen.assign(D.num_edges(), uint8_t(0)))
      return d.fail(Status::out_of_memory, "out of memory checking %u sheets", ns);
    for (uint32_t h = 0; h < nh; ++h) {
      if (!alive(s, h)) continue;
      for (uint32_t e = 0; e < 12; ++e) {
        const uint32_t id = D.hex_edge[h * 12 + e].idx();
        if (seen[id]) continue;
        seen[id] = 1;
        ++chi[D.hex_sheet[h * 3 + hex::edge_axis(int(e))].idx()];
        ++cells[D.hex_sheet[h * 3 + hex::edge_axis(int(e))].idx()];
      }
    }
  }
  if (listed != D.sheet_hexes.items.size())
    return broken(d, "sheet-hexes", "the sheets list %zu hexes, expected %zu",
                  D.sheet_hexes.items.size(), listed);
  for (uint32_t sh = 0; sh < ns; ++sh) {
    const SheetId sid(sh);
    const HexId* hx = D.sheet_hexes.row(sid);
    for (uint32_t i = 0; i < D.sheet_hexes.row_size(sid); ++i) {
      const uint32_t h = hx[i].idx();
      if (!hx[i].valid() || h >= nh || !alive(s, h) ||
          (D.hex_sheet[h * 3] != sid && D.hex_sheet[h * 3 + 1] != sid &&
           D.hex_sheet[h * 3 + 2] != sid))
        return broken(d, "sheet-hexes", "sheet %u lists hex %u, which is not on it", sh + 1, h + 1);
      if (mark[h] == sh)
        return broken(d, "sheet-hexes", "sheet %u lists hex %u twice", sh + 1, h + 1);
      mark[h] = sh;
    }
    const ChordId* cs = D.sheet_chords.row(sid);
    for (uint32_t i = 0; i < D.sheet_chords.row_size(sid); ++i) {
      if (!cs[i].valid() || cs[i].idx() >= D.num_chords() ||
          (D.chord_sheet_a[cs[i]] != sid && D.chord_sheet_b[cs[i]] != sid))
        return broken(d, "sheet-chords", "sheet %u lists chord %u, which is not on it", sh + 1,
                      cs[i].idx() + 1);
      if (i && !(cs[i - 1] < cs[i]))
        return broken(d, "sheet-chords", "sheet %u lists chord %u twice or out of order", sh + 1,
                      cs[i].idx() + 1);
    }
    if (D.sheet_self_intersecting[sid] != selfint[sh])
      return broken(d, "sheet-self-intersecting", "sheet %u: the flag says %u", sh + 1,
                    D.sheet_self_intersecting[sid]);
    if (D.sheet_two_cells[sid] != cells[sh])
      return broken(d, "sheet-euler", "sheet %u has %u 2-cells, recorded %u", sh + 1, cells[sh],
                    D.sheet_two_cells[sid]);
    if (D.sheet_euler[sid] != chi[sh])
      return broken(d, "sheet-euler", "sheet %u has Euler characteristic %d, recorded %d", sh + 1,
                    chi[sh], D.sheet_euler[sid]);
  }
  size_t chord_sides = 0;
  for (uint32_t c = 0; c < D.num_chords(); ++c)
    chord_sides += 1 + (D.chord_sheet_a[ChordId(c)] != D.chord_sheet_b[ChordId(c)]);
  if (chord_sides != D.sheet_chords.items.size())
    return broken(d, "sheet-chords", "the sheets list %zu chords, expected %zu",
                  D.sheet_chords.items.size(), chord_sides);
  return Status::ok;
}

inline bool same_edge(const Quad4& a, uint32_t i, const Quad4& b, uint32_t j) {
  const NodeId a0 = a.n[i], a1 = a.n[(i + 1) & 3], b0 = b.n[j], b1 = b.n[(j + 1) & 3];
  return (a0 == b0 && a1 == b1) || (a0 == b1 && a1 == b0);
}

Status check_loops(const Stc& s, uint32_t flags, Diag& d) {
  const bool partial = flags & kCheckPartial;
  const DualIndex& D = s.dual;
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  const uint32_t nl = static_cast<uint32_t>(D.num_loops());
  if (D.loop_quads.items.size() != size_t(nq) * 2)
    return broken(d, "loop-quads", "the loops pass %zu quad slots, expected %u",
                  D.loop_quads.items.size(), nq * 2);
  for (uint32_t l = 0; l < nl; ++l) {
    const LoopId lid(l);
    const uint32_t n = D.loop_quads.row_size(lid);
    const QuadId* qs = D.loop_quads.row(lid);
    const uint8_t* sl = D.loop_slots.data() + D.loop_quads.start[l];
    const bool open = D.loop_flags[lid] & kLoopOpen;
    if (open && !partial) return broken(d, "loop-closed", "loop %u is not closed", l + 1);
    if (n == 0) return broken(d, "loop-quads", "loop %u is empty", l + 1);
    for (uint32_t i = 0; i < n; ++i) {
      if (!qs[i].valid() || qs[i].idx() >= nq || sl[i] > 1)
        return broken(d, "loop-quads", "position %u of loop %u is not a quad slot", i + 1, l + 1);
      if (D.quad_loop[qs[i].idx() * 2 + sl[i]] != lid)
        return broken(d, "loop-quads", "loop %u passes quad %u (slot %u) but quad_loop says %u",
                      l + 1, qs[i].idx() + 1, sl[i] + 1u,
                      D.quad_loop[qs[i].idx() * 2 + sl[i]].idx() + 1);
    }
    // Consecutive quads share the edge the loop crosses: pick the exit edge of the first quad
    // (slot s crosses edges s and s+2) that makes the whole loop consistent.
    bool ok = false;
    for (uint32_t x0 = sl[0]; x0 < 4 && !ok; x0 += 2) {
      uint32_t exit = x0;
      ok = true;
      for (uint32_t i = 0; i + 1 < n + (open ? 0u : 1u) && ok; ++i) {
        const uint32_t k = (i + 1) % n;
        const Quad4& a = s.quad_nodes[qs[i]];
        const Quad4& b = s.quad_nodes[qs[k]];
        uint32_t enter = 4;
        for (uint32_t y = sl[k]; y < 4; y += 2)
          if (same_edge(a, exit, b, y) && !(k == i && y == exit)) {
            enter = y;
            break;
          }
        if (enter == 4)
          ok = false;
        else
          exit = enter ^ 2u;
      }
      if (ok && !open && exit != x0) ok = false;  // came back going the other way
    }
    if (!ok)
      return broken(d, "loop-quads",
                    "loop %u (%u quads from quad %u) does not cross consecutive quads through "
                    "shared opposite edges",
                    l + 1, n, qs[0].idx() + 1);
    // loop-sheet: each crossed edge is on the loop's sheet.
    const SheetId want = D.loop_sheet[lid];
    for (uint32_t i = 0; i < n; ++i) {
      const HalfFaceId hf = s.quad_link[qs[i]];
      if (!hf.valid()) continue;
      const uint32_t r = quad_rotation(s, qs[i], hf);
      if (r == 4) return broken(d, "loop-sheet", "quad %u is not on its hex side", qs[i].idx() + 1);
      const int e = hex::kFaceEdges[local_face(hf)][(r + sl[i]) & 3];
      const SheetId got = s.dual.hex_sheet[hex_of(hf).idx() * 3 + hex::edge_axis(e)];
      if (got != want)
        return broken(d, "loop-sheet",
                      "loop %u should bound sheet %u but crosses quad %u over an edge of sheet %u",
                      l + 1, want.idx() + 1, qs[i].idx() + 1, got.idx() + 1);
    }
    if (want.valid()) {
      if (want.idx() >= D.num_sheets())
        return broken(d, "loop-sheet", "loop %u names sheet %u of %zu", l + 1, want.idx() + 1,
                      D.num_sheets());
      bool listed = false;
      for (uint32_t i = 0; i < D.sheet_loops.row_size(want); ++i)
        listed |= D.sheet_loops.row(want)[i] == lid;
      if (!listed)
        return broken(d, "loop-sheet", "sheet %u does not list its loop %u", want.idx() + 1, l + 1);
    } else if (!partial) {
      return broken(d, "loop-sheet", "loop %u bounds no sheet", l + 1);
    }
  }
  return Status::ok;
}

}  // namespace

const char* local_face_name(uint32_t f) { return f < 6 ? kFaceNames[f] : "?"; }

Status check_links(const Stc& s, bool allow_open, Diag& d) {
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  if (s.hex_nodes.size() > 0x7fffffffu / 6u)
    return d.fail(Status::limit_exceeded, "%zu hexes: at most %u are supported", s.hex_nodes.size(),
                  0x7fffffffu / 6u);
  if (s.link.size() != size_t(nh) * 6 || s.hex_flags.size() != nh || s.hex_block.size() != nh ||
      s.quad_link.size() != nq)
    return broken(
        d, "sizes", "%u hexes with %zu links, %zu flags, %zu blocks; %u quads with %zu quad links",
        nh, s.link.size(), s.hex_flags.size(), s.hex_block.size(), nq, s.quad_link.size());
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const Hex8& hx = s.hex_nodes[HexId(h)];
    for (int i = 0; i < 8; ++i)
      if (!hx.n[i].valid() || hx.n[i].idx() >= nn)
        return broken(d, "hex-nodes", "hex %u corner %d is node %lld, outside 1..%u", h + 1, i + 1,
                      hx.n[i].valid() ? (long long)hx.n[i].idx() + 1 : -1LL, nn);
    for (uint32_t f = 0; f < 6; ++f) {
      const uint32_t hf = h * 6 + f;
      const Link l = s.link[HalfFaceId(hf)];
      if (l.is_open()) {
        if (!allow_open) return broken(d, "no-open-link", "%s is linked to nothing", HfText(hf).s);
      } else if (l.is_quad()) {
        if (l.quad().idx() >= nq)
          return broken(d, "link-range", "%s links to quad %u of %u", HfText(hf).s,
                        l.quad().idx() + 1, nq);
        if (s.quad_link[l.quad()] != HalfFaceId(hf))
          return broken(d, "quad-link-symmetry", "%s links to quad %u which is on %s", HfText(hf).s,
                        l.quad().idx() + 1,
                        s.quad_link[l.quad()].valid() ? HfText(s.quad_link[l.quad()].idx()).s
                                                      : "no hex side");
      } else {
        const uint32_t t = l.half_face().idx();
        if (t >= nh * 6)
          return broken(d, "link-range", "%s links to half-face %u of %u", HfText(hf).s, t + 1,
                        nh * 6);
        if (t == hf) return broken(d, "link-self", "%s links to itself", HfText(hf).s);
        if (!alive(s, t / 6))
          return broken(d, "link-dead", "%s links to removed hex %u", HfText(hf).s, t / 6 + 1);
        const Link back = s.link[HalfFaceId(t)];
        if (!(back == Link::to(HalfFaceId(hf))))
          return broken(d, "link-symmetry", "%s links to %s which links to %s", HfText(hf).s,
                        HfText(t).s, LinkText(back).s);
      }
    }
  }
  for (uint32_t q = 0; q < nq; ++q) {
    const Quad4& qd = s.quad_nodes[QuadId(q)];
    for (int i = 0; i < 4; ++i)
      if (!qd.n[i].valid() || qd.n[i].idx() >= nn)
        return broken(d, "quad-nodes", "quad %u corner %d is outside the %u nodes", q + 1, i + 1,
                      nn);
    const HalfFaceId hf = s.quad_link[QuadId(q)];
    if (!hf.valid()) continue;
    if (hf.idx() >= nh * 6 || !alive(s, hf.idx() / 6))
      return broken(d, "quad-link-symmetry", "quad %u is on half-face %u, not a live hex side",
                    q + 1, hf.idx() + 1);
    if (!(s.link[hf] == Link::to(QuadId(q))))
      return broken(d, "quad-link-symmetry", "quad %u is on %s which links to %s", q + 1,
                    HfText(hf.idx()).s, LinkText(s.link[hf]).s);
  }
  return Status::ok;
}

// Strict: the face digon check_corners_and_faces found first (node order), if any.
static Status check_face_digons(const Digons& dg, Diag& d) {
  if (dg.out_of_memory) return d.fail(Status::out_of_memory, "out of memory checking face digons");
  if (!dg.found) return Status::ok;
  const DigonKey &x = dg.x, &y = dg.y;
  const uint32_t v = dg.v;
  return broken(d, "face-digon",
                "half-faces %u (hex %u face %u) and %u (hex %u face %u) share the edges %u-%u "
                "and %u-%u",
                x.hf, x.hf / 6 + 1, x.hf % 6 + 1, y.hf, y.hf / 6 + 1, y.hf % 6 + 1, v + 1, x.a + 1,
                v + 1, x.b + 1);
}

Status check_vertex_links(const Stc& s, const uint8_t* skip_node, Diag& d) {
  const DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  Vec<uint32_t> parent(s.alloc()), first(s.alloc());
  Vec<int32_t> chi2(s.alloc());
  Vec<uint8_t> bnd(s.alloc());
  if (!parent.resize(size_t(nh) * 8) || !first.assign(nn, kNone) || !chi2.assign(nn, 0) ||
      !bnd.assign(nn, uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory checking %u vertex links", nn);
  uint32_t* p = parent.data();
  for (uint32_t i = 0; i < nh * 8; ++i) p[i] = i;
  const Link* link = s.link.data();
  const uint8_t* hflags = s.hex_flags.data();
  const Hex8* hxs = s.hex_nodes.data();
  int32_t* ch = chi2.data();
  uint8_t* bd = bnd.data();
  // Side hf's link terms, each corner joined to the corner of the same node on the linked side
  // (the first such corner there: with a wedge's repeated nodes, the side's own search).
  const auto search_side = [&](uint32_t hf) {
    const uint32_t h = hf / 6, f = hf % 6;
    const Hex8& hx = hxs[h];
    const Link l = link[hf];
    for (int i = 0; i < 4; ++i) {
      const uint32_t c = hex::kFaceCorners[f][i], v = hx.n[c].idx();
      if (!l.is_half_face()) {
        ch[v] -= 2;
        bd[v] = 1;
        continue;
      }
      ch[v] -= 1;
      const uint32_t o = l.half_face().idx();
      const Hex8& ox = hxs[o / 6];
      for (int k = 0; k < 4; ++k) {
        const uint32_t c2 = hex::kFaceCorners[o % 6][k];
        if (ox.n[c2].idx() == v) {
          const uint32_t ra = uf_find(p, h * 8 + c), rb = uf_find(p, (o / 6) * 8 + c2);
          if (ra != rb) p[ra < rb ? rb : ra] = ra < rb ? ra : rb;
          break;
        }
      }
    }
  };
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const Hex8& hx = hxs[h];
    for (int c = 0; c < 8; ++c) ch[hx.n[c].idx()] += 2;
    for (uint32_t f = 0; f < 6; ++f) {
      const uint32_t hf = h * 6 + f;
      const Link l = link[hf];
      if (!l.is_half_face() || ((hflags[h] | hflags[l.half_face().idx() / 6]) & kHexWedge)) {
        search_side(hf);
        continue;
      }
      // Two hexes with distinct corners (hex-corners-distinct) whose sides are one quad in
      // opposite orientations (link-nodes): corner i of the smaller side is corner (k - i) & 3
      // of the other for the one rotation k, the corner the search finds from either side. The
      // pair is joined once, from its smaller side, with both sides' link terms (union-find
      // roots are the smallest member, so the order of the joins changes nothing).
      const uint32_t t = l.half_face().idx();
      if (t < hf) continue;
      const uint32_t h2 = t / 6;
      const uint8_t* fa = hex::kFaceCorners[f];
      const uint8_t* fb = hex::kFaceCorners[t % 6];
      const Hex8& ox = hxs[h2];
      uint32_t k = 0;
      while (k < 4 && !(hx.n[fa[k]] == ox.n[fb[0]] && hx.n[fa[(k + 3) & 3]] == ox.n[fb[1]] &&
                        hx.n[fa[(k + 2) & 3]] == ox.n[fb[2]] &&
                        hx.n[fa[(k + 1) & 3]] == ox.n[fb[3]]))
        ++k;
      if (k == 4) {  // not after link-nodes passed; searched as a wedge side would be
        search_side(hf);
        search_side(t);
        continue;
      }
      for (uint32_t i = 0; i < 4; ++i) {
        ch[hx.n[fa[i]].idx()] -= 2;
        const uint32_t ra = uf_find(p, h * 8 + fa[i]), rb = uf_find(p, h2 * 8 + fb[(k - i) & 3]);
        if (ra != rb) p[ra < rb ? rb : ra] = ra < rb ? ra : rb;
      }
    }
  }
  for (uint32_t e = 0; e < D.num_edges(); ++e) {
    chi2[D.edge_a[EdgeId(e)].idx()] += 2;
    chi2[D.edge_b[EdgeId(e)].idx()] += 2;
  }
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const Hex8& hx = s.hex_nodes[HexId(h)];
    for (uint32_t c = 0; c < 8; ++c) {
      const uint32_t v = hx.n[c].idx(), r = uf_find(p, h * 8 + c);
      if (skip_node && skip_node[v]) continue;
      if (first[v] == kNone) {
        first[v] = r;
      } else if (first[v] != r) {
        return broken(d, "vertex-link",
                      "node %u: its hexes form separate groups not joined through faces at the "
                      "node (hex %u corner %u is apart from hex %u corner %u)",
                      v + 1, h + 1, c + 1, first[v] / 8 + 1, first[v] % 8 + 1);
      }
    }
  }
  for (uint32_t v = 0; v < nn; ++v) {
    if (first[v] == kNone) continue;  // no live hex, or skipped
    const int want = bnd[v] ? 2 : 4;
    if (chi2[v] != want)
      return broken(d, "vertex-link",
                    "node %u: the 2-cells around its 3-cell do not bound a ball (link Euler "
                    "characteristic %d%s, expected %d: a %s)",
                    v + 1, chi2[v] / 2, (chi2[v] & 1) ? ".5" : "", want / 2,
                    bnd[v] ? "disk" : "sphere");
  }
  return Status::ok;
}

Status check_stc(const Stc& s, uint32_t flags, Diag& d) {
  const bool partial = flags & kCheckPartial;
  STC_TRY(check_links(s, partial, d));
  Digons dg;
  STC_TRY(check_corners_and_faces(s, flags, d));
  if (!s.dual_valid) return Status::ok;
  STC_TRY(check_dual_sizes(s, d));
  STC_TRY(check_two_cells(s, flags, d, dg));
  STC_TRY(check_chords(s, flags, d));
  STC_TRY(check_sheets(s, d));
  STC_TRY(check_loops(s, flags, d));
  if (!partial) STC_TRY(check_vertex_links(s, nullptr, d));
  if (flags & kCheckStrict) STC_TRY(check_face_digons(dg, d));
  return Status::ok;
}

Status check_stc(const Stc& s, Diag& d) { return check_stc(s, 0, d); }

}  // namespace stc
