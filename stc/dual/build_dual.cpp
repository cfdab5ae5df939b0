// build_dual: derives the dual index (2-cells, sheets with their Euler characteristic, chords,
// surface loops) from the primal core by walking links, plus the local walks stc.h declares.
// Everything is linear time; scratch is freed before the next large column is allocated, so
// the peak stays near the size of the result.
#include <cstring>

#include "stc/check/check.h"
#include "stc/core/union_find.h"
#include "stc/dual/stc.h"

namespace stc {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

inline void uf_union(uint32_t* p, uint32_t a, uint32_t b) {
  a = uf_find(p, a);
  b = uf_find(p, b);
  if (a < b)
    p[b] = a;
  else if (b < a)
    p[a] = b;
}

inline bool alive(const Stc& s, uint32_t h) { return s.hex_flags.data()[h] & kHexAlive; }

// Where the walks below may go wrong on a corrupted STC; check_links() words the message.
Status links_inconsistent(const Stc& s, Diag& d) {
  STC_TRY(check_links(s, true, d));
  return d.fail(Status::invalid_stc, "the links are inconsistent");
}

// The corner correspondence across an interior link (hf < t): corner j of t's side is corner
// (k - j) & 3 of hf's side (opposite orientation), so face edge i maps to edge (k - 1 - i) & 3.
// Returns k, or 4 if the sides are not the same quad in opposite orientations.
inline uint32_t face_rotation(const Hex8* hx, uint32_t hf, uint32_t t) {
  uint32_t c[4], e[4];
  for (int i = 0; i < 4; ++i) {
    c[i] = hx[hf / 6].n[hex::kFaceCorners[hf % 6][i]].idx();
    e[i] = hx[t / 6].n[hex::kFaceCorners[t % 6][i]].idx();
  }
  for (uint32_t k = 0; k < 4; ++k)  // every k: with repeated nodes (a wedge) one may fail
    if (e[0] == c[k] && e[1] == c[(k + 3) & 3] && e[2] == c[(k + 2) & 3] && e[3] == c[(k + 1) & 3])
      return k;
  return 4;
}

// 2-cells: the classes of (hex, edge) incidences under "the same edge seen across a face".
// Hexes are labelled in order: an edge takes the 2-cell of its counterpart in a neighbour
// across either of its two faces that is already labelled (so reads go backwards, to memory
// just touched), or a new one; when the two neighbours carry different provisional 2-cells
// (the ring around the edge was entered at two places) they are united. Provisional ids are
// then renumbered in the order of their first incidence. Fills hex_edge and edge_boundary
// (a 2-cell is a chain when any of its hex sides is on a quad or open), and the face
// rotations rot (6 per hex) the chord walk needs; validates on the way what the walks rely on
// (ranges, link symmetry, linked sides being one quad).
Status two_cells(Stc& s, Vec<uint8_t>& rot, bool have_rot, Vec<uint8_t>& firsts,
                 uint32_t* num_edges, Diag& d) {
  DualIndex& D = s.dual;
  const EdgeFaceTable& T = edge_face_table();
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  if (s.hex_nodes.size() > 0x7fffffffu / 6u || s.link.size() != size_t(nh) * 6 ||
      s.hex_flags.size() != nh || s.hex_block.size() != nh || s.quad_link.size() != nq)
    return links_inconsistent(s, d);
  for (uint32_t q = 0; q < nq && !have_rot; ++q) {
    bool bad = false;
    for (int i = 0; i < 4; ++i) bad |= s.quad_nodes.data()[q].n[i].idx() >= nn;
    const HalfFaceId hf = s.quad_link.data()[q];
    if (hf.valid())
      bad |= hf.idx() >= nh * 6 || !alive(s, hf.idx() / 6) ||
             !(s.link.data()[hf.idx()] == Link::to(QuadId(q)));
    if (bad) return links_inconsistent(s, d);
  }
  Vec<uint32_t> parent(s.alloc());  // union-find over provisional 2-cells
  // A hex mesh has 3 edges per hex plus about 2 per boundary quad; more (loose hexes) grows
  // the columns below.
  size_t cap = size_t(nh) * 3 + size_t(nq) * 2 + 64;
  // hex_edge needs no fill: only incidences already labelled are read.
  if ((!have_rot && !rot.resize(size_t(nh) * 6)) || rot.size() != size_t(nh) * 6 ||
      !D.hex_edge.resize(size_t(nh) * 12) || !parent.resize(cap) || !D.edge_boundary.resize(cap) ||
      !D.edge_a.resize(cap) || !D.edge_b.resize(cap) || !firsts.assign(size_t(nh) * 3, uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory building the 2-cells of %u hexes", nh);
  EdgeId* he = D.hex_edge.data();
  uint8_t* kinds = D.edge_boundary.data();
  NodeId* ea = D.edge_a.data();
  NodeId* eb = D.edge_b.data();
  uint8_t* fst = firsts.data();
  uint8_t* rt = rot.data();
  uint32_t* par = parent.data();
  const Link* link = s.link.data();
  const Hex8* hx = s.hex_nodes.data();
  uint32_t ne = 0, merges = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) {
      for (uint32_t e = 0; e < 12; ++e) he[h * 12 + e] = EdgeId::invalid();
      continue;
    }
    bool bad = false;
    if (!have_rot)
      for (int i = 0; i < 8; ++i) bad |= hx[h].n[i].idx() >= nn;  // invalid ids are >= nn too
    // cand[e][t]: the incidence (12 * hex + edge) of edge e seen across face kEdgeFaces[e][t],
    // or kNone; kind_f: the TwoCellKind a side contributes (a chain end when not a hex).
    uint32_t cand[12][2];
    uint8_t kind_f[6];
    for (uint32_t i = 0; i < 12; ++i) cand[i][0] = cand[i][1] = kNone;
    for (uint32_t f = 0; f < 6; ++f) {
      const uint32_t hf = h * 6 + f;
      const Link l = link[hf];
      if (!l.is_half_face()) {
        kind_f[f] = l.is_open() ? kTwoCellOpen : kTwoCellSurface;
        if (l.is_quad())
          bad |= l.quad().idx() >= nq ||
                 (!have_rot && s.quad_link.data()[l.quad().idx()] != HalfFaceId(hf));
        continue;
      }
      const uint32_t t = l.half_face().idx();
      if (have_rot) {
        // Made by face matching: symmetric, rotations known. Ranges are still checked (free)
        // so that a wrong caller cannot make the walks read outside the columns.
        if (t >= nh * 6 || rt[hf] > 3) {
          bad = true;
          break;
        }
      } else if (t > hf) {
        // The first of the two sides: validate the pair and find its rotation.
        if (t >= nh * 6 || !alive(s, t / 6) || !(link[t] == Link::to(HalfFaceId(hf)))) {
          bad = true;
          break;
        }
        const uint32_t k = face_rotation(hx, hf, t);
        if (k == 4)
          return d.fail(Status::invalid_stc,
                        "invariant 'link-nodes' broken: half-face %u (hex %u face %u %s) links "
                        "to half-face %u (hex %u face %u %s) but their corners are not the same "
                        "quad in opposite orientations",
                        hf + 1, h + 1, f + 1, local_face_name(f), t + 1, t / 6 + 1, t % 6 + 1,
                        local_face_name(t % 6));
        rt[hf] = rt[t] = uint8_t(k);
      } else if (t == hf || !alive(s, t / 6) || !(link[t] == Link::to(HalfFaceId(hf)))) {
        // The smaller side checked the rest when it linked back here, unless its hex is removed
        // (removed hexes are skipped): a chord walked into it would overrun chord_steps.
        bad = true;
        break;
      }
      kind_f[f] = kTwoCellCycle;
      const uint32_t o = l.half_face().idx(), h2 = o / 6;
      if (h2 > h) continue;  // not labelled yet: no need to look
      const uint8_t* across = T.across[o % 6][rt[h * 6 + f]];
      const uint32_t b = h2 * 12;
      for (uint32_t i = 0; i < 4; ++i)
        cand[hex::kFaceEdges[f][i]][1u - T.other_t[f][i]] = b + across[i];
    }
    if (bad) return links_inconsistent(s, d);
    for (uint32_t e = 0; e < 12; ++e) {
      const uint32_t cur = h * 12 + e;
      const uint8_t kf0 = kind_f[hex::kEdgeFaces[e][0]], kf1 = kind_f[hex::kEdgeFaces[e][1]];
      const uint8_t kind = kf0 > kf1 ? kf0 : kf1;
      // Only incidences before this one are labelled (a hex linked to itself included).
      // Until two provisional 2-cells merge, every id is its own root.
      uint32_t x = cand[e][0] < cur ? he[cand[e][0]].idx() : kNone;
      uint32_t y = cand[e][1] < cur ? he[cand[e][1]].idx() : kNone;
      if (merges) {
        if (x != kNone) x = uf_find(par, x);
        if (y != kNone) y = uf_find(par, y);
      }
      uint32_t id;
      if (x == kNone && y == kNone) {
        if (ne == cap) {
          cap = cap + cap / 2 < size_t(nh) * 12 ? cap + cap / 2 : size_t(nh) * 12;
          if (!parent.resize(cap) || !D.edge_boundary.resize(cap) || !D.edge_a.resize(cap) ||
              !D.edge_b.resize(cap))
            return d.fail(Status::out_of_memory, "out of memory building the 2-cells");
          par = parent.data();
          kinds = D.edge_boundary.data();
          ea = D.edge_a.data();
          eb = D.edge_b.data();
        }
        id = ne++;
        par[id] = id;
        kinds[id] = kind;
        const NodeId na = hx[h].n[hex::kEdgeCorners[e][0]], nb = hx[h].n[hex::kEdgeCorners[e][1]];
        ea[id] = na < nb ? na : nb;
        eb[id] = na < nb ? nb : na;
        ++fst[h * 3 + (e >> 2)];  // the slot of the 2-cell's first incidence: V of its sheet
      } else {
        id = x == kNone ? y : y == kNone ? x : (x < y ? x : y);
        if (x != kNone && y != kNone && x != y) {
          // Two provisional 2-cells of one ring: keep the older as the root.
          const uint32_t other = x < y ? y : x;
          par[other] = id;
          kinds[id] = kinds[other] > kinds[id] ? kinds[other] : kinds[id];
          ++merges;
        }
        if (kind && kind > kinds[id]) kinds[id] = kind;
      }
      he[cur] = EdgeId(id);
    }
  }
  if (!parent.resize(ne) || !D.edge_boundary.resize(ne) || !D.edge_a.resize(ne) ||
      !D.edge_b.resize(ne))
    return d.fail(Status::out_of_memory, "out of memory building the 2-cells");
  if (merges) {
    // Renumber the roots densely in the order of their first incidence.
    Vec<uint32_t> label(s.alloc());
    Vec<uint8_t> old_kinds(s.alloc());
    if (!label.assign(ne, kNone) || !old_kinds.copy_from(D.edge_boundary.raw()) ||
        !firsts.assign(size_t(nh) * 3, uint8_t(0)))
      return d.fail(Status::out_of_memory, "out of memory building the 2-cells");
    uint32_t* p = parent.data();
    uint32_t next = 0;
    for (uint32_t h = 0; h < nh; ++h) {
      if (!alive(s, h)) continue;
      for (uint32_t e = 0; e < 12; ++e) {
        const uint32_t r = uf_find(p, he[h * 12 + e].idx());
        if (label[r] == kNone) {
          label[r] = next;
          D.edge_boundary[EdgeId(next)] = old_kinds[r];
          const NodeId na = hx[h].n[hex::kEdgeCorners[e][0]];
          const NodeId nb = hx[h].n[hex::kEdgeCorners[e][1]];
          D.edge_a[EdgeId(next)] = na < nb ? na : nb;
          D.edge_b[EdgeId(next)] = na < nb ? nb : na;
          ++fst[h * 3 + (e >> 2)];
          ++next;
        }
        he[h * 12 + e] = EdgeId(label[r]);
      }
    }
    ne = next;
    if (!D.edge_boundary.resize(ne) || !D.edge_a.resize(ne) || !D.edge_b.resize(ne))
      return d.fail(Status::out_of_memory, "out of memory building the 2-cells");
  }
  // Columns that grew past their estimate are cut to their exact size in place (no copy, no
  // second block alive at once).
  if (D.edge_a.capacity_bytes() > (size_t(ne) + ne / 64 + 64) * sizeof(NodeId)) {
    if (!D.edge_a.raw().shrink_to_fit() || !D.edge_b.raw().shrink_to_fit())
      return d.fail(Status::out_of_memory, "out of memory building the 2-cells");
  }
  *num_edges = ne;
  return Status::ok;
}

// Chords, and sheets from them. A chord lies on two sheets, one on each of its sides: the
// hex's slots across the two other axes. Walking the chord, each side is followed from slot to
// slot through the face rotations; every slot is passed by exactly two chord sides (the chords
// along its other two axes), which are therefore pieces of one sheet. So sheets are a
// union-find over 2 pieces per chord, one union per slot (hex_sheet holds piece ids until the
// pieces are labelled).
//
// A chord walk is a chain of dependent loads (each link names the next hex), a cache miss per
// step on a large mesh. So the chords are first found by a union-find over the slots, in hex
// order (independent loads), which numbers them and sizes their rows as the walks in hex order
// did; then kLanes chords are walked at once, a step of each in turn, each step prefetching
// what the lane's next one reads, so that the misses of the lanes overlap. The sheet unions
// keep the smaller piece as the root: the sheets come out the same in any order of the walks.
constexpr uint32_t kLanes = 16;

struct ChordLane {
  uint32_t c;             // the chord walked
  uint32_t ch, enter;     // current hex and the face the chord enters it through
  uint32_t sh, senter;    // the first step (the end a, or the chord's first slot if blind)
  uint32_t side[2], side0, root[2];
  uint32_t n, guard;      // steps written; steps walked back
  Link end_a;
  bool back, blind;
};

Status chords_and_sheets(Stc& s, const uint8_t* rt, const uint8_t* firsts, Diag& d) {
  DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  // next_axis[f][f2][k][a]: leaving through face f into face f2 of the next hex with face
  // rotation k, the slot across axis a continues as the slot across next_axis there. (Edges
  // parallel to a sit at positions of one parity i in kFaceEdges[f]; edge i maps to edge
  // (k - 1 - i) & 3 of f2.)
  uint8_t next_axis[6][6][4][3] = {};
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < 2; ++j) {
      const int a = hex::edge_axis(hex::kFaceEdges[f][j]);
      for (int f2 = 0; f2 < 6; ++f2)
        for (int k = 0; k < 4; ++k)
          next_axis[f][f2][k][a] = uint8_t(hex::edge_axis(hex::kFaceEdges[f2][(k + 3 - j) & 3]));
    }
  uint32_t slots = 0;
  for (uint32_t h = 0; h < nh; ++h) slots += alive(s, h) ? 3 : 0;
  if (!D.hex_chord.assign(size_t(nh) * 3, ChordId::invalid()) ||
      !D.hex_sheet.assign(size_t(nh) * 3, SheetId::invalid()) || !D.chord_steps.begin_rows() ||
      !D.chord_steps.items.resize(slots) || !D.quad_chord.assign(nq, ChordId::invalid()))
    return d.fail(Status::out_of_memory, "out of memory building the chords of %u hexes", nh);
  ChordId* hc = D.hex_chord.data();
  SheetId* hs = D.hex_sheet.data();
  const Link* link = s.link.data();
  // The chord of each slot 3h + a: a union-find through the links of its faces 2a, 2a + 1, held in
  // hex_chord (parent ids, then chord ids). The smaller slot is kept as the root, so every
  // parent is below its slot and a chord's root is its first slot in hex order: where the walks
  // in hex order started it.
  for (uint32_t h = 0; h < nh; ++h)
    if (alive(s, h))
      for (uint32_t a = 0; a < 3; ++a) hc[h * 3 + a] = ChordId(h * 3 + a);
  const auto find = [hc](uint32_t x) {
    while (hc[x].idx() != x) {
      const uint32_t p = hc[hc[x].idx()].idx();
      hc[x] = ChordId(p);
      x = p;
    }
    return x;
  };
  for (uint32_t h = 0; h < nh; ++h) {
    if (h + 8 < nh)  // the slots a few hexes on link to, fetched ahead
      for (uint32_t f = 0; f < 6; ++f) {
        const Link l = link[(h + 8) * 6 + f];
        if (l.is_half_face() && l.half_face().idx() < nh * 6)
          __builtin_prefetch(hc + (l.half_face().idx() / 6) * 3);
      }
    if (!alive(s, h)) continue;
    for (uint32_t f = 0; f < 6; ++f) {
      // Each link once, from its smaller side (they are symmetric: two_cells checked them).
      const Link l = link[h * 6 + f];
      if (!l.is_half_face() || l.half_face().idx() < h * 6 + f) continue;
      const uint32_t o = l.half_face().idx();
      if (o >= nh * 6 || !alive(s, o / 6)) return links_inconsistent(s, d);
      const uint32_t x = find(h * 3 + (f >> 1)), y = find((o / 6) * 3 + ((o % 6) >> 1));
      if (x < y)
        hc[y] = ChordId(x);
      else if (y < x)
        hc[x] = ChordId(y);
    }
  }
  // Chord ids in the order of their first slot; a slot's parent, below it, is labelled already.
  Vec<uint32_t> first(s.alloc());  // first slot of each chord
  uint32_t nc = 0;
  for (uint32_t x = 0; x < nh * 3; ++x) {
    if (!alive(s, x / 3)) continue;
    const uint32_t p = hc[x].idx();
    if (p == x) {
      if (nc >= 0x7fffffffu) return d.fail(Status::limit_exceeded, "too many chords");
      if (!first.push_back(x))
        return d.fail(Status::out_of_memory, "out of memory building the chords");
      hc[x] = ChordId(nc++);
    } else {
      hc[x] = hc[p];
    }
  }
  Vec<uint32_t>& start = D.chord_steps.start;
  Vec<uint32_t> piece(s.alloc());  // union-find parent of each chord side (2c, 2c+1)
  if (!start.assign(size_t(nc) + 1, 0u) || !piece.resize(size_t(nc) * 2) ||
      !D.chord_flags.resize(nc) || !D.chord_end_a.resize(nc) || !D.chord_end_b.resize(nc))
    return d.fail(Status::out_of_memory, "out of memory building the chords of %u hexes", nh);
  uint32_t* st = start.data();
  for (uint32_t x = 0; x < nh * 3; ++x)
    if (alive(s, x / 3)) ++st[hc[x].idx() + 1];
  for (uint32_t c = 0; c < nc; ++c) st[c + 1] += st[c];
  uint32_t* pp = piece.data();
  for (uint32_t i = 0; i < 2 * nc; ++i) pp[i] = i;
  ChordStep* steps = D.chord_steps.items.data();
  uint8_t* cf = D.chord_flags.data();
  QuadId* qa = D.chord_end_a.data();
  QuadId* qb = D.chord_end_b.data();
  const auto chord_broken = [&](uint32_t c) {
    return d.fail(Status::invalid_stc,
                  "invariant 'chord-steps' broken: walking chord %u does not give its %u slots "
                  "(a hex along one axis twice, or links that do not pair up)",
                  c + 1, st[c + 1] - st[c]);
  };
  // The next step of a lane reads these: fetched now, while the other lanes step.
  const auto prefetch = [&](uint32_t h) {
    __builtin_prefetch(link + h * 6);
    __builtin_prefetch(hc + h * 3);
    __builtin_prefetch(hs + h * 3);
    __builtin_prefetch(rt + h * 6);
  };
  const auto begin = [&](ChordLane& w, uint32_t c) {
    w.c = c;
    w.sh = first[c] / 3;
    prefetch(w.sh);
    w.senter = 2 * (first[c] % 3);
    w.guard = 0;
    w.n = 0;
    w.end_a = Link::open();
    w.back = true;
    w.blind = false;
  };
  // One step of a lane: 0 goes on, 1 the chord is done, -1 it is broken.
  const auto advance = [&](ChordLane& w) -> int {
    if (w.back) {
      // Back to the start: the hex the chord enters from a non-hex link, or its first slot if
      // it closes.
      const Link l = link[w.sh * 6 + w.senter];
      bool turn = !l.is_half_face();
      if (turn) {
        w.end_a = l;
      } else {
        const uint32_t o = l.half_face().idx();
        w.sh = o / 6;
        w.senter = (o % 6) ^ 1u;
        prefetch(w.sh);
        const uint32_t f = first[w.c];
        if (w.sh == f / 3 && w.senter == 2 * (f % 3)) {
          w.blind = true;
          turn = true;
        } else if (++w.guard > st[w.c + 1] - st[w.c]) {
          return -1;
        }
      }
      if (!turn) return 0;
      w.back = false;
      w.ch = w.sh;
      w.enter = w.senter;
      const uint32_t ax0 = w.senter >> 1;
      w.side0 = w.side[0] = (ax0 + 1) % 3;
      w.side[1] = (ax0 + 2) % 3;
      w.root[0] = 2 * w.c;
      w.root[1] = 2 * w.c + 1;
    }
    const uint32_t c = w.c, ch = w.ch, enter = w.enter;
    if (hc[ch * 3 + (enter >> 1)].idx() != c || st[c] + w.n >= st[c + 1]) return -1;
    steps[st[c] + w.n++] = ChordStep{HexId(ch), uint8_t(enter)};
    for (uint32_t k = 0; k < 2; ++k) {
      SheetId& sl = hs[ch * 3 + w.side[k]];
      if (!sl.valid()) {
        sl = SheetId(2 * c + k);
        continue;
      }
      // The other chord side through this slot is a piece of the same sheet.
      uint32_t r = uf_find(pp, w.root[k]);  // other sides (other lanes too) may have moved it
      const uint32_t x = uf_find(pp, sl.idx());
      if (x < r) {
        pp[r] = x;
        r = x;
      } else if (x > r) {
        pp[x] = r;
      }
      w.root[k] = r;
    }
    const uint32_t hf = ch * 6 + (enter ^ 1u);
    const Link l = link[hf];
    if (!l.is_half_face()) {
      if (w.blind) return -1;  // a closed chord has no end
      uint8_t flags = 0;
      if (w.end_a.is_open() || l.is_open()) flags |= kChordIncomplete;
      cf[c] = flags;
      qa[c] = w.end_a.is_quad() ? w.end_a.quad() : QuadId::invalid();
      qb[c] = l.is_quad() ? l.quad() : QuadId::invalid();
      return w.n == st[c + 1] - st[c] ? 1 : -1;
    }
    const uint32_t o = l.half_face().idx(), f2 = o % 6;
    const uint8_t* na = next_axis[enter ^ 1u][f2][rt[hf]];
    const uint32_t s0 = na[w.side[0]], s1 = na[w.side[1]];
    w.ch = o / 6;
    w.enter = f2;
    prefetch(w.ch);
    if (w.ch == w.sh && w.enter == w.senter) {
      // Closed: if the sides come back exchanged, the chord's two sheets are one.
      if (!w.blind) return -1;
      if (s0 != w.side0) uf_union(pp, 2 * c, 2 * c + 1);
      cf[c] = uint8_t(kChordBlind);
      qa[c] = qb[c] = QuadId::invalid();
      return w.n == st[c + 1] - st[c] ? 1 : -1;
    }
    w.side[0] = s0;
    w.side[1] = s1;
    return 0;
  };
  ChordLane lanes[kLanes];
  uint32_t active = 0, next = 0;
  for (; active < kLanes && next < nc; ++active) begin(lanes[active], next++);
  while (active) {
    for (uint32_t i = 0; i < active;) {
      const int r = advance(lanes[i]);
      if (r < 0) return chord_broken(lanes[i].c);
      if (r == 0) {
        ++i;
      } else if (next < nc) {
        begin(lanes[i++], next++);
      } else {
        lanes[i] = lanes[--active];  // the last lane's walk goes on in lane i
      }
    }
  }
  first.reset();
  for (uint32_t c = 0; c < nc; ++c) {  // in chord order, as the walks in hex order wrote them
    if (qa[c].valid()) D.quad_chord[qa[c]] = ChordId(c);
    if (qb[c].valid()) D.quad_chord[qb[c]] = ChordId(c);
  }
  // Label the sheets in the order of their first slot, and each chord's two sheets. The
  // Euler characteristic V - E + F of each sheet's quad complex comes along: F counts its
  // slots, V its 2-cells (by the slot of their first incidence), and E its (face, edge pair)s:
  // every face is crossed by exactly one chord, and the face's two pairs of opposite edges lie
  // on that chord's two sheets, so each chord gives each of its sheets one per face it crosses.
  Vec<uint32_t> label(s.alloc());
  if (!label.assign(size_t(nc) * 2, kNone) || !D.chord_sheet_a.resize(nc) ||
      !D.chord_sheet_b.resize(nc) || !D.sheet_euler.reserve(64) || !D.sheet_two_cells.reserve(64) ||
      !D.sheet_self_intersecting.reserve(64))
    return d.fail(Status::out_of_memory, "out of memory labelling the sheets");
  uint32_t* lb = label.data();
  uint32_t ns = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    for (uint32_t a = 0; a < 3; ++a) {
      const uint32_t r = uf_find(pp, hs[h * 3 + a].idx());
      if (lb[r] == kNone) {
        lb[r] = ns++;
        if (!D.sheet_euler.push_back(0) || !D.sheet_two_cells.push_back(0u) ||
            !D.sheet_self_intersecting.push_back(uint8_t(0)))
          return d.fail(Status::out_of_memory, "out of memory labelling the sheets");
      }
      hs[h * 3 + a] = SheetId(lb[r]);
      D.sheet_euler.data()[lb[r]] += 1;  // F
      D.sheet_two_cells.data()[lb[r]] += firsts[h * 3 + a];
    }
    const SheetId s0 = hs[h * 3], s1 = hs[h * 3 + 1], s2 = hs[h * 3 + 2];
    if (s0 == s1 || s0 == s2) D.sheet_self_intersecting[s0] = 1;
    if (s1 == s2) D.sheet_self_intersecting[s1] = 1;
  }
  int32_t* chi = D.sheet_euler.data();
  size_t faces = 0, boundary = 0, open = 0;
  for (uint32_t c = 0; c < nc; ++c) {
    uint32_t x = lb[uf_find(pp, 2 * c)], y = lb[uf_find(pp, 2 * c + 1)];
    if (y < x) {
      const uint32_t t = x;
      x = y;
      y = t;
    }
    D.chord_sheet_a[ChordId(c)] = SheetId(x);
    D.chord_sheet_b[ChordId(c)] = SheetId(y);
    if (x == y) cf[c] |= kChordOnSelfSheet;
    const bool blind = cf[c] & kChordBlind;
    const uint32_t crossed = D.chord_steps.row_size(ChordId(c)) + (blind ? 0u : 1u);
    chi[x] -= int32_t(crossed);  // E
    chi[y] -= int32_t(crossed);
    faces += crossed;
    if (!blind) {
      const uint32_t q = D.chord_end_a[ChordId(c)].valid() + D.chord_end_b[ChordId(c)].valid();
      boundary += q;
      open += 2 - q;
    }
  }
  for (uint32_t sh = 0; sh < ns; ++sh) chi[sh] += int32_t(D.sheet_two_cells.data()[sh]);  // V
  D.num_faces = faces;
  D.num_boundary_faces = boundary;
  D.num_open_faces = open;
  // A chord through one hex along two axes intersects itself there.
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const ChordId c0 = hc[h * 3], c1 = hc[h * 3 + 1], c2 = hc[h * 3 + 2];
    if (c0 == c1 || c0 == c2) cf[c0.idx()] |= kChordSelfIntersecting;
    if (c1 == c2) cf[c1.idx()] |= kChordSelfIntersecting;
  }
  return Status::ok;
}

// Each sheet's hexes (once each), by counting sort.
Status sheet_hexes(Stc& s, uint32_t ns, Diag& d) {
  DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  Csr<SheetId, HexId>& c = D.sheet_hexes;
  const SheetId* hs = D.hex_sheet.data();
  if (!c.start.assign(size_t(ns) + 1, 0u))
    return d.fail(Status::out_of_memory, "out of memory listing the hexes of %u sheets", ns);
  uint32_t* st = c.start.data();
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const uint32_t a = hs[h * 3].idx(), b = hs[h * 3 + 1].idx(), e = hs[h * 3 + 2].idx();
    ++st[a + 1];
    if (b != a) ++st[b + 1];
    if (e != a && e != b) ++st[e + 1];
  }
  for (uint32_t i = 0; i < ns; ++i) st[i + 1] += st[i];
  if (!c.items.resize(st[ns]))
    return d.fail(Status::out_of_memory, "out of memory listing the hexes of %u sheets", ns);
  // st[k] serves as the cursor of sheet k, then ends at the start of sheet k+1.
  HexId* it = c.items.data();
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    const uint32_t a = hs[h * 3].idx(), b = hs[h * 3 + 1].idx(), e = hs[h * 3 + 2].idx();
    it[st[a]++] = HexId(h);
    if (b != a) it[st[b]++] = HexId(h);
    if (e != a && e != b) it[st[e]++] = HexId(h);
  }
  for (uint32_t i = ns; i > 0; --i) st[i] = st[i - 1];
  st[0] = 0;
  return Status::ok;
}

// Rows grouped by a key per item, by counting sort: out row k lists the ids whose key is k.
// keys2 (optional) gives a second key per item, listed unless equal to the first.
template <class RowId, class Item, class KeyId>
Status group_by(const KeyId* keys, const KeyId* keys2, uint32_t n, uint32_t rows,
                Csr<RowId, Item>& out, const char* what, Diag& d) {
  if (!out.start.assign(size_t(rows) + 1, 0u))
    return d.fail(Status::out_of_memory, "out of memory listing %s", what);
  uint32_t* st = out.start.data();
  for (uint32_t i = 0; i < n; ++i) {
    if (keys[i].valid()) ++st[keys[i].idx() + 1];
    if (keys2 && keys2[i].valid() && keys2[i] != keys[i]) ++st[keys2[i].idx() + 1];
  }
  for (uint32_t r = 0; r < rows; ++r) st[r + 1] += st[r];
  if (!out.items.resize(st[rows]))
    return d.fail(Status::out_of_memory, "out of memory listing %s", what);
  Item* it = out.items.data();
  for (uint32_t i = 0; i < n; ++i) {
    if (keys[i].valid()) it[st[keys[i].idx()]++] = Item(i);
    if (keys2 && keys2[i].valid() && keys2[i] != keys[i]) it[st[keys2[i].idx()]++] = Item(i);
  }
  for (uint32_t r = rows; r > 0; --r) st[r] = st[r - 1];
  st[0] = 0;
  return Status::ok;
}

// The local edge of hex side hf under edge i of quad q; kNone if the corners do not match.
uint32_t quad_edge_in_hex(const Stc& s, QuadId q, uint32_t i, HalfFaceId hf) {
  const uint32_t r = quad_rotation(s, q, hf);
  return r == 4 ? kNone : uint32_t(hex::kFaceEdges[local_face(hf)][(r + i) & 3]);
}

// Surface loops: chords of the quad mesh, through opposite quad edges.
Status loops(Stc& s, uint32_t ns, Diag& d) {
  DualIndex& D = s.dual;
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  STC_TRY(build_quad_adjacency(s, D.quad_adj, d));
  const Vec<QuadAdj>& adj = D.quad_adj;
  if (!D.quad_loop.assign(size_t(nq) * 2, LoopId::invalid()) || !D.loop_quads.begin_rows() ||
      !D.loop_quads.items.reserve(size_t(nq) * 2) || !D.loop_slots.reserve(size_t(nq) * 2))
    return d.fail(Status::out_of_memory, "out of memory building the loops of %u quads", nq);
  uint32_t nl = 0;
  for (uint32_t q0 = 0; q0 < nq; ++q0)
    for (uint32_t s0 = 0; s0 < 2; ++s0) {
      if (D.quad_loop[2 * q0 + s0].valid()) continue;
      // Back to the start: (quad, entry edge). A closed loop starts at q0.
      uint32_t q = q0, enter = s0;
      uint8_t flags = 0;
      for (uint32_t guard = 0;; ++guard) {
        const QuadAdj a = adj[4 * q + enter];
        if (!a.quad.valid()) {
          flags = kLoopOpen;
          break;
        }
        q = a.quad.idx();
        enter = a.edge ^ 2u;
        if ((q == q0 && enter == s0) || guard > 2 * nq) {
          q = q0;
          enter = s0;
          break;
        }
      }
      const uint32_t sq = q, senter = enter;
      const LoopId l(nl++);
      for (;;) {
        LoopId& slot = D.quad_loop[2 * q + (enter & 1)];
        if (slot.valid())
          return d.fail(Status::invalid_stc,
                        "invariant 'loop-quads' broken: loop %u crosses quad %u twice the same way",
                        l.idx() + 1, q + 1);
        slot = l;
        if (!D.loop_quads.push_item(QuadId(q)) || !D.loop_slots.push_back(uint8_t(enter & 1)))
          return d.fail(Status::out_of_memory, "out of memory building the loops");
        const QuadAdj a = adj[4 * q + (enter ^ 2u)];
        if (!a.quad.valid()) break;
        q = a.quad.idx();
        enter = a.edge;
        if (q == sq && enter == senter) break;
      }
      // The sheet the loop bounds: the sheet of the hex edge under the quad edge it crosses.
      SheetId sheet = SheetId::invalid();
      const HalfFaceId hf = s.quad_link[QuadId(sq)];
      if (hf.valid()) {
        const uint32_t e = quad_edge_in_hex(s, QuadId(sq), senter, hf);
        if (e != kNone) sheet = D.hex_sheet[hex_of(hf).idx() * 3 + hex::edge_axis(int(e))];
      }
      if (!D.loop_quads.end_row() || !D.loop_sheet.push_back(sheet) ||
          !D.loop_flags.push_back(flags))
        return d.fail(Status::out_of_memory, "out of memory building the loops");
    }
  return group_by(D.loop_sheet.data(), static_cast<const SheetId*>(nullptr), nl, ns, D.sheet_loops,
                  "the loops of each sheet", d);
}

}  // namespace

uint32_t quad_rotation(const Stc& s, QuadId q, HalfFaceId side) {
  const Hex8& hx = s.hex_nodes[hex_of(side)];
  const uint8_t* fc = hex::kFaceCorners[local_face(side)];
  const Quad4& qd = s.quad_nodes[q];
  for (uint32_t r = 0; r < 4; ++r)
    if (hx.n[fc[r]] == qd.n[0] && hx.n[fc[(r + 1) & 3]] == qd.n[1] &&
        hx.n[fc[(r + 2) & 3]] == qd.n[2] && hx.n[fc[(r + 3) & 3]] == qd.n[3])
      return r;
  return 4;
}

const EdgeFaceTable& edge_face_table() {
  struct Init {
    EdgeFaceTable t;
    Init() {
      for (int e = 0; e < 12; ++e)
        for (int k = 0; k < 2; ++k) {
          const int f = hex::kEdgeFaces[e][k];
          for (int j = 0; j < 4; ++j)
            if (hex::kFaceEdges[f][j] == e) t.pos[e][k] = uint8_t(j);
        }
      for (int f = 0; f < 6; ++f)
        for (int j = 0; j < 4; ++j) {
          t.other_t[f][j] = hex::kEdgeFaces[hex::kFaceEdges[f][j]][0] == f ? 1 : 0;
          for (int k = 0; k < 4; ++k) t.across[f][k][j] = hex::kFaceEdges[f][(k + 3 - j) & 3];
        }
    }
  };
  static const Init init;
  return init.t;
}

Status build_quad_adjacency(const Stc& s, Vec<QuadAdj>& adj, Diag& d) {
  const uint32_t nq = static_cast<uint32_t>(s.quad_nodes.size());
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  if (!adj.assign(size_t(nq) * 4, QuadAdj{QuadId::invalid(), 0}))
    return d.fail(Status::out_of_memory, "out of memory matching the edges of %u quads", nq);
  if (nq == 0) return Status::ok;
  const Quad4* qs = s.quad_nodes.data();
  for (uint32_t q = 0; q < nq; ++q)
    for (int i = 0; i < 4; ++i)
      if (!qs[q].n[i].valid() || qs[q].n[i].idx() >= nn)
        return d.fail(Status::index_out_of_range, "quad %u: node %d is outside 1..%u", q + 1, i + 1,
                      nn);
  // Bucket the quad edges by their smaller node (counting sort), match the larger one.
  struct Item {
    uint32_t qe;     // 4*quad + edge, top bit once matched
    uint32_t other;  // the larger node
  };
  Vec<uint32_t> cursor(s.alloc());
  Vec<Item> items(s.alloc());
  if (!cursor.assign(size_t(nn) + 1, 0u) || !items.resize(size_t(nq) * 4))
    return d.fail(Status::out_of_memory, "out of memory matching the edges of %u quads", nq);
  uint32_t* cnt = cursor.data();
  for (uint32_t q = 0; q < nq; ++q)
    for (int i = 0; i < 4; ++i) {
      const uint32_t a = qs[q].n[i].idx(), b = qs[q].n[(i + 1) & 3].idx();
      ++cnt[a < b ? a : b];
    }
  uint32_t sum = 0;
  for (uint32_t v = 0; v <= nn; ++v) {
    const uint32_t k = cnt[v];
    cnt[v] = sum;
    sum += k;
  }
  Item* it = items.data();
  for (uint32_t q = 0; q < nq; ++q)
    for (uint32_t i = 0; i < 4; ++i) {
      const uint32_t a = qs[q].n[i].idx(), b = qs[q].n[(i + 1) & 3].idx();
      it[cnt[a < b ? a : b]++] = Item{4 * q + i, a < b ? b : a};
    }
  uint32_t begin = 0;
  for (uint32_t v = 0; v < nn; ++v) {
    const uint32_t end = cnt[v];
    for (uint32_t i = begin; i < end; ++i) {
      if (it[i].qe & 0x80000000u) continue;
      uint32_t partner = kNone;
      for (uint32_t j = i + 1; j < end; ++j) {
        if ((it[j].qe & 0x80000000u) || it[j].other != it[i].other) continue;
        if (partner != kNone)
          return d.fail(Status::non_manifold_edge,
                        "the surface edge %u-%u is in three or more quads: %u, %u and %u", v + 1,
                        it[i].other + 1, it[i].qe / 4 + 1, partner / 4 + 1, it[j].qe / 4 + 1);
        partner = it[j].qe;
        it[j].qe |= 0x80000000u;
      }
      if (partner != kNone) {
        const uint32_t qe = it[i].qe;
        adj[qe] = QuadAdj{QuadId(partner / 4), uint8_t(partner % 4)};
        adj[partner] = QuadAdj{QuadId(qe / 4), uint8_t(qe % 4)};
      }
    }
    begin = end;
  }
  return Status::ok;
}

namespace {

Status build_dual_impl(Stc& s, Vec<uint8_t>& rot, bool have_rot, Diag& d) {
  s.dual_valid = false;
  s.dual.clear();
  uint32_t ne = 0;
  Status st;
  {
    Vec<uint8_t> firsts(s.alloc());
    st = two_cells(s, rot, have_rot, firsts, &ne, d);
    if (st == Status::ok) st = chords_and_sheets(s, rot.data(), firsts.data(), d);
    rot.reset();
  }
  const uint32_t ns = static_cast<uint32_t>(s.dual.num_sheets());
  if (st == Status::ok) st = sheet_hexes(s, ns, d);
  if (st == Status::ok)
    st = group_by(s.dual.chord_sheet_a.data(), s.dual.chord_sheet_b.data(),
                  static_cast<uint32_t>(s.dual.num_chords()), ns, s.dual.sheet_chords,
                  "the chords of each sheet", d);
  if (st == Status::ok) st = loops(s, ns, d);
  if (st != Status::ok) {
    s.dual.clear();
    return st;
  }
  s.dual_valid = true;
#if STC_VALIDATE_EACH_STEP
  // A wedge's z face is an open link whose two sheets are joined only afterwards, by
  // build_wedge_dual (stc/wedge), which validates the wedge state itself (check_wedge_state).
  bool has_wedge = false;
  for (HexId h : s.hex_flags.ids())
    if ((s.hex_flags[h] & kHexAlive) && (s.hex_flags[h] & kHexWedge)) has_wedge = true;
  if (!has_wedge) STC_TRY(check_stc(s, kCheckPartial, d));
#endif
  return Status::ok;
}

}  // namespace

Status build_dual(Stc& s, Diag& d) {
  Vec<uint8_t> rot(s.alloc());
  return build_dual_impl(s, rot, false, d);
}

Status build_dual_with_rotations(Stc& s, Vec<uint8_t>& rot, Diag& d) {
  return build_dual_impl(s, rot, true, d);
}

bool two_cell_faces(const Stc& s, HexId h, uint32_t e, Vec<HalfFaceId>& out, uint8_t* kind) {
  out.clear();
  *kind = kTwoCellCycle;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  if (!h.valid() || h.idx() >= nh || e >= 12 || s.link.size() != size_t(nh) * 6) return false;
  const EdgeFaceTable& T = edge_face_table();
  const NodeId na = s.hex_nodes[h].n[hex::kEdgeCorners[e][0]];
  const NodeId nb = s.hex_nodes[h].n[hex::kEdgeCorners[e][1]];
  struct End {
    int result;  // 0 back at the start, 1 a surface quad, 2 an open link, -1 corrupted links
    uint32_t h, e, t;
  };
  // Rotates from edge e0 of hex h0 leaving through face hex::kEdgeFaces[e0][t0], recording the
  // side each hex is left through, until the start comes back or a non-hex link is met.
  auto walk = [&](uint32_t h0, uint32_t e0, uint32_t t0, bool record) -> End {
    uint32_t ch = h0, ce = e0, t = t0;
    for (size_t guard = 0; guard <= size_t(nh) * 12; ++guard) {
      const HalfFaceId hf = half_face(HexId(ch), hex::kEdgeFaces[ce][t]);
      if (record && !out.push_back(hf)) return End{-1, ch, ce, t};
      const Link l = s.link[hf];
      if (l.is_open()) return End{2, ch, ce, t};
      if (l.is_quad()) return End{1, ch, ce, t};
      const HalfFaceId o = l.half_face();
      if (o.idx() >= nh * 6) return End{-1, ch, ce, t};
      const uint32_t f2 = local_face(o);
      const Hex8& hx = s.hex_nodes[hex_of(o)];
      uint32_t j = 4;
      for (uint32_t k = 0; k < 4 && j == 4; ++k) {
        const int ek = hex::kFaceEdges[f2][k];
        const NodeId a = hx.n[hex::kEdgeCorners[ek][0]], b = hx.n[hex::kEdgeCorners[ek][1]];
        if ((a == na && b == nb) || (a == nb && b == na)) j = k;
      }
      if (j == 4) return End{-1, ch, ce, t};
      ch = hex_of(o).idx();
      ce = uint32_t(hex::kFaceEdges[f2][j]);
      t = T.other_t[f2][j];
      if (ch == h0 && ce == e0) return End{0, ch, ce, t};
    }
    return End{-1, ch, ce, t};
  };
  const End back = walk(h.idx(), e, 0, false);
  if (back.result < 0) return false;
  if (back.result == 0) return walk(h.idx(), e, 1, true).result == 0;
  // A chain: start with the end's side found walking back, then rotate forward to the other.
  if (!out.push_back(half_face(HexId(back.h), hex::kEdgeFaces[back.e][back.t]))) return false;
  const End fwd = walk(back.h, back.e, 1u - back.t, true);
  if (fwd.result <= 0) return false;
  *kind = (back.result == 2 || fwd.result == 2) ? kTwoCellOpen : kTwoCellSurface;
  return true;
}

Status build_two_cell_index(Stc& s, Diag& d) {
  if (!s.dual_valid)
    return d.fail(Status::invalid_argument, "build_two_cell_index needs the dual (build_dual)");
  DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t ne = static_cast<uint32_t>(D.num_edges());
  if (!D.edge_faces.begin_rows() || !D.edge_faces.start.reserve(size_t(ne) + 1) ||
      !D.edge_sheet.resize(ne))
    return d.fail(Status::out_of_memory, "out of memory listing the faces of %u 2-cells", ne);
  Vec<HalfFaceId> row(s.alloc());
  uint32_t next = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, h)) continue;
    for (uint32_t e = 0; e < 12; ++e) {
      if (D.hex_edge[h * 12 + e].idx() != next) continue;  // first incidence of 2-cell `next`
      D.edge_sheet[EdgeId(next)] = D.hex_sheet[h * 3 + hex::edge_axis(int(e))];
      ++next;
      uint8_t kind = 0;
      if (!two_cell_faces(s, HexId(h), e, row, &kind))
        return d.fail(Status::invalid_stc,
                      "invariant 'two-cell-cycle' broken: the faces around edge %u of hex %u "
                      "do not close up",
                      e + 1, h + 1);
      if (!D.edge_faces.items.append(row.data(), row.size()) || !D.edge_faces.end_row())
        return d.fail(Status::out_of_memory, "out of memory listing the faces of the 2-cells");
    }
  }
  return Status::ok;
}

bool slot_across(const Stc& s, HexId h, uint32_t axis, uint32_t face, HexId* h2, uint32_t* axis2) {
  const DualIndex& D = s.dual;
  if (!h.valid() || h.idx() >= s.hex_nodes.size() || axis > 2 || face > 5 ||
      axis_of(face) == axis || D.hex_edge.size() != s.hex_nodes.size() * 12)
    return false;
  const Link l = s.link[half_face(h, face)];
  if (!l.is_half_face()) return false;
  // An edge of `face` parallel to `axis`, and the 2-cell it is on.
  EdgeId id;
  for (int j = 0; j < 4; ++j) {
    const int e = hex::kFaceEdges[face][j];
    if (uint32_t(hex::edge_axis(e)) == axis) {
      id = D.hex_edge[h.idx() * 12 + e];
      break;
    }
  }
  const HexId o = hex_of(l.half_face());
  const uint32_t f2 = local_face(l.half_face());
  for (int j = 0; j < 4; ++j) {
    const int e = hex::kFaceEdges[f2][j];
    if (D.hex_edge[o.idx() * 12 + e] == id) {
      *h2 = o;
      *axis2 = uint32_t(hex::edge_axis(e));
      return true;
    }
  }
  return false;
}

}  // namespace stc
