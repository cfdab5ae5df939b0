// gmsh cube_coarse's knot of four wedges (hexes 214-217, issue 5): how they are glued, the ball of
// six faces with three valence-2 nodes they fill, why every move is refused, and that pillows, short
// move sequences, the knot search and surface moves at its doublets (then resolution) find no way out.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "stc/check/check.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

// Release only: each case weaves the cube (the ASan Debug suite is about 50x slower).
#ifdef NDEBUG
namespace {

std::string side_of(const Stc& s, const Vec<Wedge>& ws, uint32_t k, int side) {
  const Wedge& w = ws[k];
  return wedge_role(s, ws, s.link[half_face(w.hex, side < 4 ? w.sides[side] : w.base_face)]);
}

// A face where the knot meets a hex that is no wedge: that hex and the corners (1-based).
struct BallFace {
  uint32_t hex = 0;
  uint32_t n[4] = {};
};

std::vector<BallFace> ball_faces(const Stc& s, const Vec<Wedge>& ws) {
  std::vector<BallFace> out;
  for (const Wedge& w : ws)
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(w.hex, f)];
      if (!l.is_half_face() || (s.hex_flags[hex_of(l.half_face())] & kHexWedge)) continue;
      BallFace b;
      b.hex = hex_of(l.half_face()).idx() + 1;
      for (int k = 0; k < 4; ++k) b.n[k] = s.hex_nodes[w.hex].n[hex::kFaceCorners[f][k]].idx() + 1;
      out.push_back(b);
    }
  return out;
}

uint32_t on_faces(const std::vector<BallFace>& fs, uint32_t v) {
  uint32_t c = 0;
  for (const BallFace& f : fs) c += std::count(f.n, f.n + 4, v) > 0;
  return c;
}

int shared_edges(const BallFace& a, const BallFace& b) {
  int n = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      n += (a.n[i] == b.n[j] && a.n[(i + 1) & 3] == b.n[(j + 3) & 3]);
  return n;
}
}  // namespace

TEST_CASE_FIXTURE(CubeKnot, "cube knot: four wedges glued side to side and base to side, and the faces outside") {
  if (!ready) return;
  // Apexes: 214 and 217 share node 194.
  CHECK(ws[0].apex.idx() + 1 == 194);
  CHECK(ws[1].apex.idx() + 1 == 139);
  CHECK(ws[2].apex.idx() + 1 == 189);
  CHECK(ws[3].apex.idx() + 1 == 194);
  // Sides a, b, c, d and the base of each (index 4).
  const char* roles[4][5] = {
      {"hex 204", "hex 217 side a", "hex 215 side a", "hex 216 base", "hex 212"},
      {"hex 214 side c", "hex 216 side b", "hex 217 side b", "hex 202", "hex 213"},
      {"hex 213", "hex 215 side b", "hex 217 side c", "hex 217 side d", "hex 214 side d"},
      {"hex 214 side b", "hex 215 side c", "hex 216 side c", "hex 216 side d", "hex 211"},
  };
  for (uint32_t k = 0; k < 4; ++k)
    for (int f = 0; f < 5; ++f) {
      CAPTURE(k);
      CAPTURE(f);
      CHECK(side_of(s, ws, k, f) == roles[k][f]);
    }
}

TEST_CASE_FIXTURE(CubeKnot, "cube knot: the ball meets the mesh through six faces with three valence-2 nodes") {
  if (!ready) return;
  const std::vector<BallFace> fs = ball_faces(s, ws);
  REQUIRE(fs.size() == 6);
  std::vector<uint32_t> hexes;
  for (const BallFace& f : fs) hexes.push_back(f.hex);
  CHECK(hexes == std::vector<uint32_t>{212, 204, 202, 213, 213, 211});
  // Eight nodes: 2, 139 and 194 on two faces each (doublets), 201 and 192 on three, 3, 144 and
  // 189 on four; every face pair at a doublet shares both its edges there.
  const std::pair<uint32_t, uint32_t> val[8] = {{2, 2},   {139, 2}, {194, 2}, {201, 3},
                                                {192, 3}, {3, 4},   {144, 4}, {189, 4}};
  uint32_t corners = 0;
  for (const auto& p : val) {
    CAPTURE(p.first);
    CHECK(on_faces(fs, p.first) == p.second);
    corners += p.second;
  }
  CHECK(corners == 24);  // no other node
  // The doublet pairs: node 2 on 212's and 213's faces, 194 on 204's and 213's, 139 on 202's and
  // 211's. So 213 holds two ball faces (sharing edge 189-144), and both diagonals 144-201 (of
  // 212's face) and 189-194 (of 213's other face) lie on faces of 213.
  const uint32_t pairs[3][3] = {{2, 0, 4}, {194, 1, 3}, {139, 2, 5}};
  for (const auto& p : pairs) {
    CAPTURE(p[0]);
    CHECK(std::count(fs[p[1]].n, fs[p[1]].n + 4, p[0]) == 1);
    CHECK(std::count(fs[p[2]].n, fs[p[2]].n + 4, p[0]) == 1);
    CHECK(shared_edges(fs[p[1]], fs[p[2]]) == 2);
  }
  CHECK(shared_edges(fs[3], fs[4]) == 1);
  // Each doublet pair, its two shared edges dropped, bounds a 4-cycle: (3 144 189 201),
  // (3 144 189 192), (3 189 192 201). So the ball is three quads on five nodes (3 and 189 on
  // all three), an odd count: with every doublet smoothed away (each pair merged into one quad)
  // it would still bound no hex mesh (six faces a hex, two hexes on an inner face: 6h = 2i + b,
  // so the boundary count b is even).
  const std::vector<uint32_t> cycles[3] = {{3, 144, 189, 201}, {3, 144, 189, 192}, {3, 189, 192, 201}};
  for (int k = 0; k < 3; ++k) {
    std::vector<uint32_t> u;
    for (uint32_t x : fs[pairs[k][1]].n) u.push_back(x);
    for (uint32_t x : fs[pairs[k][2]].n) u.push_back(x);
    std::sort(u.begin(), u.end());
    u.erase(std::unique(u.begin(), u.end()), u.end());
    u.erase(std::remove(u.begin(), u.end(), pairs[k][0]), u.end());
    CHECK(u == cycles[k]);
  }
  // Doublets 2 and 139 are surface nodes (2 a corner of the cube), 194 an interior one. Any
  // fill of the ball keeps the six faces (they are the outside hexes'), so a doublet's node
  // keeps two faces on one node pair in its link: no valid mesh. Only moves that change the
  // outside faces can help, as on sphere_coarse (test_wedge_sphere_doublets.cpp).
  Vec<uint8_t> surf;
  REQUIRE_OK(surface_node_mask(s, surf, d));
  CHECK(surf[1] == 1);
  CHECK(surf[138] == 1);
  CHECK(surf[193] == 0);
}

TEST_CASE_FIXTURE(CubeKnot, "cube knot: every single move of every wedge is refused, for a reason the ball explains") {
  if (!ready) return;
  // Collapses: 214's merge 144-201 and 215's merge 194-189 are diagonals of faces of 213 and 216
  // (the doublet pairs); 216 and 217 are glued across both faces of a side pair.
  const char* why[4] = {"hex 213 also holds nodes 144 and 201", "hex 216 also holds nodes 194 and 189",
                        "hex 217 would be glued to itself", "hex 216 would be glued to itself"};
  WedgeOptions chain = o;
  chain.through_max = 8;
  chain.through_fold_faces = true;
  chain.allow_surface_doublets = true;
  for (uint32_t k = 0; k < 4; ++k) {
    CAPTURE(k);
    WedgeStep st;
    const WedgeOptions* modes[2] = {&o, &chain};
    for (const WedgeOptions* wo : modes) {
      CHECK(collapse_wedge(s, ws[k], *wo, st, d) == Status::invalid_argument);
      CHECK_MESSAGE(std::string(d.message()).find(why[k]) != std::string::npos, d.message());
    }
    // No drive: every blade edge's 2-cell holds only wedge faces or no pair sharing an edge
    // at the apex; no blade lies on the surface.
    DriveCandidates c;
    REQUIRE_OK(drive_candidates(s, ws[k], c, d));
    CHECK(c.count == 0);
    CHECK_FALSE(c.can_open);
  }
  // Pairs: only 216-217 share a side pair, and 216's base chord goes on into the wedge 214.
  int refused_pairs = 0;
  for (uint32_t i = 0; i < 4; ++i)
    for (uint32_t j = i + 1; j < 4; ++j) {
      WedgeStep st;
      const Status r = collapse_wedge_pair(s, ws[i], ws[j], o, st, d);
      CHECK(r == (i == 2 && j == 3 ? Status::unsupported : Status::invalid_argument));
      refused_pairs += r != Status::ok;
    }
  CHECK(refused_pairs == 6);
  // Every part of the knot (2, 3 or 4 wedges), with and without face folds, is refused; the
  // whole knot with folds because 213 would get two folded faces (a second wedge face).
  int refused = 0;
  for (int folds = 0; folds < 2; ++folds)
    for (uint32_t mask = 3; mask < 16; ++mask) {
      if (mask == 4 || mask == 8) continue;
      Wedge part[4];
      size_t n = 0;
      for (uint32_t k = 0; k < 4; ++k)
        if (mask >> k & 1) part[n++] = ws[k];
      WedgeOptions ko = o;
      ko.fold_knot_faces = folds != 0;
      WedgeStep st;
      const Status r = collapse_wedge_knot(s, part, n, ko, st, d);
      CHECK(r != Status::ok);
      refused += r != Status::ok;
      if (folds && mask == 15)
        CHECK_MESSAGE(std::string(d.message()).find("hex 213 has 6 distinct nodes") != std::string::npos,
                      d.message());
    }
  CHECK(refused == 22);
  CHECK(snap.same_as(s));
  CHECK(v.steps == 0);
}

TEST_CASE_FIXTURE(CubeKnot, "cube knot: a pillow of any hex at the ball leaves the knot collapse refused, or the knot comes back") {
  if (!ready) return;
  // The five hexes outside the ball's faces and the four wedges.
  const uint32_t pool[9] = {202, 204, 211, 212, 213, 214, 215, 216, 217};
  int refused = 0, back = 0;
  for (uint32_t h : pool) {
    CAPTURE(h);
    WedgeStep st;
    REQUIRE_OK(pillow_hex(s, HexId(h - 1), o, st, d));
    CHECK(count_wedge_hexes(s) == 4);
    Vec<Wedge> now;
    REQUIRE_OK(find_wedges(s, now, d));
    const Status r = collapse_wedge_knot(s, now.data(), now.size(), o, st, d);
    if (r != Status::ok) {
      // 213 (the one hex on two ball faces) or a hex of it pillowed: the merges fold 11 or 13
      // faces; else 213 still gets two folded faces.
      CHECK(r == Status::invalid_argument);
      ++refused;
    } else {
      // Only with 214 in its own pillow: four wedges again, and no resolution.
      CHECK(h == 214);
      CHECK(count_wedge_hexes(s) == 4);
      ResolveOptions ro;
      ro.search_trials = 300;
      ResolutionReport rr;
      CHECK(resolve_wedges(s, ro, rr, d) == Status::wedge_stuck);
      ++back;
    }
    REQUIRE_OK(snap.restore(s, d));
  }
  CHECK(refused == 8);
  CHECK(back == 1);
  CHECK(v.errors.empty());
}

namespace {

// Every sequence of up to `depth` moves: the knot collapse, a collapse, drive or opening of a
// wedge, and (at most `pillows` on a path) a pillow of a wedge or of a hex across a wedge face,
// of the whole knot, or of a part of it. Counts the moves applied and the wedge-free states.
struct MoveTree {
  Stc& s;
  WedgeOptions o;
  int applied = 0, wedge_free = 0;
  explicit MoveTree(Stc& st) : s(st) {}

  void run(int depth, int pillows) {
    Diag d;
    if (count_wedge_hexes(s) == 0) {
      ++wedge_free;
      return;
    }
    if (depth == 0) return;
    Vec<Wedge> ws;
    REQUIRE_OK(find_wedges(s, ws, d));
    StcSnapshot here;
    REQUIRE_OK(here.save(s, d));
    const auto step = [&](Status r, int used) {
      if (r != Status::ok) return;
      ++applied;
      run(depth - 1, pillows - used);
      REQUIRE_OK(here.restore(s, d));
    };
    WedgeStep st;
    step(collapse_wedge_knot(s, ws.data(), ws.size(), o, st, d), 0);
    for (const Wedge& w : ws) {
      step(collapse_wedge(s, w, o, st, d), 0);
      DriveCandidates c;
      REQUIRE_OK(drive_candidates(s, w, c, d));
      if (c.can_open) step(open_face(s, w, o, st, d), 0);
      for (uint32_t k = 0; k < c.count; ++k) step(drive_wedge(s, w, c.c[k], o, st, d), 0);
    }
    if (pillows == 0) return;
    std::vector<HexId> hs;
    for (const Wedge& w : ws) {
      hs.push_back(w.hex);
      for (uint32_t f = 0; f < 6; ++f) {
        const Link l = s.link[half_face(w.hex, f)];
        if (l.is_half_face()) hs.push_back(hex_of(l.half_face()));
      }
    }
    std::sort(hs.begin(), hs.end());
    hs.erase(std::unique(hs.begin(), hs.end()), hs.end());
    for (HexId h : hs) step(pillow_hex(s, h, o, st, d), 1);
    for (uint32_t mask = 3; ws.size() <= 6 && mask < (1u << ws.size()); ++mask) {
      std::vector<HexId> set;
      for (size_t k = 0; k < ws.size(); ++k)
        if (mask >> k & 1) set.push_back(ws[k].hex);
      if (set.size() >= 2) step(pillow_hexes(s, set.data(), set.size(), o, st, d), 1);
    }
  }
};

}  // namespace

TEST_CASE_FIXTURE(CubeKnot, "cube knot: no sequence of four moves with up to two pillows leaves no wedge") {
  if (!ready) return;
  MoveTree t(s);
  t.o = o;
  t.run(4, 2);
  // Measured: 1,400-1,900 moves applied; with chains (through_max 8, through_fold_faces,
  // surface doublets), depth 5 and three pillows, 46,000 to 161,000, none wedge-free either.
  CHECK(t.applied > 1000);
  CHECK(t.wedge_free == 0);
  CHECK(v.errors.empty());
  CHECK(snap.same_as(s));
}

TEST_CASE_FIXTURE(CubeKnot, "cube knot: the pipeline's knot search stops at its budget, and ten times more finds nothing") {
  if (!ready) return;
  // Default options: the search's budget is search_work / hexes = 200000 / 217 = 921 trials,
  // all used (`stc weave` reports the same 921).
  {
    ResolveOptions ro;
    ResolutionReport r;
    CHECK(resolve_wedges(s, ro, r, d) == Status::wedge_stuck);
    CHECK(r.searched);
    CHECK(r.search_trials == 921);
    CHECK_MESSAGE(std::string(d.message()).find("hex 213 also holds nodes 144 and 201") != std::string::npos,
                  d.message());
  }
  // Without the size bound, 10,000 trials: all used, no path (measured: 20,000 and 200,000 the
  // same, 5 s and 57 s).
  {
    ResolveOptions ro;
    ro.search_work = 0;
    ro.search_trials = 10000;
    ResolutionReport r;
    CHECK(resolve_wedges(s, ro, r, d) == Status::wedge_stuck);
    CHECK(r.search_trials == 10000);
  }
  CHECK(snap.same_as(s));
}

namespace {

// The faces of the hexes in R that face outside R (a wedge's open z face is inside it).
std::vector<BallFace> region_faces(const Stc& s, const std::vector<HexId>& R) {
  std::vector<BallFace> out;
  for (HexId h : R)
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(h, f)];
      if (l.is_open()) continue;
      if (l.is_half_face() && std::find(R.begin(), R.end(), hex_of(l.half_face())) != R.end()) continue;
      BallFace b;
      b.hex = l.is_half_face() ? hex_of(l.half_face()).idx() + 1 : 0;
      for (int k = 0; k < 4; ++k) b.n[k] = s.hex_nodes[h].n[hex::kFaceCorners[f][k]].idx() + 1;
      out.push_back(b);
    }
  return out;
}

// Whether the faces are a closed quad surface a hex mesh can have as its boundary: each
// directed edge once and its reverse once, no node on fewer than three faces, no two faces
// sharing two edges, four distinct corners each.
bool valid_boundary(const std::vector<BallFace>& fs) {
  std::vector<std::pair<uint32_t, uint32_t>> e;
  for (const BallFace& f : fs)
    for (int k = 0; k < 4; ++k) {
      if (std::count(f.n, f.n + 4, f.n[k]) != 1 || on_faces(fs, f.n[k]) < 3) return false;
      e.push_back({f.n[k], f.n[(k + 1) & 3]});
    }
  std::sort(e.begin(), e.end());
  if (std::adjacent_find(e.begin(), e.end()) != e.end()) return false;
  for (const auto& p : e)
    if (!std::binary_search(e.begin(), e.end(), std::make_pair(p.second, p.first))) return false;
  for (size_t i = 0; i < fs.size(); ++i)
    for (size_t j = i + 1; j < fs.size(); ++j)
      if (shared_edges(fs[i], fs[j]) >= 2) return false;
  return true;
}

}  // namespace

TEST_CASE_FIXTURE(CubeKnot, "cube knot: the smallest region around the knot with a valid boundary takes hexes 202 and 213") {
  if (!ready) return;
  // The hexes across the knot's faces and across theirs (14), regions of the knot and up to
  // two of them: only knot + 202 + 213 is bounded validly (the doublets 2 and 194 go inside with
  // 213, 139 with 202).
  std::vector<HexId> knot, ring;
  for (const Wedge& w : ws) knot.push_back(w.hex);
  for (int r = 0; r < 2; ++r) {
    std::vector<HexId> cur = knot;
    cur.insert(cur.end(), ring.begin(), ring.end());
    for (HexId h : cur)
      for (uint32_t f = 0; f < 6; ++f) {
        const Link l = s.link[half_face(h, f)];
        if (!l.is_half_face()) continue;
        const HexId x = hex_of(l.half_face());
        if (std::find(cur.begin(), cur.end(), x) == cur.end() && std::find(ring.begin(), ring.end(), x) == ring.end())
          ring.push_back(x);
      }
  }
  REQUIRE(ring.size() == 14);
  std::vector<std::vector<uint32_t>> valid;
  for (size_t a = 0; a <= ring.size(); ++a)
    for (size_t b = a + 1; b <= ring.size(); ++b) {
      std::vector<HexId> R = knot;
      if (a < ring.size()) R.push_back(ring[a]);
      if (b < ring.size()) R.push_back(ring[b]);
      if (!valid_boundary(region_faces(s, R))) continue;
      std::vector<uint32_t> extra;
      for (size_t i = 4; i < R.size(); ++i) extra.push_back(R[i].idx() + 1);
      std::sort(extra.begin(), extra.end());
      valid.push_back(extra);
    }
  REQUIRE(valid.size() == 1);
  CHECK(valid[0] == std::vector<uint32_t>{202, 213});
  // Its boundary: 12 faces, none on the surface, 14 nodes, ten on three faces, two (201, 189)
  // on four, two (3, 192) on five. Not a rhombic dodecahedron (eight on three, six on four),
  // so no four hexes around one new node fill it; a weave of it on its own (embedded on a
  // sphere, from each of its faces as the outer one) formed wedges every time (see the report
  // of branch hB).
  std::vector<HexId> R = knot;
  R.push_back(HexId(201));
  R.push_back(HexId(212));
  const std::vector<BallFace> fs = region_faces(s, R);
  CHECK(fs.size() == 12);
  std::vector<uint32_t> nodes;
  for (const BallFace& f : fs) {
    CHECK(f.hex != 0);
    nodes.insert(nodes.end(), f.n, f.n + 4);
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  CHECK(nodes.size() == 14);
  int by[6] = {};
  for (uint32_t v : nodes) ++by[std::min(on_faces(fs, v), 5u)];
  CHECK(by[3] == 10);
  CHECK(by[4] == 2);
  CHECK(by[5] == 2);
  CHECK(on_faces(fs, 3) == 5);
  CHECK(on_faces(fs, 192) == 5);
  CHECK(on_faces(fs, 201) == 4);
  CHECK(on_faces(fs, 189) == 4);
}
namespace {

// The knot's hexes and those within two hexes of it, knot first: the hexes sharing a node
// with the knot (it meets the surface only at nodes 2 and 139, so no hex two faces away has a
// surface face), then those across their faces. (Two rings by nodes hold 207 of the 217.)
std::vector<HexId> near_knot(const Stc& s, const Vec<Wedge>& ws) {
  std::vector<HexId> out;
  for (const Wedge& w : ws) out.push_back(w.hex);
  std::vector<NodeId> ns;
  for (HexId h : out) ns.insert(ns.end(), s.hex_nodes[h].n, s.hex_nodes[h].n + 8);
  std::sort(ns.begin(), ns.end());
  for (uint32_t i = 0; i < s.hex_nodes.size(); ++i) {
    const HexId h(i);
    if (!(s.hex_flags[h] & kHexAlive) || std::find(out.begin(), out.end(), h) != out.end()) continue;
    const NodeId* c = s.hex_nodes[h].n;
    if (std::any_of(c, c + 8, [&](NodeId x) { return std::binary_search(ns.begin(), ns.end(), x); }))
      out.push_back(h);
  }
  const std::vector<HexId> ring = out;
  for (HexId h : ring)
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(h, f)];
      if (l.is_half_face() && std::find(out.begin(), out.end(), hex_of(l.half_face())) == out.end())
        out.push_back(hex_of(l.half_face()));
    }
  return out;
}

// A message with its numbers dropped (ids differ from move to move, the reason does not).
std::string reason_of(const char* m) {
  std::string r;
  for (const char* c = m; *c; ++c)
    if (!(*c >= '0' && *c <= '9')) r += *c;
  return r;
}

// Surface moves from the woven cube and what the resolution makes of each.
struct SurfaceMoves {
  Stc& s;
  StcSnapshot& snap;
  WedgeOptions o;
  int tried = 0, valid = 0, resolved = 0;
  std::vector<std::string> resolved_by;
  std::vector<std::pair<std::string, int>> refused, stuck;  // reasons, counted
  SurfaceMoves(Stc& st, StcSnapshot& sn) : s(st), snap(sn) {}

  static void count(std::vector<std::pair<std::string, int>>& v, const std::string& why) {
    for (auto& p : v)
      if (p.first == why) {
        ++p.second;
        return;
      }
    v.push_back({why, 1});
  }

  // After a move (status r): refused, or its state resolved by resolve_wedges (knot search
  // included) and checked; then back to the woven state.
  void after(Status r, const std::string& name) {
    Diag d;
    ++tried;
    if (r != Status::ok) {
      count(refused, reason_of(d_.message()));
      return;
    }
    ++valid;
    ResolveOptions ro;
    ResolutionReport rr;
    const Status rs = resolve_wedges(s, ro, rr, d);
    if (rs == Status::ok) {
      ++resolved;
      resolved_by.push_back(name);
      check_resolved(s);
    } else {
      count(stuck, std::string(status_name(rs)) + ": " + d.message());
    }
    REQUIRE_OK(snap.restore(s, d));
  }
  Diag d_;
};

}  // namespace

TEST_CASE_FIXTURE(CubeKnot, "cube knot: surface collapses and openings within two hexes of the knot, then the resolution") {
  if (!ready) return;
  SurfaceMoves m(s, snap);
  m.o = o;
  const std::vector<HexId> near = near_knot(s, ws);
  // The surface faces of those hexes, and their nodes.
  std::vector<HalfFaceId> faces;
  std::vector<NodeId> nodes;
  // The test takes those of hexes on the knot's surface nodes 2 and 139 (the doublets the
  // parity argument names). Measured over all 83 surface faces of the 167 hexes near the knot
  // (their 113 nodes): 2611 moves tried, 1065 valid, none resolved, every one stuck as below
  // (4 min in Release).
  const auto on_doublet = [&](HexId h) {
    const NodeId* c = s.hex_nodes[h].n;
    return std::count(c, c + 8, NodeId(1)) + std::count(c, c + 8, NodeId(138)) > 0;
  };
  for (HexId h : near)
    for (uint32_t f = 0; f < 6; ++f)
      if (on_doublet(h) && s.link[half_face(h, f)].is_quad()) {
        faces.push_back(half_face(h, f));
        const Quad4& q = s.quad_nodes[s.link[half_face(h, f)].quad()];
        nodes.insert(nodes.end(), q.n, q.n + 4);
      }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  MESSAGE("hexes near the knot ", near.size(), ", surface faces ", faces.size(), ", their nodes ", nodes.size());
  // Collapses of each face by each diagonal, leaving a surface doublet only when the plain one
  // is refused.
  for (HalfFaceId f : faces)
    for (uint32_t diag = 0; diag < 2; ++diag)
      for (int dbl = 0; dbl < 2; ++dbl) {
        WedgeOptions co = m.o;
        co.allow_surface_doublets = dbl != 0;
        WedgeStep st;
        const Status r = collapse_face(s, f, diag, co, st, m.d_);
        m.after(r, "collapse of hex " + std::to_string(hex_of(f).idx() + 1) + " face " +
                       std::to_string(local_face(f)) + " diagonal " + std::to_string(diag) +
                       (dbl ? " (doublet)" : ""));
        if (r == Status::ok) break;
      }
  // Openings of two surface edges n2-n1, n2-n3 at n2 = 2 and 139 (n1, n3 its surface
  // neighbours, both orders), with doublets only when the plain one is refused. Measured at
  // every node of those faces (37): 811 moves in all, 365 valid, none resolved (98 s).
  const NodeId at[2] = {NodeId(1), NodeId(138)};
  for (NodeId n2 : at) {
    std::vector<NodeId> nb;
    for (uint32_t q = 0; q < s.quad_nodes.size(); ++q) {
      const Quad4& x = s.quad_nodes[QuadId(q)];
      for (int k = 0; k < 4; ++k)
        if (x.n[k] == n2) {
          nb.push_back(x.n[(k + 1) & 3]);
          nb.push_back(x.n[(k + 3) & 3]);
        }
    }
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    for (NodeId n1 : nb)
      for (NodeId n3 : nb) {
        if (n1 == n3) continue;
        for (int dbl = 0; dbl < 2; ++dbl) {
          DrivePolicy p;
          p.allow_doublets = dbl != 0;
          WedgeStep st;
          const Status r = open_edges(s, n1, n2, n3, p, m.o, st, m.d_);
          m.after(r, "opening " + std::to_string(n1.idx() + 1) + "-" + std::to_string(n2.idx() + 1) + "-" +
                         std::to_string(n3.idx() + 1) + (dbl ? " (doublet)" : ""));
          if (r == Status::ok) break;
        }
      }
  }
  MESSAGE("moves tried ", m.tried, ", valid ", m.valid, ", resolved ", m.resolved);
  for (const std::string& x : m.resolved_by) MESSAGE("resolved by ", x);
  for (const auto& p : m.refused) MESSAGE("refused ", p.second, ": ", p.first);
  for (const auto& p : m.stuck) MESSAGE("after a valid move ", p.second, ": ", p.first);
  // No move leads to a hex mesh: after each the one-at-a-time pass resolves the new wedge (at
  // the surface, away from the ball) and stops at the same four wedges, 214 stuck on 213's
  // diagonal 144-201 (or its copy where an opening split node 144), and the knot search finds
  // no path. The surface moved, the ball's six faces did not.
  // 16 faces (collapses: 22 refused, 23 valid), 58 openings at nodes 2 and 139 (44 refused,
  // 14 valid): the refusals are the two open_edges reasons (36 no pair of interior faces, 8 a
  // surface doublet), and of collapses a doublet (5), a hex holding both diagonal nodes (10) and
  // an undone step leaving an edge on two 2-cells (7).
  CHECK(faces.size() == 16);
  CHECK(m.tried == 103);
  CHECK(m.valid == 37);
  CHECK(m.resolved == 0);
  int refused = 0;
  for (const auto& p : m.refused) refused += p.second;
  CHECK(refused == 66);
  CHECK(m.refused.size() == 5);
  int stuck = 0;
  for (const auto& p : m.stuck) {
    CAPTURE(p.first);
    CHECK(p.first.find("none of the 4 wedges left resolves") != std::string::npos);
    CHECK(p.first.find("collapse_wedge at hex 214: hex 213 also holds nodes ") != std::string::npos);
    CHECK(p.first.find(" and 201") != std::string::npos);
    stuck += p.second;
  }
  CHECK(stuck == m.valid);
  CHECK(v.errors.empty());
  CHECK(snap.same_as(s));
}

// The moves above leave the ball as it was; to change its faces a wedge must come into one of
// the hexes outside them (202, 204, 211, 212, 213). A surface face whose chord passes one is
// collapsed, and its wedge collapsed along the chord (chains and surface doublets allowed)
// until it is in such a hex; from there resolve_wedges would be run.
TEST_CASE_FIXTURE(CubeKnot, "cube knot: a surface collapse whose wedge is collapsed on into a hex at the ball") {
  if (!ready) return;
  o.allow_surface_doublets = true;
  o.through_max = 8;
  o.through_fold_faces = true;
  const std::vector<HexId> near = near_knot(s, ws);
  const uint32_t ball[5] = {202, 204, 211, 212, 213};
  int crossing = 0, started = 0, reached = 0, resolved = 0, surfaced = 0, failed = 0;
  std::vector<std::string> why;
  for (HexId h : near)
    for (uint32_t f = 0; f < 6; ++f) {
      if (!s.link[half_face(h, f)].is_quad()) continue;
      for (uint32_t diag = 0; diag < 2; ++diag) {
        // Only faces whose chord passes a ball hex (walked across opposite faces).
        bool crosses = false;
        for (HalfFaceId x = half_face(h, f);;) {
          const HexId y = hex_of(x);
          if (std::count(ball, ball + 5, y.idx() + 1)) crosses = true;
          const Link l = s.link[half_face(y, local_face(x) ^ 1)];
          if (!l.is_half_face() || crosses) break;
          x = l.half_face();
        }
        if (!crosses) continue;
        ++crossing;
        WedgeStep st;
        Diag df;
        if (collapse_face(s, half_face(h, f), diag, o, st, df) != Status::ok) {
          why.push_back("face of hex " + std::to_string(h.idx() + 1) + " refused: " + df.message());
          continue;
        }
        ++started;
        Wedge w = st.next;
        for (int k = 0; k < 40; ++k) {
          if (std::count(ball, ball + 5, w.hex.idx() + 1)) {
            ++reached;
            ResolveOptions ro;
            ResolutionReport rr;
            Diag dr;
            const Status r = resolve_wedges(s, ro, rr, dr);
            if (r == Status::ok) {
              ++resolved;
              check_resolved(s);
            } else {
              why.push_back("hex " + std::to_string(h.idx() + 1) + " face " + std::to_string(f) + " into " +
                            std::to_string(w.hex.idx() + 1) + " after " + std::to_string(k) + ": " + dr.message());
            }
            break;
          }
          WedgeStep c;
          Diag dc;
          if (collapse_wedge(s, w, o, c, dc) != Status::ok) {
            ++failed;
            why.push_back("refused at step " + std::to_string(k) + ": " + dc.message());
            break;
          }
          if (c.resolved) {
            ++surfaced;
            break;
          }
          w = c.next;
        }
        REQUIRE_OK(snap.restore(s, d));
      }
    }
  MESSAGE("crossing ", crossing, ", started ", started, ", reached a ball hex ", reached, ", resolved ", resolved,
          ", back at the surface ", surfaced, ", refused on the way ", failed);
  for (const std::string& x : why) MESSAGE(x);
  // Only three surface faces near the knot (each by both diagonals) have a chord through a
  // ball hex (the other chords through them end at the knot); one collapse is refused (hex 89
  // holds both diagonal nodes), and each of the five wedges is refused before it gets there:
  // three steps would leave an edge on two 2-cells, two would pinch a hex holding both merged
  // nodes. So no surface collapse changes the ball's faces, even with chains and doublets.
  CHECK(crossing == 6);
  CHECK(started == 5);
  CHECK(reached == 0);
  CHECK(resolved == 0);
  CHECK(surfaced == 0);
  CHECK(failed == 5);
  int edge2 = 0, pinch = 0;
  for (const std::string& x : why) {
    // collapse_wedge refuses them up front (the validator named 'two-cell-distinct' before).
    edge2 += x.find("into one edge on two 2-cells") != std::string::npos;
    pinch += x.find(" also holds nodes ") != std::string::npos;
  }
  CHECK(edge2 == 3);
  CHECK(pinch == 3);  // two on the way, one of a face
  CHECK(v.errors.empty());
  CHECK(snap.same_as(s));
}

#endif
