// Collapsing (paper Section 5): a face collapsed into a wedge (or two), a wedge collapsed along its
// base chord one hex at a time until the surface, with the loop cases of Figure 14, and pairs and
// knots of wedges glued to each other collapsed at once; plus the wedge description, the
// validator of states holding wedges, and the surgery primitives.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "stc/check/check.h"
#include "stc/core/union_find.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

inline bool alive(const Stc& s, HexId h) { return s.hex_flags[h] & kHexAlive; }
inline bool is_wedge(const Stc& s, HexId h) { return (s.hex_flags[h] & (kHexAlive | kHexWedge)) == (kHexAlive | kHexWedge); }

bool hex_has(const Hex8& h, NodeId v) {
  for (int i = 0; i < 8; ++i)
    if (h.n[i] == v) return true;
  return false;
}

bool quad_has(const Quad4& q, NodeId v) {
  for (int i = 0; i < 4; ++i)
    if (q.n[i] == v) return true;
  return false;
}

Vec3 midpoint(const Vec3& a, const Vec3& b) {
  return Vec3{0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z)};
}

// Where the kept node of a merge goes: a surface node keeps its place when merged with an
// interior node (the surface must not move inward); otherwise the midpoint.
Vec3 merged_position(const Stc& s, const Vec<uint8_t>& surf, NodeId keep, NodeId drop) {
  const bool a = surf[keep.idx()], b = surf[drop.idx()];
  if (a && !b) return s.node_xyz[keep];
  if (b && !a) return s.node_xyz[drop];
  return midpoint(s.node_xyz[keep], s.node_xyz[drop]);
}

// Another live hex than ex[0..nex), or a quad not in exq[0..nexq), holding both nodes: merging
// them would make it degenerate. Returns a description in msg.
bool merge_conflict_in(const Stc& s, NodeId u, NodeId v, const HexId* ex, size_t nex,
                       const QuadId* exq, size_t nexq, char* msg, size_t cap) {
  for (HexId h : s.hex_nodes.ids()) {
    bool skip = !alive(s, h);
    for (size_t i = 0; i < nex && !skip; ++i) skip = h == ex[i];
    if (skip) continue;
    if (hex_has(s.hex_nodes[h], u) && hex_has(s.hex_nodes[h], v)) {
      snprintf(msg, cap, "hex %u also holds nodes %u and %u", h.idx() + 1, u.idx() + 1,
               v.idx() + 1);
      return true;
    }
  }
  for (QuadId q : s.quad_nodes.ids()) {
    bool skip = false;
    for (size_t i = 0; i < nexq && !skip; ++i) skip = q == exq[i];
    if (skip) continue;
    if (quad_has(s.quad_nodes[q], u) && quad_has(s.quad_nodes[q], v)) {
      snprintf(msg, cap, "surface quad %u also holds nodes %u and %u", q.idx() + 1, u.idx() + 1,
               v.idx() + 1);
      return true;
    }
  }
  return false;
}

bool merge_conflict(const Stc& s, NodeId u, NodeId v, HexId ex1, HexId ex2, QuadId except,
                    char* msg, size_t cap, HexId ex3 = HexId(), HexId ex4 = HexId(),
                    QuadId except2 = QuadId()) {
  const HexId ex[4] = {ex1, ex2, ex3, ex4};
  const QuadId exq[2] = {except, except2};
  return merge_conflict_in(s, u, v, ex, 4, exq, 2, msg, cap);
}

// Whether merging u and v would join two mesh edges x-u and x-v of live hexes (but ex) for a
// node x not in allowed: each edge has its own ring of faces, which the merge does not glue,
// so the node pair would be on two 2-cells (check_wedge_state's 'two-cell-distinct'). allowed
// are the nodes whose edges to u and v lie on the faces the step glues to each other. The first
// such pair is described in msg. Only running out of memory fails.
Status merge_joins_edges(const Stc& s, NodeId u, NodeId v, const HexId* ex, size_t nex,
                         const NodeId* allowed, size_t nallowed, bool* joins, char* msg,
                         size_t cap, Diag& d) {
  *joins = false;
  Vec<uint64_t> nu(s.alloc()), nv(s.alloc());  // (neighbour << 32 | hex)
  for (HexId h : s.hex_nodes.ids()) {
    bool skip = !alive(s, h);
    for (size_t i = 0; i < nex && !skip; ++i) skip = h == ex[i];
    if (skip) continue;
    const Hex8& hx = s.hex_nodes[h];
    if (!hex_has(hx, u) && !hex_has(hx, v)) continue;
    for (int e = 0; e < hex::kEdges; ++e) {
      const NodeId a = hx.n[hex::kEdgeCorners[e][0]], b = hx.n[hex::kEdgeCorners[e][1]];
      if (a == b) continue;  // a wedge's degenerate edge
      for (int k = 0; k < 2; ++k) {
        const NodeId p = k ? b : a, x = k ? a : b;
        if (p != u && p != v) continue;
        const uint64_t key = uint64_t(x.idx()) << 32 | h.idx();
        if (!(p == u ? nu : nv).push_back(key))
          return d.fail(Status::out_of_memory, "out of memory listing edges at a merge");
      }
    }
  }
  std::sort(nu.begin(), nu.end());
  std::sort(nv.begin(), nv.end());
  size_t i = 0, j = 0;
  while (i < nu.size() && j < nv.size()) {
    const uint32_t xu = uint32_t(nu[i] >> 32), xv = uint32_t(nv[j] >> 32);
    if (xu < xv) {
      ++i;
    } else if (xv < xu) {
      ++j;
    } else {
      bool ok = xu == u.idx() || xu == v.idx();
      for (size_t k = 0; k < nallowed && !ok; ++k) ok = allowed[k].idx() == xu;
      if (!ok) {
        snprintf(msg, cap,
                 "merging nodes %u and %u would join the mesh edges %u-%u (hex %u) and %u-%u "
                 "(hex %u) into one edge on two 2-cells",
                 u.idx() + 1, v.idx() + 1, xu + 1, u.idx() + 1, uint32_t(nu[i]) + 1, xu + 1,
                 v.idx() + 1, uint32_t(nv[j]) + 1);
        *joins = true;
        return Status::ok;
      }
      ++i;
      ++j;
    }
  }
  return Status::ok;
}

// Glues what lies across two side faces of a hex being removed: two half-faces get linked to
// each other, a half-face takes over a surface quad. Fails (without changing anything) for two
// quads, an open link, or a hex glued to itself.
bool can_glue(HexId w, Link la, Link lb, char* msg, size_t cap) {
  if (la.is_open() || lb.is_open()) {
    snprintf(msg, cap, "a side face is open");
    return false;
  }
  if (la.is_quad() && lb.is_quad()) {
    snprintf(msg, cap, "surface quads %u and %u would be glued together (the surface would be "
             "pinched)", la.quad().idx() + 1, lb.quad().idx() + 1);
    return false;
  }
  if (la.is_half_face() && lb.is_half_face()) {
    const HexId ha = hex_of(la.half_face()), hb = hex_of(lb.half_face());
    if (ha == hb) {
      snprintf(msg, cap, "hex %u would be glued to itself", ha.idx() + 1);
      return false;
    }
    if (ha == w || hb == w) {
      snprintf(msg, cap, "the wedge is glued to itself across a side face");
      return false;
    }
  }
  return true;
}

void glue(Stc& s, Link la, Link lb) {
  if (la.is_quad()) link_sides(s, lb.half_face(), la);
  else if (lb.is_quad()) link_sides(s, la.half_face(), lb);
  else link_sides(s, la.half_face(), lb);
}

// A surface collapse removes quad q and merges its corners k and k+2: the other two corners lose
// a quad. One of them with three quads would be left with two sharing two edges.
bool surface_doublet(const Stc& s, QuadId q, uint32_t k, char* msg, size_t cap) {
  const Quad4& qd = s.quad_nodes[q];
  for (uint32_t j = 1; j < 4; j += 2) {
    const NodeId v = qd.n[(k + j) & 3];
    uint32_t val = 0;
    for (QuadId r : s.quad_nodes.ids())
      for (int i = 0; i < 4; ++i) val += s.quad_nodes[r].n[i] == v;
    if (val <= 3) {
      snprintf(msg, cap, "node %u would be left in %u surface quad%s sharing two edges (a node of "
               "surface valence two)", v.idx() + 1, val - 1, val == 2 ? "" : "s");
      return true;
    }
  }
  return false;
}

// A collapse reaching surface quad q merges node p with the corner across the quad. Finds p's
// corner (a quad without it is refused: the diagonal is unknown) and refuses a surface doublet
// unless o allows it; then, unless step is null, makes q the step's quad and predicts its loop
// case. Messages start with fn, then hex h's face `face`, or (face < 0) hex h reaching the surface.
Status check_surface_collapse(const Stc& s, QuadId q, NodeId p, const WedgeOptions& o, const char* fn,
                              HexId h, int face, WedgeStep* step, Diag& d) {
  const Quad4& qd = s.quad_nodes[q];
  uint32_t k = 0;
  while (k < 4 && qd.n[k] != p) ++k;
  if (k == 4) return d.fail(Status::invalid_argument, "%s: quad %u lost a corner", fn, q.idx() + 1);
  char why[200];
  if (!o.allow_surface_doublets && surface_doublet(s, q, k, why, sizeof why)) {
    if (face >= 0)
      return d.fail(Status::invalid_argument, "%s: hex %u face %d: %s", fn, h.idx() + 1, face + 1, why);
    return d.fail(Status::invalid_argument, "%s at hex %u (reaching the surface): %s", fn, h.idx() + 1,
                  why);
  }
  if (step) {
    step->quad = q;
    STC_TRY(predict_loop_case(s, q, k & 1u, &step->loop_case, d));
  }
  return Status::ok;
}

uint32_t count_sheets_self(const Stc& s) {
  uint32_t n = 0;
  for (SheetId sh : s.dual.sheet_self_intersecting.ids()) n += s.dual.sheet_self_intersecting[sh] != 0;
  return n;
}

}  // namespace

// ---- wedge description ----------------------------------------------------------------------

void wedge_corners(const Wedge& w, uint8_t zc[4], uint8_t yc[4]) {
  const uint32_t axis = axis_of(w.z_face);
  for (int k = 0; k < 4; ++k) {
    zc[k] = hex::kFaceCorners[w.z_face][(w.z0 + k) & 3];
    yc[k] = 0;
    for (int e = 4 * int(axis); e < 4 * int(axis) + 4; ++e) {
      if (hex::kEdgeCorners[e][0] == zc[k]) yc[k] = hex::kEdgeCorners[e][1];
      if (hex::kEdgeCorners[e][1] == zc[k]) yc[k] = hex::kEdgeCorners[e][0];
    }
  }
}

Status describe_wedge(const Stc& s, HexId h, uint32_t z, Wedge& w, Diag& d) {
  if (!h.valid() || h.idx() >= s.hex_nodes.size() || z > 5)
    return d.fail(Status::invalid_argument, "no hex %u face %u", h.idx() + 1, z + 1);
  if (!is_wedge(s, h))
    return d.fail(Status::invalid_argument, "hex %u is not a live wedge hex", h.idx() + 1);
  const Hex8& hx = s.hex_nodes[h];
  NodeId c[4];
  for (int k = 0; k < 4; ++k) c[k] = hx.n[hex::kFaceCorners[z][k]];
  int z0 = -1;
  for (int i = 0; i < 2; ++i)
    if (c[i] == c[i + 2] && c[i + 1] != c[(i + 3) & 3] && c[i + 1] != c[i] && c[(i + 3) & 3] != c[i]) z0 = i;
  if (z0 < 0)
    return d.fail(Status::invalid_argument,
                  "hex %u face %u (%s) is not a wedge face: corners %u %u %u %u", h.idx() + 1,
                  z + 1, local_face_name(z), c[0].idx() + 1, c[1].idx() + 1, c[2].idx() + 1,
                  c[3].idx() + 1);
  if (!s.link[half_face(h, z)].is_open())
    return d.fail(Status::invalid_argument, "hex %u face %u (%s): the wedge face is linked",
                  h.idx() + 1, z + 1, local_face_name(z));
  int distinct = 0;
  for (int i = 0; i < 8; ++i) {
    bool seen = false;
    for (int j = 0; j < i; ++j) seen |= hx.n[j] == hx.n[i];
    distinct += !seen;
  }
  if (distinct != 7)
    return d.fail(Status::invalid_argument, "hex %u has %d distinct nodes, a wedge has 7",
                  h.idx() + 1, distinct);
  w.hex = h;
  w.z_face = uint8_t(z);
  w.base_face = uint8_t(z ^ 1u);
  w.z0 = uint8_t(z0);
  uint8_t side[4];
  for (int j = 0; j < 4; ++j) {
    const int e = hex::kFaceEdges[z][(z0 + j) & 3];
    side[j] = hex::kEdgeFaces[e][0] == int(z) ? hex::kEdgeFaces[e][1] : hex::kEdgeFaces[e][0];
  }
  w.sides[0] = side[0];  // a: z edge (z0, z0+1)
  w.sides[1] = side[1];  // b: (z0+1, z0+2)
  w.sides[2] = side[3];  // c: (z0+3, z0)
  w.sides[3] = side[2];  // d: (z0+2, z0+3)
  w.apex = c[z0];
  w.blade_end[0] = c[(z0 + 1) & 3];
  w.blade_end[1] = c[(z0 + 3) & 3];
  return Status::ok;
}

Status wedge_from_record(const Stc& s, const WedgeRecord& r, Wedge& w, Diag& d) {
  STC_TRY(describe_wedge(s, r.hex, r.z_face, w, d));
  if (w.apex != r.blade_apex)
    return d.fail(Status::invalid_argument,
                  "the wedge record of hex %u names apex %u but the hex's apex is node %u",
                  r.hex.idx() + 1, r.blade_apex.idx() + 1, w.apex.idx() + 1);
  return Status::ok;
}

Status find_wedges(const Stc& s, Vec<Wedge>& out, Diag& d) {
  out.clear();
  for (HexId h : s.hex_nodes.ids()) {
    if (!is_wedge(s, h)) continue;
    bool found = false;
    for (uint32_t z = 0; z < 6 && !found; ++z) {
      if (!s.link[half_face(h, z)].is_open()) continue;
      Wedge w;
      Diag scratch;
      if (describe_wedge(s, h, z, w, scratch) != Status::ok) continue;
      if (!out.push_back(w)) return d.fail(Status::out_of_memory, "out of memory listing wedges");
      found = true;
    }
    if (!found)
      return d.fail(Status::invalid_stc, "hex %u is flagged a wedge but has no open wedge face",
                    h.idx() + 1);
  }
  return Status::ok;
}

uint32_t count_live_hexes(const Stc& s) {
  uint32_t n = 0;
  for (HexId h : s.hex_flags.ids()) n += (s.hex_flags[h] & kHexAlive) != 0;
  return n;
}

uint32_t count_wedge_hexes(const Stc& s) {
  uint32_t n = 0;
  for (HexId h : s.hex_flags.ids()) n += is_wedge(s, h);
  return n;
}

// ---- the dual of an STC with wedges ---------------------------------------------------------

namespace {

// Rows grouped by key (counting sort, items in index order): row k lists the i with key k (and,
// with keys2, the i whose second key is k, unless equal to the first).
template <class RowId, class Item, class KeyId>
bool group_rows(const KeyId* keys, const KeyId* keys2, uint32_t n, uint32_t rows, Csr<RowId, Item>& out) {
  if (!out.start.assign(size_t(rows) + 1, 0u)) return false;
  uint32_t* st = out.start.data();
  for (uint32_t i = 0; i < n; ++i) {
    if (keys[i].valid()) ++st[keys[i].idx() + 1];
    if (keys2 && keys2[i].valid() && keys2[i] != keys[i]) ++st[keys2[i].idx() + 1];
  }
  for (uint32_t r = 0; r < rows; ++r) st[r + 1] += st[r];
  if (!out.items.resize(st[rows])) return false;
  for (uint32_t i = 0; i < n; ++i) {
    if (keys[i].valid()) out.items[st[keys[i].idx()]++] = Item(i);
    if (keys2 && keys2[i].valid() && keys2[i] != keys[i]) out.items[st[keys2[i].idx()]++] = Item(i);
  }
  for (uint32_t r = rows; r > 0; --r) st[r] = st[r - 1];
  st[0] = 0;
  return true;
}

}  // namespace

Status build_wedge_dual(Stc& s, Diag& d) {
  STC_TRY(build_dual(s, d));
  DualIndex& D = s.dual;
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t ns = static_cast<uint32_t>(D.num_sheets());
  Vec<uint32_t> parent(s.alloc()), label(s.alloc());
  if (!parent.resize(ns) || !label.assign(ns, kNone))
    return d.fail(Status::out_of_memory, "out of memory joining the sheets at wedges");
  for (uint32_t i = 0; i < ns; ++i) parent[i] = i;
  bool joined = false;
  for (uint32_t h = 0; h < nh; ++h) {
    const HexId hid(h);
    if (!is_wedge(s, hid)) continue;
    for (uint32_t z = 0; z < 6; ++z) {
      Wedge w;
      Diag scratch;
      if (!s.link[half_face(hid, z)].is_open() || describe_wedge(s, hid, z, w, scratch) != Status::ok)
        continue;
      // The fold of z glues its edge (z0, z0+1) to (z0+1, z0+2): edges along the two side axes,
      // so the sheets of those two slots are one.
      const uint32_t a1 = (axis_of(z) + 1) % 3, a2 = (axis_of(z) + 2) % 3;
      const uint32_t x = uf_find(parent.data(), D.hex_sheet[h * 3 + a1].idx());
      const uint32_t y = uf_find(parent.data(), D.hex_sheet[h * 3 + a2].idx());
      if (x != y) {
        parent[x < y ? y : x] = x < y ? x : y;
        joined = true;
      }
    }
  }
  if (!joined) return Status::ok;
  // New labels in order of first slot, as build_dual numbers sheets.
  uint32_t ns2 = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, HexId(h))) continue;
    for (uint32_t a = 0; a < 3; ++a) {
      const uint32_t r = uf_find(parent.data(), D.hex_sheet[h * 3 + a].idx());
      if (label[r] == kNone) label[r] = ns2++;
    }
  }
  auto relabel = [&](SheetId x) { return x.valid() ? SheetId(label[uf_find(parent.data(), x.idx())]) : x; };
  for (uint32_t h = 0; h < nh; ++h)
    if (alive(s, HexId(h)))
      for (uint32_t a = 0; a < 3; ++a) D.hex_sheet[h * 3 + a] = relabel(D.hex_sheet[h * 3 + a]);
  for (EdgeId e : D.edge_sheet.ids()) D.edge_sheet[e] = relabel(D.edge_sheet[e]);
  for (ChordId c : D.chord_flags.ids()) {
    SheetId x = relabel(D.chord_sheet_a[c]), y = relabel(D.chord_sheet_b[c]);
    if (y < x) {
      const SheetId t = x;
      x = y;
      y = t;
    }
    D.chord_sheet_a[c] = x;
    D.chord_sheet_b[c] = y;
    if (x == y) D.chord_flags[c] |= kChordOnSelfSheet;
  }
  for (LoopId l : D.loop_sheet.ids()) D.loop_sheet[l] = relabel(D.loop_sheet[l]);
  // The sheet tables, recomputed as the validator counts them: F = slots, E = (face, pair of
  // opposite face edges) with an interior face once, V = 2-cells on the sheet of their first
  // incidence.
  if (!D.sheet_euler.assign(ns2, 0) || !D.sheet_two_cells.assign(ns2, 0u) ||
      !D.sheet_self_intersecting.assign(ns2, uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory joining the sheets at wedges");
  Vec<uint8_t> seen(s.alloc());
  if (!seen.assign(D.num_edges(), uint8_t(0))) return d.fail(Status::out_of_memory, "out of memory");
  for (uint32_t h = 0; h < nh; ++h) {
    if (!alive(s, HexId(h))) continue;
    const SheetId* hs = D.hex_sheet.data() + h * 3;
    if (hs[0] == hs[1] || hs[0] == hs[2]) D.sheet_self_intersecting[hs[0]] = 1;
    if (hs[1] == hs[2]) D.sheet_self_intersecting[hs[1]] = 1;
    for (uint32_t a = 0; a < 3; ++a) ++D.sheet_euler[hs[a]];
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(HexId(h), f)];
      if (l.is_half_face() && l.half_face().idx() < h * 6 + f) continue;
      for (int j = 0; j < 2; ++j) --D.sheet_euler[hs[hex::edge_axis(hex::kFaceEdges[f][j])]];
    }
    for (uint32_t e = 0; e < 12; ++e) {
      const uint32_t id = D.hex_edge[h * 12 + e].idx();
      if (seen[id]) continue;
      seen[id] = 1;
      ++D.sheet_euler[hs[hex::edge_axis(int(e))]];
      ++D.sheet_two_cells[hs[hex::edge_axis(int(e))]];
    }
  }
  {  // each sheet's hexes, once each, in hex order
    Csr<SheetId, HexId>& c = D.sheet_hexes;
    if (!c.start.assign(size_t(ns2) + 1, 0u)) return d.fail(Status::out_of_memory, "out of memory");
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        for (uint32_t i = 0; i < ns2; ++i) c.start[i + 1] += c.start[i];
        if (!c.items.resize(c.start[ns2])) return d.fail(Status::out_of_memory, "out of memory");
      }
      for (uint32_t h = 0; h < nh; ++h) {
        if (!alive(s, HexId(h))) continue;
        const SheetId* hs = D.hex_sheet.data() + h * 3;
        const uint32_t k[3] = {hs[0].idx(), hs[1].idx(), hs[2].idx()};
        const bool use[3] = {true, k[1] != k[0], k[2] != k[0] && k[2] != k[1]};
        for (int a = 0; a < 3; ++a) {
          if (!use[a]) continue;
          if (pass == 0) ++c.start[k[a] + 1];
          else c.items[c.start[k[a]]++] = HexId(h);
        }
      }
    }
    for (uint32_t i = ns2; i > 0; --i) c.start[i] = c.start[i - 1];
    c.start[0] = 0;
  }
  if (!group_rows(D.chord_sheet_a.data(), D.chord_sheet_b.data(),
                  static_cast<uint32_t>(D.num_chords()), ns2, D.sheet_chords) ||
      !group_rows(D.loop_sheet.data(), static_cast<const SheetId*>(nullptr),
                  static_cast<uint32_t>(D.num_loops()), ns2, D.sheet_loops))
    return d.fail(Status::out_of_memory, "out of memory joining the sheets at wedges");
  return Status::ok;
}

// ---- validator of states with wedges ---------------------------------------------------------

Status check_wedge_state(const Stc& s, Diag& d) {
  if (!s.dual_valid)
    return d.fail(Status::invalid_argument, "check_wedge_state needs the dual (build_dual)");
  if (count_wedge_hexes(s) == 0) return check_stc(s, 0, d);
  STC_TRY(check_stc(s, kCheckPartial, d));
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  const DualIndex& D = s.dual;
  Vec<uint8_t> znode(s.alloc());
  Vec<uint64_t> blades(s.alloc());
  if (!znode.assign(nn, uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory checking wedges");
  // A node pair as one key, the smaller id in the high half.
  auto pair_key = [](uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
  };
  // Every open link is the z face of a wedge; every wedge has one.
  for (uint32_t h = 0; h < nh; ++h) {
    const HexId hid(h);
    if (!alive(s, hid)) continue;
    uint32_t open = 0;
    for (uint32_t f = 0; f < 6; ++f) {
      if (!s.link[half_face(hid, f)].is_open()) continue;
      ++open;
      Wedge w;
      Diag why;
      if (!is_wedge(s, hid) || describe_wedge(s, hid, f, w, why) != Status::ok)
        return d.fail(Status::invalid_stc,
                      "invariant 'wedge-open-face' broken: hex %u face %u (%s) is open but is "
                      "not the face of a wedge%s%s",
                      h + 1, f + 1, local_face_name(f), is_wedge(s, hid) ? ": " : "",
                      is_wedge(s, hid) ? why.message() : "");
      for (int k = 0; k < 4; ++k) znode[s.hex_nodes[hid].n[hex::kFaceCorners[f][k]].idx()] = 1;
      for (int k = 0; k < 2; ++k) {
        if (!blades.push_back(pair_key(w.apex.idx(), w.blade_end[k].idx())))
          return d.fail(Status::out_of_memory, "out of memory");
      }
    }
    if (is_wedge(s, hid) && open != 1)
      return d.fail(Status::invalid_stc,
                    "invariant 'wedge-open-face' broken: wedge hex %u has %u open faces, not 1",
                    h + 1, open);
  }
  for (QuadId q : s.quad_link.ids())
    if (!s.quad_link[q].valid())
      return d.fail(Status::invalid_stc, "invariant 'quad-linked' broken: surface quad %u is on no hex",
                    q.idx() + 1);
  for (LoopId l : D.loop_flags.ids())
    if (D.loop_flags[l] & kLoopOpen)
      return d.fail(Status::invalid_stc, "invariant 'loop-closed' broken: loop %u is open",
                    l.idx() + 1);
  // Whether a node pair (pair_key) is a wedge's blade edge.
  auto is_blade = [&blades](uint64_t key) {
    for (uint64_t b : blades)
      if (b == key) return true;
    return false;
  };
  // Open 2-cell chains are blade 2-cells.
  for (EdgeId e : D.edge_boundary.ids()) {
    if (D.edge_boundary[e] != kTwoCellOpen) continue;
    const uint64_t key = uint64_t(D.edge_a[e].idx()) << 32 | D.edge_b[e].idx();
    if (!is_blade(key))
      return d.fail(Status::invalid_stc,
                    "invariant 'wedge-two-cell' broken: 2-cell %u (nodes %u-%u) ends on an open "
                    "link but is no wedge's blade edge",
                    e.idx() + 1, D.edge_a[e].idx() + 1, D.edge_b[e].idx() + 1);
  }
  // two-cell-distinct, which check_stc skips when wedges exist: a mesh edge is on one 2-cell,
  // except a wedge's blade edge, which its z face shows twice (the fold joins the two).
  {
    Vec<uint64_t> pairs(s.alloc());
    if (!pairs.resize(D.num_edges())) return d.fail(Status::out_of_memory, "out of memory");
    for (EdgeId e : D.edge_a.ids()) {
      pairs[e.idx()] = pair_key(D.edge_a[e].idx(), D.edge_b[e].idx());
    }
    std::sort(pairs.data(), pairs.data() + pairs.size());
    for (size_t i = 1; i < pairs.size(); ++i) {
      if (pairs[i] != pairs[i - 1]) continue;
      if (!is_blade(pairs[i]))
        return d.fail(Status::invalid_stc,
                      "invariant 'two-cell-distinct' broken: the mesh edge %u-%u is on two "
                      "2-cells and is no wedge's blade edge",
                      uint32_t(pairs[i] >> 32) + 1, uint32_t(pairs[i]) + 1);
    }
  }
  // Vertex links away from the wedge faces (check_stc's finished-mode rule).
  return check_vertex_links(s, znode.data(), d);
}

// ---- snapshot and primitives --------------------------------------------------------------------

StcSnapshot::StcSnapshot(Alloc& a) {
  xyz_.set_alloc(a);
  hexes_.set_alloc(a);
  flags_.set_alloc(a);
  blocks_.set_alloc(a);
  link_.set_alloc(a);
  quads_.set_alloc(a);
  quad_link_.set_alloc(a);
}

Status StcSnapshot::save(const Stc& s, Diag& d) {
  if (!xyz_.copy_from(s.node_xyz) || !hexes_.copy_from(s.hex_nodes) ||
      !flags_.copy_from(s.hex_flags) || !blocks_.copy_from(s.hex_block) ||
      !link_.copy_from(s.link) || !quads_.copy_from(s.quad_nodes) ||
      !quad_link_.copy_from(s.quad_link))
    return d.fail(Status::out_of_memory, "out of memory saving the STC of %zu hexes",
                  s.hex_nodes.size());
  return Status::ok;
}

Status StcSnapshot::restore(Stc& s, Diag& d) const {
  if (!s.node_xyz.copy_from(xyz_) || !s.hex_nodes.copy_from(hexes_) ||
      !s.hex_flags.copy_from(flags_) || !s.hex_block.copy_from(blocks_) ||
      !s.link.copy_from(link_) || !s.quad_nodes.copy_from(quads_) ||
      !s.quad_link.copy_from(quad_link_))
    return d.fail(Status::out_of_memory, "out of memory restoring the STC");
  return build_wedge_dual(s, d);
}

namespace {
template <class IdT, class T>
bool same_column(const IdVec<IdT, T>& a, const IdVec<IdT, T>& b) {
  return a.size() == b.size() && (a.size() == 0 || memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
}  // namespace

bool StcSnapshot::same_as(const Stc& s) const {
  return same_column(xyz_, s.node_xyz) && same_column(hexes_, s.hex_nodes) &&
         same_column(flags_, s.hex_flags) && same_column(blocks_, s.hex_block) &&
         same_column(link_, s.link) && same_column(quads_, s.quad_nodes) &&
         same_column(quad_link_, s.quad_link);
}

Status surface_node_mask(const Stc& s, Vec<uint8_t>& mask, Diag& d) {
  if (!mask.assign(s.node_xyz.size(), uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory marking surface nodes");
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i) mask[s.quad_nodes[q].n[i].idx()] = 1;
  return Status::ok;
}

void merge_nodes(Stc& s, NodeId keep, NodeId drop) {
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    Hex8& hx = s.hex_nodes[h];
    for (int i = 0; i < 8; ++i)
      if (hx.n[i] == drop) hx.n[i] = keep;
  }
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i)
      if (s.quad_nodes[q].n[i] == drop) s.quad_nodes[q].n[i] = keep;
}

void remove_quad(Stc& s, QuadId q) {
  const uint32_t last = static_cast<uint32_t>(s.quad_nodes.size()) - 1;
  if (q.idx() != last) {
    s.quad_nodes[q] = s.quad_nodes[QuadId(last)];
    s.quad_link[q] = s.quad_link[QuadId(last)];
    if (s.quad_link[q].valid()) s.link[s.quad_link[q]] = Link::to(q);
  }
  (void)s.quad_nodes.resize(last);  // shrinking never allocates
  (void)s.quad_link.resize(last);
}

namespace {

// Removes the valid quads of qs[0..n), highest id first (remove_quad moves the last quad into
// the freed slot, so the lower ids stay valid), each one's link cleared first. Sorts qs.
void remove_quads(Stc& s, QuadId* qs, size_t n) {
  for (size_t a = 1; a < n; ++a)
    for (size_t b = a; b > 0 && qs[b - 1] < qs[b]; --b) {
      const QuadId t = qs[b];
      qs[b] = qs[b - 1];
      qs[b - 1] = t;
    }
  for (size_t k = 0; k < n; ++k)
    if (qs[k].valid()) {
      s.quad_link[qs[k]] = HalfFaceId();
      remove_quad(s, qs[k]);
    }
}

}  // namespace

Status append_quad(Stc& s, const Quad4& q, HalfFaceId side, QuadId* out, Diag& d) {
  QuadId id;
  const Quad4 qd = q;  // q may be an element of quad_nodes
  if (!s.quad_nodes.push_back(qd, &id) || !s.quad_link.push_back(side))
    return d.fail(Status::out_of_memory, "out of memory adding a surface quad");
  if (side.valid()) s.link[side] = Link::to(id);
  if (out) *out = id;
  return Status::ok;
}

Status append_hex(Stc& s, const Hex8& h, BlockId block, uint8_t flags, HexId* out, Diag& d) {
  if (s.hex_nodes.size() + 1 > 0x7fffffffu / 6u)
    return d.fail(Status::limit_exceeded, "too many hexes");
  HexId id;
  const Hex8 hx = h;  // h may be an element of hex_nodes
  if (!s.hex_nodes.push_back(hx, &id) || !s.hex_flags.push_back(flags) ||
      !s.hex_block.push_back(block))
    return d.fail(Status::out_of_memory, "out of memory adding a hex");
  for (int f = 0; f < 6; ++f)
    if (!s.link.push_back(Link::open())) return d.fail(Status::out_of_memory, "out of memory adding a hex");
  if (out) *out = id;
  return Status::ok;
}

Status append_node(Stc& s, const Vec3& p, NodeId* out, Diag& d) {
  NodeId id;
  const Vec3 at = p;  // p may be an element of node_xyz, which push_back may move
  if (!s.node_xyz.push_back(at, &id)) return d.fail(Status::out_of_memory, "out of memory adding a node");
  if (out) *out = id;
  return Status::ok;
}

void kill_hex(Stc& s, HexId h) {
  s.hex_flags[h] = 0;
  for (uint32_t f = 0; f < 6; ++f) s.link[half_face(h, f)] = Link::open();
}

void link_sides(Stc& s, HalfFaceId hf, Link other) {
  s.link[hf] = other;
  if (other.is_quad()) s.quad_link[other.quad()] = hf;
  else if (other.is_half_face()) s.link[other.half_face()] = Link::to(hf);
}

Status finish_wedge_step(Stc& s, const StcSnapshot& before, const WedgeOptions& o,
                         WedgeStep& step, Diag& d) {
  Status st = build_wedge_dual(s, d);
  if (st == Status::ok && o.validate) st = check_wedge_state(s, d);
  if (st != Status::ok) {
    d.prefix("%s (step %u) undone: ", wedge_op_name(step.op), step.index + 1);
    const Status failed = d.code() != Status::ok ? d.code() : st;
    Diag scratch;
    if (before.restore(s, scratch) != Status::ok) {
      // Not undone: the caller must not take s for the state before the step.
      d.prefix("(and restoring failed: %s) ", scratch.message());
      return d.fail(Status::out_of_memory, "%s", Diag(d).message());
    }
    return failed;
  }
  const DualIndex& D = s.dual;
  step.hexes = count_live_hexes(s);
  step.quads = static_cast<uint32_t>(s.quad_nodes.size());
  step.sheets = static_cast<uint32_t>(D.num_sheets());
  step.loops = static_cast<uint32_t>(D.num_loops());
  step.self_sheets = count_sheets_self(s);
  step.wedges = count_wedge_hexes(s);
  Degree2Count dc;
  STC_TRY(count_degree2(s, dc, d));
  step.degree2 = dc.two_cells;
  if (o.on_step) o.on_step(o.user, s, step);
  return Status::ok;
}

const char* wedge_op_name(WedgeOp op) {
  switch (op) {
    case WedgeOp::collapse_surface_face: return "collapse_surface_face";
    case WedgeOp::collapse_interior_face: return "collapse_interior_face";
    case WedgeOp::collapse_wedge: return "collapse_wedge";
    case WedgeOp::open_edges: return "open_edges";
    case WedgeOp::drive: return "drive";
    case WedgeOp::open_face: return "open_face";
    case WedgeOp::pillow: return "pillow";
  }
  return "?";
}

const char* loop_case_name(LoopCase c) {
  switch (c) {
    case LoopCase::none: return "none";
    case LoopCase::split: return "case 1 (a loop split into two)";
    case LoopCase::keep: return "case 2 (the loop stays one)";
    case LoopCase::splice: return "case 3 (two loops spliced into one)";
  }
  return "?";
}

const char* loop_change_name(LoopCase c, WedgeOp op) {
  if (op != WedgeOp::open_edges && op != WedgeOp::open_face) return loop_case_name(c);
  switch (c) {
    case LoopCase::none: return "none";
    case LoopCase::split: return "case 1 read backwards (two loops spliced into one)";
    case LoopCase::keep: return "case 2 read backwards (the loop stays one)";
    case LoopCase::splice: return "case 3 read backwards (a loop split into two)";
  }
  return "?";
}

// ---- Figure 14 ---------------------------------------------------------------------------------

Status predict_loop_case(const Stc& s, QuadId q, uint32_t diagonal, LoopCase* out, Diag& d) {
  if (!q.valid() || q.idx() >= s.quad_nodes.size() || diagonal > 1)
    return d.fail(Status::invalid_argument, "no surface quad %u diagonal %u", q.idx() + 1, diagonal);
  Vec<QuadAdj> adj(s.alloc());
  STC_TRY(build_quad_adjacency(s, adj, d));
  // Follow the loop that leaves q across edge 2 (slot 0) until it comes back to q.
  const size_t nq = s.quad_nodes.size();
  QuadAdj cur = adj[4 * q.idx() + 2];
  for (size_t guard = 0; guard <= 2 * nq + 4; ++guard) {
    if (!cur.quad.valid())
      return d.fail(Status::open_surface, "the loop through quad %u runs off an open surface",
                    q.idx() + 1);
    if (cur.quad == q) break;
    cur = adj[4 * cur.quad.idx() + (cur.edge ^ 2u)];
  }
  if (cur.quad != q) return d.fail(Status::invalid_stc, "the loop through quad %u does not close", q.idx() + 1);
  const uint32_t in = cur.edge;
  if (in == 0) {  // came back through slot 0: slot 1 is another loop
    *out = LoopCase::splice;
    return Status::ok;
  }
  if (in == 2) return d.fail(Status::invalid_stc, "the loop through quad %u comes back reversed", q.idx() + 1);
  // Merged edge pairs: (k, k+1) and (k+2, k+3); the arc from edge 2 back to edge `in` closes on
  // its own when `in` is merged with edge 2.
  const uint32_t partner_of_2 = diagonal == 0 ? 3u : 1u;
  *out = in == partner_of_2 ? LoopCase::split : LoopCase::keep;
  return Status::ok;
}

// ---- collapsing ---------------------------------------------------------------------------------

Status collapse_face(Stc& s, HalfFaceId side, uint32_t diagonal, const WedgeOptions& o,
                     WedgeStep& step, Diag& d) {
  if (!side.valid() || side.idx() >= s.link.size() || diagonal > 1)
    return d.fail(Status::invalid_argument, "collapse_face: no half-face %u / diagonal %u",
                  side.idx() + 1, diagonal);
  const HexId h = hex_of(side);
  const uint32_t f = local_face(side);
  if (!alive(s, h)) return d.fail(Status::invalid_argument, "collapse_face: hex %u is removed", h.idx() + 1);
  if (s.hex_flags[h] & kHexWedge)
    return d.fail(Status::invalid_argument, "collapse_face: hex %u is already a wedge", h.idx() + 1);
  const Link l = s.link[side];
  if (l.is_open())
    return d.fail(Status::invalid_argument, "collapse_face: hex %u face %u is open", h.idx() + 1, f + 1);
  const Hex8& hx = s.hex_nodes[h];
  const NodeId p = hx.n[hex::kFaceCorners[f][diagonal]], r = hx.n[hex::kFaceCorners[f][diagonal + 2]];
  HexId h2;
  QuadId q;
  if (l.is_half_face()) {
    h2 = hex_of(l.half_face());
    if (s.hex_flags[h2] & kHexWedge)
      return d.fail(Status::invalid_argument, "collapse_face: hex %u across the face is a wedge",
                    h2.idx() + 1);
  } else {
    q = l.quad();
  }
  char why[160];
  if (merge_conflict(s, p, r, h, h2, q, why, sizeof why))
    return d.fail(Status::invalid_argument, "collapse_face: hex %u face %u: %s", h.idx() + 1, f + 1, why);
  Vec<uint8_t> surf(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  if (!q.valid() && surf[p.idx()] && surf[r.idx()])
    return d.fail(Status::invalid_argument,
                  "collapse_face: the interior face %u of hex %u joins surface nodes %u and %u "
                  "diagonally: merging them would pinch the surface",
                  f + 1, h.idx() + 1, p.idx() + 1, r.idx() + 1);
  begin_step(step, q.valid() ? WedgeOp::collapse_surface_face : WedgeOp::collapse_interior_face);
  step.hex = h;
  step.node_a = p;
  step.node_b = r;
  step.quad = q;
  // The quad's corners are the face's corners up to a rotation: p's corner gives the diagonal.
  if (q.valid())
    STC_TRY(check_surface_collapse(s, q, p, o, "collapse_face", h, int(f), &step, d));
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  s.node_xyz[p] = merged_position(s, surf, p, r);
  merge_nodes(s, p, r);
  if (q.valid()) {
    s.link[side] = Link::open();
    s.quad_link[q] = HalfFaceId();
    remove_quad(s, q);
  } else {
    const HalfFaceId other = l.half_face();
    s.link[side] = Link::open();
    s.link[other] = Link::open();
    s.hex_flags[h2] |= kHexWedge;
  }
  s.hex_flags[h] |= kHexWedge;
  Status st = describe_wedge(s, h, f, step.next, d);
  if (st == Status::ok && h2.valid())
    st = describe_wedge(s, h2, local_face(l.half_face()), step.second, d);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  return finish_wedge_step(s, snap, o, step, d);
}

namespace {

Status mark_new_wedge(Stc& s, HexId h, uint32_t f, int* made, WedgeStep& step, Diag& d);
Status fold_merged_faces(Stc& s, int* made, WedgeStep& step, Diag& d);

// True when every live hex (but ex) and quad holding both u and v holds them as a diagonal of
// one of its faces (and is no wedge): the merge folds those faces, it makes nothing else
// degenerate.
bool merge_only_folds(const Stc& s, NodeId u, NodeId v, const HexId* ex, size_t nex) {
  for (HexId h : s.hex_nodes.ids()) {
    bool skip = !alive(s, h);
    for (size_t i = 0; i < nex && !skip; ++i) skip = h == ex[i];
    if (skip || !hex_has(s.hex_nodes[h], u) || !hex_has(s.hex_nodes[h], v)) continue;
    if (s.hex_flags[h] & kHexWedge) return false;
    bool diag = false;
    for (int f = 0; f < 6 && !diag; ++f)
      for (int i = 0; i < 2; ++i) {
        const NodeId a = s.hex_nodes[h].n[hex::kFaceCorners[f][i]];
        const NodeId b = s.hex_nodes[h].n[hex::kFaceCorners[f][i + 2]];
        diag = diag || (a == u && b == v) || (a == v && b == u);
      }
    if (!diag) return false;
  }
  for (QuadId q : s.quad_nodes.ids()) {
    const Quad4& qd = s.quad_nodes[q];
    if (!quad_has(qd, u) || !quad_has(qd, v)) continue;
    if (!((qd.n[0] == u && qd.n[2] == v) || (qd.n[0] == v && qd.n[2] == u) ||
          (qd.n[1] == u && qd.n[3] == v) || (qd.n[1] == v && qd.n[3] == u)))
      return false;
  }
  return true;
}

// collapse_wedge when the base face of w (A) lies on side face g of the wedge pw (B): A's
// collapse folds g (A's base diagonal is a diagonal of g), so B would be folded twice, and
// its two folds share one of B's blade edges. The step goes on through B at once: B goes too,
// collapsed along A's chord (from g to the opposite face), which merges the diagonal of that
// face under the new apex; of the four faces around g, the one sharing B's blade with B's z
// face takes B's z (its hex across becomes B's wedge, one hex sideways), the two sharing the
// other blade are glued (as any collapse glues them), and the hex across the opposite face
// becomes A's wedge (step.next). Either face on a surface quad instead: the merges fold the
// quad, it goes, and that wedge is resolved. A face that would open on another wedge C goes on
// the same way (up to o.through_max wedges in all): on a side of C, through C (its z moves one
// hex sideways in turn); on C's base, with C's apex over the merged diagonal, C meets the fold
// and goes (its sides glued a-b, c-d). The plan (which hexes go, which face pairs are glued,
// which diagonals merge, which faces open) is made first; then checked: refused (nothing
// changed) when a face that would be opened is a wedge's otherwise, when two new wedges would be
// one hex, when the faces to glue cannot be, or when a merge would make another hex or quad
// degenerate, pinch the surface or leave a surface node of valence two (unless o allows it).
constexpr int kMaxThrough = 8;

struct ThroughPlan {
  const Stc& s;
  Vec<uint8_t>& surf;       // surface nodes; a merge's kept node takes the flag of both
  uint32_t max_wedges = 1;  // wedges gone through or met, beyond A
  HexId gone[kMaxThrough + 1];
  int ngone = 0;
  HalfFaceId glue[2 * (kMaxThrough + 1)][2];  // face pairs of gone hexes whose far sides glue
  int nglue = 0;
  NodeId keep[kMaxThrough + 1], drop[kMaxThrough + 1];  // merges, in order, names at that time
  uint8_t both_surf[kMaxThrough + 1] = {};             // both nodes on the surface
  int nmerge = 0;
  HalfFaceId exit[2 * (kMaxThrough + 1)];  // faces of gone hexes that open what lies across
  Link target[2 * (kMaxThrough + 1)];      // that (a live hex's face, or a quad), in order
  int nexit = 0;
  // Two opened faces facing each other (both hexes gone): the two folds meet there and the face
  // goes. met[i][0] found met[i][1] first; met_ok[i] when the second found the first.
  HalfFaceId met[kMaxThrough + 1][2];
  bool met_ok[kMaxThrough + 1] = {};
  int nmet = 0;
  char pre[96];                             // "collapse_wedge at hex A through the wedge hex B"
  explicit ThroughPlan(const Stc& st, Vec<uint8_t>& sf) : s(st), surf(sf) {}

  bool is_gone(HexId h) const {
    for (int i = 0; i < ngone; ++i)
      if (gone[i] == h) return true;
    return false;
  }
  HalfFaceId partner(HalfFaceId hf) const {
    for (int i = 0; i < nglue; ++i) {
      if (glue[i][0] == hf) return glue[i][1];
      if (glue[i][1] == hf) return glue[i][0];
    }
    return HalfFaceId();
  }
  bool is_exit(HalfFaceId hf) const {
    for (int i = 0; i < nexit; ++i)
      if (exit[i] == hf) return true;
    return false;
  }
  NodeId rep(NodeId n) const {
    for (int i = 0; i < nmerge; ++i)
      if (n == drop[i]) n = keep[i];
    return n;
  }
  // What lies across a face once the glues are made: through glued pairs of gone hexes to a live
  // hex's face or a quad. *at gets the gone face a path ends on instead (invalid: none).
  Link across(Link l, HalfFaceId* at) const {
    *at = HalfFaceId();
    for (int guard = 0; guard < 4 * (kMaxThrough + 1) && l.is_half_face(); ++guard) {
      if (!is_gone(hex_of(l.half_face()))) return l;
      const HalfFaceId p = partner(l.half_face());
      if (!p.valid()) {
        *at = l.half_face();
        return Link::open();
      }
      l = s.link[p];
    }
    if (l.is_half_face()) *at = l.half_face();  // a closed path
    return l.is_half_face() ? Link::open() : l;
  }
  void add_merge(NodeId u, NodeId v, bool prefer_u) {
    const bool keep_u = prefer_u || surf[u.idx()] || !surf[v.idx()];
    keep[nmerge] = keep_u ? u : v;
    drop[nmerge] = keep_u ? v : u;
    both_surf[nmerge] = surf[u.idx()] && surf[v.idx()];
    surf[keep[nmerge].idx()] = surf[u.idx()] | surf[v.idx()];
    ++nmerge;
  }
};

Status plan_exit(ThroughPlan& P, HalfFaceId ex, const char* what, Diag& d);

// B (wedge pw) folded at its side face g by the merges so far: collapsed along the chord from g.
Status plan_through(ThroughPlan& P, const Wedge& pw, uint32_t g, Diag& d) {
  const Stc& s = P.s;
  const HexId bh = pw.hex;
  P.gone[P.ngone++] = bh;
  NodeId bn[8];
  for (int i = 0; i < 8; ++i) bn[i] = P.rep(s.hex_nodes[bh].n[i]);
  int p = -1;
  for (int i = 0; i < 2; ++i)
    if (bn[hex::kFaceCorners[g][i]] == bn[hex::kFaceCorners[g][i + 2]]) p = p < 0 ? i : 2;
  if (p < 0 || p > 1)
    return d.fail(Status::unsupported, "%s: the merged diagonal is no diagonal of side face %u of "
                  "the wedge hex %u: not handled", P.pre, g + 1, bh.idx() + 1);
  // The fold of g: z' = g with its apex at position p; its base g^1, the corners under z'.
  const uint32_t gb = g ^ 1u, axis = axis_of(g);
  uint8_t gy[4];
  for (int k = 0; k < 4; ++k) {
    const uint8_t gz = hex::kFaceCorners[g][(p + k) & 3];
    gy[k] = 0;
    for (int e = 4 * int(axis); e < 4 * int(axis) + 4; ++e) {
      if (hex::kEdgeCorners[e][0] == gz) gy[k] = hex::kEdgeCorners[e][1];
      if (hex::kEdgeCorners[e][1] == gz) gy[k] = hex::kEdgeCorners[e][0];
    }
  }
  const NodeId u2 = bn[gy[0]], v2 = bn[gy[2]];
  // The faces around g: side[j] on g's edge (p+j, p+j+1); pairs (0,1) and (2,3) share a blade.
  uint32_t side[4];
  for (int j = 0; j < 4; ++j) {
    const int e = hex::kFaceEdges[g][(p + j) & 3];
    side[j] = hex::kEdgeFaces[e][0] == int(g) ? hex::kEdgeFaces[e][1] : hex::kEdgeFaces[e][0];
  }
  int zk = -1;
  for (int j = 0; j < 4; ++j)
    if (side[j] == pw.z_face) zk = j;
  if (zk < 0 || u2 == v2)
    return d.fail(Status::unsupported, "%s: the wedge hex %u is folded beside its side face %u "
                  "otherwise: not handled", P.pre, bh.idx() + 1, g + 1);
  const uint32_t xf = side[zk ^ 1];  // takes B's z
  P.glue[P.nglue][0] = half_face(bh, side[2 * (1 - zk / 2)]);
  P.glue[P.nglue][1] = half_face(bh, side[2 * (1 - zk / 2) + 1]);
  ++P.nglue;
  P.add_merge(u2, v2, false);
  STC_TRY(plan_exit(P, half_face(bh, gb), "the face across", d));
  return plan_exit(P, half_face(bh, xf), "the face taking its z face", d);
}

// A gone hex's face ex opens what lies across it: a plain hex (a new wedge) or a quad (it
// folds), or, within P.max_wedges, a wedge the collapse goes on through or meets.
Status plan_exit(ThroughPlan& P, HalfFaceId ex, const char* what, Diag& d) {
  const Stc& s = P.s;
  HalfFaceId at;
  const Link l = P.across(s.link[ex], &at);
  if (l.is_open() && at.valid() && P.is_gone(hex_of(at))) {
    for (int i = 0; i < P.nmet; ++i)
      if (P.met[i][0] == at && P.met[i][1] == ex && !P.met_ok[i]) {
        P.met_ok[i] = true;
        return Status::ok;
      }
    if (P.nmet <= kMaxThrough) {
      P.met[P.nmet][0] = ex;
      P.met[P.nmet][1] = at;
      ++P.nmet;
      return Status::ok;
    }
  }
  if (l.is_open())
    return d.fail(Status::unsupported, "%s: %s (hex %u) is %s: not handled", P.pre, what,
                  hex_of(ex).idx() + 1, at.valid() ? "inside the collapse" : "open");
  if (l.is_half_face() && (s.hex_flags[hex_of(l.half_face())] & kHexWedge)) {
    const HexId ch = hex_of(l.half_face());
    const uint32_t f = local_face(l.half_face());
    Wedge cw;
    Diag why;
    bool ok = false;
    for (uint32_t z = 0; z < 6 && !ok; ++z)
      ok = s.link[half_face(ch, z)].is_open() && describe_wedge(s, ch, z, cw, why) == Status::ok;
    if (!ok || uint32_t(P.ngone - 1) >= P.max_wedges || P.ngone > kMaxThrough || f == cw.z_face)
      return d.fail(Status::unsupported, "%s: %s (hex %u) is on the wedge hex %u: not handled",
                    P.pre, what, hex_of(ex).idx() + 1, ch.idx() + 1);
    if (f != cw.base_face) return plan_through(P, cw, f, d);
    // C's base: C meets the fold. Its apex must lie over the merged diagonal (in line).
    uint8_t zc[4], yc[4];
    wedge_corners(cw, zc, yc);
    const Hex8& cx = s.hex_nodes[ch];
    if (P.rep(cx.n[yc[0]]) != P.rep(cx.n[yc[2]]) || P.rep(cx.n[yc[1]]) == P.rep(cx.n[yc[3]]))
      return d.fail(Status::unsupported, "%s: %s meets the wedge hex %u out of line: not handled",
                    P.pre, what, ch.idx() + 1);
    P.gone[P.ngone++] = ch;
    for (int k = 0; k < 4; k += 2) {
      P.glue[P.nglue][0] = half_face(ch, cw.sides[k]);
      P.glue[P.nglue][1] = half_face(ch, cw.sides[k + 1]);
      ++P.nglue;
    }
    return Status::ok;
  }
  P.exit[P.nexit] = ex;
  P.target[P.nexit] = l;
  ++P.nexit;
  return Status::ok;
}

Status collapse_through_wedge(Stc& s, const Wedge& w, const Wedge& pw, uint32_t g,
                              const WedgeOptions& o, WedgeStep& step, Diag& d) {
  const HexId wh = w.hex, bh = pw.hex;
  uint8_t zc[4], yc[4];
  wedge_corners(w, zc, yc);
  const NodeId y0 = s.hex_nodes[wh].n[yc[0]], y2 = s.hex_nodes[wh].n[yc[2]];
  Vec<uint8_t> surf(s.alloc()), surf0(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  STC_TRY(surface_node_mask(s, surf0, d));
  ThroughPlan P(s, surf);
  P.max_wedges = o.through_max == 0 ? 1u : (o.through_max < uint32_t(kMaxThrough) ? o.through_max
                                                                                : uint32_t(kMaxThrough));
  snprintf(P.pre, sizeof P.pre, "collapse_wedge at hex %u through the wedge hex %u", wh.idx() + 1,
           bh.idx() + 1);
  P.gone[P.ngone++] = wh;
  for (int k = 0; k < 4; k += 2) {
    P.glue[P.nglue][0] = half_face(wh, w.sides[k]);
    P.glue[P.nglue][1] = half_face(wh, w.sides[k + 1]);
    ++P.nglue;
  }
  P.add_merge(y0, y2, true);
  STC_TRY(plan_through(P, pw, g, d));
  // Folds that meet: each found from both sides, the face folded along one diagonal.
  for (int i = 0; i < P.nmet; ++i) {
    NodeId m[4];
    for (int k = 0; k < 4; ++k)
      m[k] = P.rep(s.hex_nodes[hex_of(P.met[i][0])].n[hex::kFaceCorners[local_face(P.met[i][0])][k]]);
    if (!P.met_ok[i] || (m[0] == m[2]) == (m[1] == m[3]))
      return d.fail(Status::unsupported, "%s: a face opened by the collapse (hex %u) is inside the "
                    "collapse: not handled", P.pre, hex_of(P.met[i][0]).idx() + 1);
  }
  // The plan is made with the glues known at each point; what lies across every opened face
  // must be the same with all of them, and the new wedges distinct hexes.
  HexId news[2 * (kMaxThrough + 1)];
  QuadId quads[2 * (kMaxThrough + 1)];
  int nnew = 0, nq = 0;
  for (int i = 0; i < P.nexit; ++i) {
    HalfFaceId at;
    const Link l = P.across(s.link[P.exit[i]], &at);
    if (!(l == P.target[i]))
      return d.fail(Status::unsupported, "%s: a face opened by the collapse lies on a path of "
                    "glued faces: not handled", P.pre);
    if (l.is_quad()) {
      quads[nq++] = l.quad();
      continue;
    }
    const HexId h = hex_of(l.half_face());
    for (int j = 0; j < nnew; ++j)
      if (news[j] == h)
        return d.fail(Status::unsupported, "%s: two new wedges would be hex %u: not handled",
                      P.pre, h.idx() + 1);
    news[nnew++] = h;
  }
  char why[200];
  // Each glued pair of a wedge gone through (A's are checked by collapse_wedge): its two far
  // sides, unless the path ends at an opened face (that face's hex takes the fold).
  for (int i = 2; i < P.nglue; ++i) {
    HalfFaceId at1, at2;
    const Link l1 = P.across(s.link[P.glue[i][0]], &at1), l2 = P.across(s.link[P.glue[i][1]], &at2);
    if ((at1.valid() && P.is_exit(at1)) || (at2.valid() && P.is_exit(at2))) continue;
    if (!can_glue(hex_of(P.glue[i][0]), l1, l2, why, sizeof why))
      return d.fail(Status::invalid_argument, "%s: %s", P.pre, why);
  }
  if (merge_conflict_in(s, y0, y2, P.gone, size_t(P.ngone), nullptr, 0, why, sizeof why))
    return d.fail(Status::invalid_argument, "collapse_wedge at hex %u: %s", wh.idx() + 1, why);
  // Two surface nodes merged diagonally pinch the surface, unless they fold a quad that goes.
  auto on_quad = [&](QuadId q, NodeId a, NodeId b, int upto) {
    bool ha = false, hb = false;
    for (int i = 0; i < 4; ++i) {
      NodeId n = s.quad_nodes[q].n[i];
      for (int k = 0; k < upto; ++k)
        if (n == P.drop[k]) n = P.keep[k];
      ha = ha || n == a;
      hb = hb || n == b;
    }
    return ha && hb;
  };
  for (int k = 0; k < P.nmerge; ++k) {
    bool folds = false;
    for (int j = 0; j < nq && k > 0; ++j) folds = folds || on_quad(quads[j], P.keep[k], P.drop[k], k);
    if (P.both_surf[k] && !folds)
      return d.fail(Status::invalid_argument, "%s: a merge joins two surface nodes diagonally (the "
                    "surface would be pinched)", P.pre);
  }
  begin_step(step, WedgeOp::collapse_wedge);
  step.hex = wh;
  step.node_a = y0;
  step.node_b = y2;
  step.through = true;
  step.through_wedges = uint32_t(P.ngone - 1);
  // A quad that folds: the corner of its folding diagonal gives the loop case (the first one's).
  for (int j = 0; j < nq; ++j) {
    const Quad4& qd = s.quad_nodes[quads[j]];
    NodeId m[4];
    for (int i = 0; i < 4; ++i) m[i] = P.rep(qd.n[i]);
    int fold = -1;
    for (int i = 0; i < 2; ++i)
      if (m[i] == m[i + 2]) fold = i;
    if (fold < 0)
      return d.fail(Status::unsupported, "%s: surface quad %u does not fold: not handled", P.pre,
                    quads[j].idx() + 1);
    STC_TRY(check_surface_collapse(s, quads[j], qd.n[fold], o, "collapse_wedge", wh, -1,
                                   step.quad.valid() ? nullptr : &step, d));
  }
  // The live faces and quads across the gone hexes, checked after the surgery.
  Link near[6 * (kMaxThrough + 1)];
  int nnear = 0;
  for (int i = 0; i < P.ngone; ++i)
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(P.gone[i], f)];
      if (l.is_quad() || (l.is_half_face() && !P.is_gone(hex_of(l.half_face())))) near[nnear++] = l;
    }
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  for (int i = 0; i < P.nglue; ++i) glue(s, s.link[P.glue[i][0]], s.link[P.glue[i][1]]);
  for (int i = 0; i < P.nexit; ++i) {
    if (P.target[i].is_half_face()) s.link[P.target[i].half_face()] = Link::open();
    else s.quad_link[P.target[i].quad()] = HalfFaceId();
  }
  for (int i = 0; i < P.ngone; ++i) kill_hex(s, P.gone[i]);
  Status st = Status::ok;
  char joined[200] = "";
  bool joined_any = false;
  for (int k = 0; k < P.nmerge && st == Status::ok; ++k) {
    // The first merge was checked before; the later ones on the names after those before.
    if (k > 0 && merge_conflict_in(s, P.keep[k], P.drop[k], news, size_t(nnew), quads, size_t(nq),
                                   why, sizeof why) &&
        !(o.through_fold_faces && merge_only_folds(s, P.keep[k], P.drop[k], news, size_t(nnew))))
      st = d.fail(Status::invalid_argument, "%s: %s", P.pre, why);
    if (st != Status::ok) break;
    if (!o.through_fold_faces) {
      // Edges at the two nodes to a node of no gone hex lie on no glued face (the gone hexes
      // are dead now: their nodes, and the names earlier merges kept, are let through). With
      // through_fold_faces a face holding both edges folds (its edges become blade edges): the
      // validator judges that.
      NodeId allowed[8 * (kMaxThrough + 1) + kMaxThrough + 1];
      size_t nallowed = 0;
      for (int i = 0; i < P.ngone; ++i)
        for (int c = 0; c < 8; ++c) allowed[nallowed++] = s.hex_nodes[P.gone[i]].n[c];
      for (int j = 0; j < k; ++j) allowed[nallowed++] = P.keep[j];
      // The first such merge is refused after the checks below (theirs take precedence).
      bool joins = false;
      char later[200];
      st = merge_joins_edges(s, P.keep[k], P.drop[k], nullptr, 0, allowed, nallowed, &joins,
                             joined_any ? later : joined, sizeof joined, d);
      if (st != Status::ok) break;
      joined_any = joined_any || joins;
    }
    s.node_xyz[P.keep[k]] = merged_position(s, surf0, P.keep[k], P.drop[k]);
    merge_nodes(s, P.keep[k], P.drop[k]);
    surf0[P.keep[k].idx()] = surf0[P.keep[k].idx()] | surf0[P.drop[k].idx()];
  }
  // No live face or quad may be left linked into a gone hex (a glued path that ended inside).
  for (int i = 0; i < nnear && st == Status::ok; ++i) {
    const Link l = near[i].is_half_face() ? s.link[near[i].half_face()] : Link::open();
    const HalfFaceId q = near[i].is_quad() ? s.quad_link[near[i].quad()] : HalfFaceId();
    if ((l.is_half_face() && !alive(s, hex_of(l.half_face()))) || (q.valid() && !alive(s, hex_of(q))))
      st = d.fail(Status::unsupported, "%s: a glued path ends inside the collapse: not handled",
                  P.pre);
  }
  int made = 0;
  if (st == Status::ok) remove_quads(s, quads, size_t(nq));
  for (int i = 0; i < P.nexit && st == Status::ok; ++i)
    if (P.target[i].is_half_face())
      st = mark_new_wedge(s, hex_of(P.target[i].half_face()), local_face(P.target[i].half_face()),
                          &made, step, d);
  // Faces of other hexes the merges fold (o.through_fold_faces): they open as in a knot collapse,
  // but the step must not leave more wedges than it removes.
  if (st == Status::ok && o.through_fold_faces) {
    st = fold_merged_faces(s, &made, step, d);
    if (st == Status::ok && made > P.ngone)
      st = d.fail(Status::invalid_argument, "%s: the %d wedges would leave %d (faces folded by the "
                  "merges)", P.pre, P.ngone, made);
  }
  if (st == Status::ok && joined_any)
    st = d.fail(Status::invalid_argument, "%s: %s", P.pre, joined);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  step.resolved = made == 0;
  return finish_wedge_step(s, snap, o, step, d);
}

}  // namespace

Status collapse_wedge(Stc& s, const Wedge& w0, const WedgeOptions& o, WedgeStep& step, Diag& d) {
  Wedge w;
  STC_TRY(describe_wedge(s, w0.hex, w0.z_face, w, d));
  const HexId wh = w.hex;
  uint8_t zc[4], yc[4];
  wedge_corners(w, zc, yc);
  const Hex8& hx = s.hex_nodes[wh];
  const NodeId y0 = hx.n[yc[0]], y2 = hx.n[yc[2]], y1 = hx.n[yc[1]], y3 = hx.n[yc[3]];
  const HalfFaceId hy = half_face(wh, w.base_face);
  const Link ly = s.link[hy];
  const Link la = s.link[half_face(wh, w.sides[0])], lb = s.link[half_face(wh, w.sides[1])];
  const Link lc = s.link[half_face(wh, w.sides[2])], ld = s.link[half_face(wh, w.sides[3])];
  char why[200];
  if (!can_glue(wh, la, lb, why, sizeof why) || !can_glue(wh, lc, ld, why, sizeof why))
    return d.fail(Status::invalid_argument, "collapse_wedge at hex %u: %s", wh.idx() + 1, why);
  if (ly.is_open())
    return d.fail(Status::unsupported,
                  "collapse_wedge at hex %u: its base face is open too (it meets another wedge "
                  "face to face): not handled", wh.idx() + 1);
  HexId prev;
  QuadId qy;
  Wedge other;  // the meeting wedge, when the previous hex is one
  bool meet = false;
  // The meeting wedge's apex lies over the other diagonal of the shared face (the two folds
  // cross): that diagonal is merged too, so the shared face shrinks to one edge.
  bool crossed = false;
  if (ly.is_half_face()) {
    prev = hex_of(ly.half_face());
    if (s.hex_flags[prev] & kHexWedge) {
      // Two wedges meeting (a blind chord collapsed from one face, its two wedges come round to
      // each other): the previous hex must be a wedge whose base face is the one across, with
      // its apex corners over the corners this step merges. Then it is folded at both ends of
      // its chord, its side faces pair up the same way at both folds, and it goes too.
      Wedge pw;
      Diag why;
      bool ok = false;
      for (uint32_t z = 0; z < 6 && !ok; ++z)
        ok = s.link[half_face(prev, z)].is_open() && describe_wedge(s, prev, z, pw, why) == Status::ok;
      uint8_t pzc[4], pyc[4];
      if (ok) wedge_corners(pw, pzc, pyc);
      const Hex8& px = s.hex_nodes[prev];
      if (ok && pw.base_face != local_face(ly.half_face()) && pw.z_face != local_face(ly.half_face()) &&
          o.collapse_through_wedges)
        return collapse_through_wedge(s, w, pw, local_face(ly.half_face()), o, step, d);
      if (!ok || pw.base_face != local_face(ly.half_face()))
        return d.fail(Status::unsupported,
                      "collapse_wedge at hex %u: the previous hex %u on the base chord is a wedge "
                      "whose base chord is another (it does not face this one): not handled",
                      wh.idx() + 1, prev.idx() + 1);
      const bool in_line =
          (px.n[pyc[0]] == y0 && px.n[pyc[2]] == y2) || (px.n[pyc[0]] == y2 && px.n[pyc[2]] == y0);
      crossed = !in_line && ((px.n[pyc[0]] == y1 && px.n[pyc[2]] == y3) ||
                             (px.n[pyc[0]] == y3 && px.n[pyc[2]] == y1));
      if (!in_line && !crossed)
        return d.fail(Status::unsupported,
                      "collapse_wedge at hex %u: the previous hex %u on the base chord is a wedge "
                      "whose apex lies over no diagonal of the shared face: not handled",
                      wh.idx() + 1, prev.idx() + 1);
      // Either wedge glued across a side face into the other: the pairwise glue would leave a
      // link into a removed hex.
      for (int k = 0; k < 4; ++k) {
        const Link lw = s.link[half_face(wh, w.sides[k])], lp = s.link[half_face(prev, pw.sides[k])];
        if ((lw.is_half_face() && hex_of(lw.half_face()) == prev) ||
            (lp.is_half_face() && hex_of(lp.half_face()) == wh))
          return d.fail(Status::unsupported,
                        "collapse_wedge at hex %u: the meeting wedge hex %u is also across a side "
                        "face: not handled", wh.idx() + 1, prev.idx() + 1);
      }
      other = pw;
      meet = true;
    }
  } else {
    qy = ly.quad();
  }
  if (merge_conflict(s, y0, y2, wh, prev, qy, why, sizeof why) ||
      (crossed && merge_conflict(s, y1, y3, wh, prev, qy, why, sizeof why)))
    return d.fail(Status::invalid_argument, "collapse_wedge at hex %u: %s", wh.idx() + 1, why);
  Vec<uint8_t> surf(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  for (int k = 0; k < (crossed ? 2 : 1); ++k) {
    const NodeId u = k ? y1 : y0, v = k ? y3 : y2;
    if (!qy.valid() && surf[u.idx()] && surf[v.idx()])
      return d.fail(Status::invalid_argument,
                    "collapse_wedge at hex %u: the base face joins surface nodes %u and %u "
                    "diagonally: merging them would pinch the surface",
                    wh.idx() + 1, u.idx() + 1, v.idx() + 1);
  }
  begin_step(step, WedgeOp::collapse_wedge);
  step.hex = wh;
  step.node_a = y0;
  step.node_b = y2;
  step.quad = qy;
  if (qy.valid())
    STC_TRY(check_surface_collapse(s, qy, y0, o, "collapse_wedge", wh, -1, &step, d));
  {
    // The step glues side a to b and c to d: of the edges at y0 and y2, only those to y1, y3 and
    // the apex lie on glued faces. Meeting a wedge, the nodes of both hexes are let through (the
    // validator judges what else that step glues).
    NodeId allowed[3 + 16] = {y1, y3, w.apex};
    size_t nallowed = 3;
    const HexId ex[2] = {wh, prev};
    if (meet)
      for (int k = 0; k < 8; ++k) {
        allowed[nallowed++] = hx.n[k];
        allowed[nallowed++] = s.hex_nodes[prev].n[k];
      }
    for (int k = 0; k < (crossed ? 2 : 1); ++k) {
      bool joins = false;
      STC_TRY(merge_joins_edges(s, k ? y1 : y0, k ? y3 : y2, ex, meet ? 2 : 1, allowed,
                                nallowed, &joins, why, sizeof why, d));
      if (joins)
        return d.fail(Status::invalid_argument, "collapse_wedge at hex %u: %s", wh.idx() + 1,
                      why);
    }
  }
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  // Side faces sharing a blade edge are merged: A joins B and C joins D (Figure 11).
  glue(s, la, lb);
  glue(s, lc, ld);
  kill_hex(s, wh);
  s.node_xyz[y0] = merged_position(s, surf, y0, y2);
  merge_nodes(s, y0, y2);
  if (meet) {
    // The meeting wedge: its side faces, as linked now, glued pairwise like this one's.
    const HexId ph = other.hex;
    const Link pa = s.link[half_face(ph, other.sides[0])], pb = s.link[half_face(ph, other.sides[1])];
    const Link pc = s.link[half_face(ph, other.sides[2])], pd = s.link[half_face(ph, other.sides[3])];
    if (!can_glue(ph, pa, pb, why, sizeof why) || !can_glue(ph, pc, pd, why, sizeof why)) {
      Diag scratch;
      (void)snap.restore(s, scratch);
      return d.fail(Status::invalid_argument, "collapse_wedge at hex %u meeting wedge hex %u: %s",
                    wh.idx() + 1, ph.idx() + 1, why);
    }
    glue(s, pa, pb);
    glue(s, pc, pd);
    kill_hex(s, ph);
    if (crossed) {
      // A surface node keeps its id (and place): the surface quads around it stay input quads.
      const bool keep1 = surf[y1.idx()] || !surf[y3.idx()];
      const NodeId keep = keep1 ? y1 : y3, drop = keep1 ? y3 : y1;
      s.node_xyz[keep] = merged_position(s, surf, keep, drop);
      merge_nodes(s, keep, drop);
    }
    step.resolved = true;
    step.second = other;
  } else if (qy.valid()) {
    s.quad_link[qy] = HalfFaceId();
    remove_quad(s, qy);
    step.resolved = true;
  } else {
    const HalfFaceId g = ly.half_face();
    s.link[g] = Link::open();
    s.hex_flags[prev] |= kHexWedge;
    const Status st = describe_wedge(s, prev, local_face(g), step.next, d);
    if (st != Status::ok) {
      Diag scratch;
      (void)snap.restore(s, scratch);
      return st;
    }
  }
  return finish_wedge_step(s, snap, o, step, d);
}

namespace {

// The side pair (0: a, b; 1: c, d) of wedge w whose two faces lie on the side pair of wedge v
// (*vpair), or -1.
int shared_side_pair(const Stc& s, const Wedge& w, const Wedge& v, int* vpair) {
  for (int p = 0; p < 2; ++p) {
    const Link l1 = s.link[half_face(w.hex, w.sides[2 * p])];
    const Link l2 = s.link[half_face(w.hex, w.sides[2 * p + 1])];
    if (!l1.is_half_face() || !l2.is_half_face() || hex_of(l1.half_face()) != v.hex ||
        hex_of(l2.half_face()) != v.hex)
      continue;
    const uint32_t f1 = local_face(l1.half_face()), f2 = local_face(l2.half_face());
    for (int q = 0; q < 2; ++q)
      if ((f1 == v.sides[2 * q] && f2 == v.sides[2 * q + 1]) ||
          (f1 == v.sides[2 * q + 1] && f2 == v.sides[2 * q])) {
        *vpair = q;
        return p;
      }
  }
  return -1;
}

}  // namespace

Status collapse_wedge_pair(Stc& s, const Wedge& w1, const Wedge& w2, const WedgeOptions& o,
                           WedgeStep& step, Diag& d) {
  Wedge w[2];
  STC_TRY(describe_wedge(s, w1.hex, w1.z_face, w[0], d));
  STC_TRY(describe_wedge(s, w2.hex, w2.z_face, w[1], d));
  if (w[0].hex == w[1].hex)
    return d.fail(Status::invalid_argument, "collapse_wedge_pair: one wedge given twice (hex %u)",
                  w[0].hex.idx() + 1);
  int pair[2] = {-1, -1};
  pair[0] = shared_side_pair(s, w[0], w[1], &pair[1]);
  if (pair[0] < 0)
    return d.fail(Status::invalid_argument,
                  "collapse_wedge_pair: no side pair of the wedge at hex %u lies on a side pair of "
                  "the wedge at hex %u", w[0].hex.idx() + 1, w[1].hex.idx() + 1);
  // What each wedge's other side pair glues, and its base face.
  Link la[2], lb[2], ly[2];
  NodeId y0[2], y2[2];
  char why[200];
  for (int i = 0; i < 2; ++i) {
    const int p = 1 - pair[i];
    la[i] = s.link[half_face(w[i].hex, w[i].sides[2 * p])];
    lb[i] = s.link[half_face(w[i].hex, w[i].sides[2 * p + 1])];
    ly[i] = s.link[half_face(w[i].hex, w[i].base_face)];
    if (!can_glue(w[i].hex, la[i], lb[i], why, sizeof why))
      return d.fail(Status::invalid_argument, "collapse_wedge_pair at hex %u: %s",
                    w[i].hex.idx() + 1, why);
    const HexId other = w[1 - i].hex;
    const Link ls[3] = {la[i], lb[i], ly[i]};
    for (const Link& l : ls)
      if (l.is_half_face() && hex_of(l.half_face()) == other)
        return d.fail(Status::unsupported,
                      "collapse_wedge_pair: the wedges at hexes %u and %u are glued across a "
                      "third face: not handled", w[0].hex.idx() + 1, w[1].hex.idx() + 1);
    if (ly[i].is_open())
      return d.fail(Status::unsupported, "collapse_wedge_pair at hex %u: its base face is open",
                    w[i].hex.idx() + 1);
    if (ly[i].is_half_face() && (s.hex_flags[hex_of(ly[i].half_face())] & kHexWedge))
      return d.fail(Status::unsupported,
                    "collapse_wedge_pair at hex %u: the previous hex %u on its base chord is a "
                    "wedge: not handled", w[i].hex.idx() + 1, hex_of(ly[i].half_face()).idx() + 1);
    uint8_t zc[4], yc[4];
    wedge_corners(w[i], zc, yc);
    y0[i] = s.hex_nodes[w[i].hex].n[yc[0]];
    y2[i] = s.hex_nodes[w[i].hex].n[yc[2]];
  }
  if (ly[0].is_half_face() && ly[1].is_half_face() &&
      hex_of(ly[0].half_face()) == hex_of(ly[1].half_face()))
    return d.fail(Status::unsupported,
                  "collapse_wedge_pair: both base chords go on into hex %u: not handled",
                  hex_of(ly[0].half_face()).idx() + 1);
  Vec<uint8_t> surf(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  // The previous hexes may hold both nodes of either merge (both base diagonals on one face of
  // one of them): it is the next wedge, whose z face folds there; describe_wedge checks it.
  HexId prevs[2];
  for (int i = 0; i < 2; ++i)
    if (ly[i].is_half_face()) prevs[i] = hex_of(ly[i].half_face());
  for (int i = 0; i < 2; ++i) {
    const QuadId q = ly[i].is_quad() ? ly[i].quad() : QuadId();
    const QuadId q2 = ly[1 - i].is_quad() ? ly[1 - i].quad() : QuadId();
    if (y0[i] == y2[i]) continue;
    if (merge_conflict(s, y0[i], y2[i], w[0].hex, w[1].hex, q, why, sizeof why, prevs[0], prevs[1], q2))
      return d.fail(Status::invalid_argument, "collapse_wedge_pair at hex %u: %s", w[i].hex.idx() + 1, why);
    // The other base's diagonal on the surface, the same nodes: that quad collapses there.
    const bool same = (y0[i] == y0[1 - i] && y2[i] == y2[1 - i]) ||
                      (y0[i] == y2[1 - i] && y2[i] == y0[1 - i]);
    if (!q.valid() && !(same && q2.valid()) && surf[y0[i].idx()] && surf[y2[i].idx()])
      return d.fail(Status::invalid_argument,
                    "collapse_wedge_pair at hex %u: the base face joins surface nodes %u and %u "
                    "diagonally: merging them would pinch the surface",
                    w[i].hex.idx() + 1, y0[i].idx() + 1, y2[i].idx() + 1);
  }
  begin_step(step, WedgeOp::collapse_wedge);
  step.hex = w[0].hex;
  step.node_a = y0[0];
  step.node_b = y2[0];
  for (int i = 0; i < 2; ++i) {
    if (!ly[i].is_quad()) continue;
    // The first quad reached is the step's, with its loop case.
    STC_TRY(check_surface_collapse(s, ly[i].quad(), y0[i], o, "collapse_wedge_pair", w[i].hex, -1,
                                   step.quad.valid() ? nullptr : &step, d));
  }
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  // The shared pair vanishes with both hexes; each other pair is glued as a collapse glues it.
  for (int i = 0; i < 2; ++i) glue(s, la[i], lb[i]);
  kill_hex(s, w[0].hex);
  kill_hex(s, w[1].hex);
  NodeId keep[2];
  for (int i = 0; i < 2; ++i) {
    NodeId u = y0[i], v = y2[i];
    if (i == 1) {  // through the first merge
      if (u == y2[0]) u = keep[0];
      if (v == y2[0]) v = keep[0];
    }
    keep[i] = u;
    if (u == v) continue;
    s.node_xyz[u] = merged_position(s, surf, u, v);
    merge_nodes(s, u, v);
    surf[u.idx()] = surf[u.idx()] | surf[v.idx()];
  }
  // Surface bases: their quads go.
  QuadId qs[2];
  for (int i = 0; i < 2; ++i)
    if (ly[i].is_quad()) qs[i] = ly[i].quad();
  remove_quads(s, qs, 2);
  // Interior bases: the previous hex becomes the wedge (step.next, then step.second).
  Status st = Status::ok;
  int made = 0;
  for (int i = 0; i < 2 && st == Status::ok; ++i) {
    if (!ly[i].is_half_face()) continue;
    const HalfFaceId g = ly[i].half_face();
    const HexId prev = hex_of(g);
    s.link[g] = Link::open();
    s.hex_flags[prev] |= kHexWedge;
    st = describe_wedge(s, prev, local_face(g), made ? step.second : step.next, d);
    ++made;
  }
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  step.resolved = made == 0;
  return finish_wedge_step(s, snap, o, step, d);
}

namespace {

// The local face of live hex h that two merged nodes fold (corners 0 and 2, or 1 and 3, equal;
// the hex's other corners distinct), or -1; -2 when h is degenerate otherwise.
int folded_face(const Stc& s, HexId h) {
  const Hex8& hx = s.hex_nodes[h];
  int pairs = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) pairs += hx.n[i] == hx.n[j];
  if (pairs == 0) return -1;
  if (pairs > 1) return -2;
  for (int f = 0; f < 6; ++f) {
    const uint8_t* c = hex::kFaceCorners[f];
    if (hx.n[c[0]] == hx.n[c[2]] || hx.n[c[1]] == hx.n[c[3]]) return f;
  }
  return -2;
}

// Makes hex h a wedge whose open wedge face is its local face f: the first two new wedges of a
// step are step.next and step.second, *made counts them.
Status mark_new_wedge(Stc& s, HexId h, uint32_t f, int* made, WedgeStep& step, Diag& d) {
  s.hex_flags[h] |= kHexWedge;
  Wedge nw;
  STC_TRY(describe_wedge(s, h, f, nw, d));
  if (*made == 0) step.next = nw;
  else if (*made == 1) step.second = nw;
  ++*made;
  return Status::ok;
}

// Every live hex that is not a wedge and has a folded face: the face is opened (its quad removed,
// or the hex across made a wedge too) and the hex made a wedge. *made counts the new wedges
// (step.next and step.second are the first two).
Status fold_merged_faces(Stc& s, int* made, WedgeStep& step, Diag& d) {
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h) || (s.hex_flags[h] & kHexWedge)) continue;
    const int f = folded_face(s, h);
    if (f == -1) continue;
    if (f == -2)
      return d.fail(Status::invalid_argument, "collapse_wedge_knot: the merges make hex %u "
                    "degenerate beyond a folded face", h.idx() + 1);
    const HalfFaceId hf = half_face(h, uint32_t(f));
    const Link l = s.link[hf];
    if (l.is_open())
      return d.fail(Status::invalid_argument, "collapse_wedge_knot: hex %u folds an open face",
                    h.idx() + 1);
    HexId h2;
    if (l.is_quad()) {
      const QuadId q = l.quad();
      s.quad_link[q] = HalfFaceId();
      remove_quad(s, q);
    } else {
      h2 = hex_of(l.half_face());
      if (s.hex_flags[h2] & kHexWedge)
        return d.fail(Status::invalid_argument, "collapse_wedge_knot: hex %u folds a face of the "
                      "wedge hex %u", h.idx() + 1, h2.idx() + 1);
      s.link[l.half_face()] = Link::open();
    }
    s.link[hf] = Link::open();
    const HexId hs[2] = {h, h2};
    const uint32_t fs[2] = {uint32_t(f), l.is_half_face() ? local_face(l.half_face()) : 0u};
    for (int k = 0; k < 2; ++k)
      if (hs[k].valid()) STC_TRY(mark_new_wedge(s, hs[k], fs[k], made, step, d));
  }
  return Status::ok;
}

}  // namespace

Status collapse_wedge_knot(Stc& s, const Wedge* ws, size_t n, const WedgeOptions& o,
                           WedgeStep& step, Diag& d) {
  constexpr size_t kMax = 8;
  if (n < 2 || n > kMax)
    return d.fail(Status::invalid_argument, "collapse_wedge_knot: %zu wedges (2 to %zu)", n, kMax);
  Wedge w[kMax];
  for (size_t i = 0; i < n; ++i) {
    STC_TRY(describe_wedge(s, ws[i].hex, ws[i].z_face, w[i], d));
    for (size_t j = 0; j < i; ++j)
      if (w[j].hex == w[i].hex)
        return d.fail(Status::invalid_argument, "collapse_wedge_knot: hex %u given twice",
                      w[i].hex.idx() + 1);
  }
  auto in_knot = [&](Link l) {
    if (!l.is_half_face()) return -1;
    for (size_t i = 0; i < n; ++i)
      if (hex_of(l.half_face()) == w[i].hex) return int(i);
    return -1;
  };
  // Side faces: each is paired with its partner in the wedge (a-b, c-d) and linked across. The
  // paths that alternate the two from a face outside the knot end at another outside face: those
  // two are glued (what collapsing the wedges one after another would glue); closed paths go.
  HalfFaceId side[kMax * 4];
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) side[4 * i + k] = half_face(w[i].hex, w[i].sides[k]);
  const size_t ns = 4 * n;
  auto side_index = [&](HalfFaceId hf) -> int {
    for (size_t k = 0; k < ns; ++k)
      if (side[k] == hf) return int(k);
    return -1;
  };
  // The knot wedge whose base face is hf, or -1.
  auto base_of = [&](HalfFaceId hf) -> int {
    for (size_t i = 0; i < n; ++i)
      if (hf == half_face(w[i].hex, w[i].base_face)) return int(i);
    return -1;
  };
  Link ends[kMax * 4][2];
  size_t nglue = 0;
  // A path may end on the base face of a knot wedge (that base chord runs into the knot through
  // a side): the base collapses, so the faces along the path collapse with it, and the outside
  // face at the path's other end becomes the z face of a new wedge, as a previous hex does.
  Link folds[kMax * 4];
  size_t nfold = 0;
  bool consumed[kMax] = {};  // bases lying on a side, reached by a path
  bool done[kMax * 4] = {};
  char why[200];
  // Walks from side k: partner, across, partner, ... until a link outside the knot (*end) or a
  // base of the knot (*base). 0: done; -2: a path met twice; else 1 + the side on a z face.
  auto walk = [&](size_t k, Link* end, int* base) -> int {
    size_t cur = k;
    done[cur] = true;
    *base = -1;
    for (size_t guard = 0; guard <= ns; ++guard) {
      const size_t partner = cur ^ 1u;  // a(0)-b(1), c(2)-d(3)
      done[partner] = true;
      const Link l = s.link[side[partner]];
      if (in_knot(l) < 0) {
        *end = l;
        return 0;
      }
      const int next = side_index(l.half_face());
      if (next < 0) {
        *base = o.fold_knot_faces ? base_of(l.half_face()) : -1;
        if (*base < 0) return int(partner) + 1;
        if (consumed[*base]) return -2;
        consumed[*base] = true;
        return 0;
      }
      if (done[size_t(next)]) return -2;
      cur = size_t(next);
      done[cur] = true;
    }
    return -2;
  };
  for (size_t k = 0; k < ns; ++k) {
    if (done[k]) continue;
    const Link out = s.link[side[k]];
    if (in_knot(out) >= 0) continue;  // starts only from outside links
    Link end = Link::open();
    int base = -1;
    const int r = walk(k, &end, &base);
    if (r != 0)
      return d.fail(Status::unsupported,
                    "collapse_wedge_knot: a side of the wedge at hex %u lies on a non-side face "
                    "of the knot (a base or z face), or its paths meet: not handled",
                    w[(r > 0 ? size_t(r - 1) : k) / 4].hex.idx() + 1);
    if (base >= 0) {
      if (!out.is_half_face())
        return d.fail(Status::unsupported,
                      "collapse_wedge_knot: the base of the wedge at hex %u folds a %s face: not "
                      "handled", w[base].hex.idx() + 1, out.is_quad() ? "surface" : "open");
      folds[nfold++] = out;
      continue;
    }
    if (!can_glue(HexId(), out, end, why, sizeof why))
      return d.fail(Status::invalid_argument, "collapse_wedge_knot: %s", why);
    ends[nglue][0] = out;
    ends[nglue][1] = end;
    ++nglue;
  }
  // The sides left: closed paths inside the knot, or paths from a base on a side to another.
  for (size_t k = 0; k < ns; ++k) {
    if (done[k]) continue;
    const Link l = s.link[side[k]];
    const int b = l.is_half_face() && o.fold_knot_faces ? base_of(l.half_face()) : -1;
    if (b < 0) continue;
    if (consumed[b])
      return d.fail(Status::unsupported, "collapse_wedge_knot: paths meet at the base of the "
                    "wedge at hex %u: not handled", w[b].hex.idx() + 1);
    consumed[b] = true;
    Link end = Link::open();
    int base = -1;
    if (walk(k, &end, &base) != 0 || base < 0)
      return d.fail(Status::unsupported, "collapse_wedge_knot: a path from the base of the wedge "
                    "at hex %u does not end at a base: not handled", w[b].hex.idx() + 1);
  }
  // Bases: outside (a surface quad, or the previous hex, which becomes a wedge), the base of
  // another wedge of the knot (the two meet and both faces go), or a side on a path.
  Link ly[kMax];
  NodeId y0[kMax], y2[kMax];
  for (size_t i = 0; i < n; ++i) {
    ly[i] = s.link[half_face(w[i].hex, w[i].base_face)];
    const int j = in_knot(ly[i]);
    if (ly[i].is_open() ||
        (j >= 0 && local_face(ly[i].half_face()) != w[size_t(j)].base_face && !consumed[i]))
      return d.fail(Status::unsupported,
                    "collapse_wedge_knot: the base face of the wedge at hex %u is open or lies on "
                    "a side of the knot off its paths: not handled", w[i].hex.idx() + 1);
    if (j < 0 && ly[i].is_half_face() && (s.hex_flags[hex_of(ly[i].half_face())] & kHexWedge))
      return d.fail(Status::unsupported,
                    "collapse_wedge_knot: the base chord of the wedge at hex %u goes on into a "
                    "wedge outside the knot: not handled", w[i].hex.idx() + 1);
    uint8_t zc[4], yc[4];
    wedge_corners(w[i], zc, yc);
    y0[i] = s.hex_nodes[w[i].hex].n[yc[0]];
    y2[i] = s.hex_nodes[w[i].hex].n[yc[2]];
  }
  for (size_t k = 0; k < nfold; ++k)
    if (s.hex_flags[hex_of(folds[k].half_face())] & kHexWedge)
      return d.fail(Status::unsupported,
                    "collapse_wedge_knot: a base folds a face of the wedge hex %u outside the "
                    "knot: not handled", hex_of(folds[k].half_face()).idx() + 1);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < i; ++j)
      if (ly[i].is_half_face() && ly[j].is_half_face() && in_knot(ly[i]) < 0 &&
          in_knot(ly[j]) < 0 && hex_of(ly[i].half_face()) == hex_of(ly[j].half_face()))
        return d.fail(Status::unsupported,
                      "collapse_wedge_knot: two base chords go on into hex %u: not handled",
                      hex_of(ly[i].half_face()).idx() + 1);
  begin_step(step, WedgeOp::collapse_wedge);
  step.hex = w[0].hex;
  step.node_a = y0[0];
  step.node_b = y2[0];
  Vec<uint8_t> surf(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  for (size_t i = 0; i < n; ++i)
    if (ly[i].is_quad()) {
      STC_TRY(check_surface_collapse(s, ly[i].quad(), y0[i], o, "collapse_wedge_knot", w[i].hex,
                                     -1, step.quad.valid() ? nullptr : &step, d));
    }
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  for (size_t g = 0; g < nglue; ++g) glue(s, ends[g][0], ends[g][1]);
  for (size_t i = 0; i < n; ++i) kill_hex(s, w[i].hex);
  // The base diagonals merged, each through the merges before it.
  NodeId from[kMax], to[kMax];
  for (size_t i = 0; i < n; ++i) {
    NodeId u = y0[i], v = y2[i];
    for (size_t j = 0; j < i; ++j) {
      if (u == from[j]) u = to[j];
      if (v == from[j]) v = to[j];
    }
    if (!surf[u.idx()] && surf[v.idx()]) {
      const NodeId t = u;
      u = v;
      v = t;
    }
    from[i] = v;
    to[i] = u;
    if (u == v) continue;
    s.node_xyz[u] = merged_position(s, surf, u, v);
    merge_nodes(s, u, v);
    for (size_t j = 0; j < i; ++j)
      if (to[j] == v) to[j] = u;
  }
  // Surface bases lose their quads; interior ones open the next wedge.
  QuadId qs[kMax];
  size_t nq = 0;
  for (size_t i = 0; i < n; ++i)
    if (ly[i].is_quad()) qs[nq++] = ly[i].quad();
  remove_quads(s, qs, nq);
  Status st = Status::ok;
  int made = 0;
  for (size_t i = 0; i < n && st == Status::ok; ++i) {
    if (!ly[i].is_half_face() || in_knot(ly[i]) >= 0) continue;
    const HalfFaceId g = ly[i].half_face();
    const HexId prev = hex_of(g);
    s.link[g] = Link::open();
    st = mark_new_wedge(s, prev, local_face(g), &made, step, d);
  }
  for (size_t k = 0; k < nfold && st == Status::ok; ++k) {
    const HalfFaceId g = folds[k].half_face();
    const HexId h = hex_of(g);
    s.link[g] = Link::open();
    if (s.hex_flags[h] & kHexWedge) {
      st = d.fail(Status::unsupported, "collapse_wedge_knot: hex %u would get two wedge faces: "
                  "not handled", h.idx() + 1);
      break;
    }
    st = mark_new_wedge(s, h, local_face(g), &made, step, d);
  }
  // The merges may fold a face of a hex outside the knot (two of its nodes, diagonal on that
  // face, merged): that face collapses as collapse_face collapses one, and the hex (and the hex
  // across, or the surface quad) becomes a wedge.
  if (st == Status::ok && o.fold_knot_faces) st = fold_merged_faces(s, &made, step, d);
  // Without folds, a hex whose corners the merges join is refused here, naming it, rather than
  // by the validator ('hex-corners-distinct') after the step (a wedge keeps its one apex pair).
  for (HexId h : s.hex_nodes.ids()) {
    if (st != Status::ok || o.fold_knot_faces) break;
    if (!alive(s, h)) continue;
    const Hex8& hx = s.hex_nodes[h];
    int pairs = 0, ci = 0, cj = 0;
    for (int i = 0; i < 8; ++i)
      for (int j = i + 1; j < 8; ++j)
        if (hx.n[i] == hx.n[j]) {
          if (pairs++ == int((s.hex_flags[h] & kHexWedge) != 0)) {
            ci = i;
            cj = j;
          }
        }
    if (pairs > int((s.hex_flags[h] & kHexWedge) != 0))
      st = d.fail(Status::invalid_argument,
                  "collapse_wedge_knot: the merges of the base diagonals join corners %d and %d "
                  "of hex %u (node %u): a face of it would fold (fold_knot_faces is off)",
                  ci + 1, cj + 1, h.idx() + 1, hx.n[ci].idx() + 1);
  }
  // Merges that fold a whole star of faces around one node move no wedge on: the collapse of
  // a knot must not leave more wedges than it removes.
  if (st == Status::ok && size_t(made) > n)
    st = d.fail(Status::invalid_argument, "collapse_wedge_knot: the %zu wedges would leave %d "
                "(faces folded by the merges)", n, made);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  step.resolved = made == 0;
  return finish_wedge_step(s, snap, o, step, d);
}

Status collapse_to_surface(Stc& s, const Wedge& w, const WedgeOptions& o, ResolveReport& r,
                           Diag& d) {
  r = ResolveReport{};
  r.last = w;
  const uint32_t max_steps = o.max_steps ? o.max_steps : count_live_hexes(s) + 16;
  for (uint32_t i = 0; i < max_steps; ++i) {
    WedgeStep step;
    step.index = i;
    const Status st = collapse_wedge(s, r.last, o, step, d);
    if (st != Status::ok) return st;
    ++r.steps;
    --r.hexes_delta;
    if (step.degree2 > r.degree2_max) r.degree2_max = step.degree2;
    r.degree2_final = step.degree2;
    if (step.resolved) {
      r.last_case = step.loop_case;
      r.resolved = true;
      return Status::ok;
    }
    r.last = step.next;
  }
  return d.fail(Status::limit_exceeded, "collapse_to_surface: no surface after %u steps", max_steps);
}

}  // namespace stc
