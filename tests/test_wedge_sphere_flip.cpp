// gmsh sphere_coarse's knot (issue 5): what stops a flip of the diagonal at the ball's doublets
// (node 976 between hexes 938 and 939, node 439 between 939 and 937): the one drive into them,
// the folded hexes outside, and the cavities around the ball and their small hex fillings.
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

// Release only: each case weaves the sphere (the ASan Debug suite is about 50x slower).
#ifdef NDEBUG
namespace {

// Node, hex and face numbers below are 1-based, as in stc's messages.
typedef std::vector<uint32_t> Quad;  // four corners, counterclockwise seen from outside

// The quad rotated to start at its smallest node (orientation kept): equal for the same face.
Quad canon(Quad q) {
  std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
  return q;
}
Quad reversed(const Quad& q) { return canon(Quad{q[3], q[2], q[1], q[0]}); }

Quad hex_face(const Hex8& h, uint32_t f) {
  Quad q(4);
  for (int k = 0; k < 4; ++k) q[k] = h.n[hex::kFaceCorners[f][k]].idx() + 1;
  return q;
}

bool is_wedge(const Stc& s, uint32_t hex) { return s.hex_flags[HexId(hex - 1)] & kHexWedge; }

// The boundary of a set of hexes (a cavity): the faces of its hexes linked to a quad or to a hex
// outside it, seen from outside the cavity. Open links are the wedges' folded z faces, inside.
std::vector<Quad> cavity_boundary(const Stc& s, const std::set<uint32_t>& set) {
  std::vector<Quad> out;
  for (uint32_t x : set) {
    const HexId h(x - 1);
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(h, f)];
      if (l.is_open() || (l.is_half_face() && set.count(hex_of(l.half_face()).idx() + 1))) continue;
      out.push_back(hex_face(s.hex_nodes[h], f));
    }
  }
  return out;
}

// What a cavity's boundary is: closed when every edge is on two of its faces; then its Euler
// characteristic and its nodes on only two faces (valence 2: the two faces share both edges at
// the node, a digon that every filling keeps, since the faces are the outside hexes').
struct Shape {
  bool closed = false, degenerate = false;
  int faces = 0, nodes = 0, euler = 0;
  std::vector<uint32_t> valence2;
};

Shape shape_of(const std::vector<Quad>& b) {
  Shape r;
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  std::map<uint32_t, int> val;
  for (const Quad& q : b) {
    if (std::set<uint32_t>(q.begin(), q.end()).size() < 4) r.degenerate = true;
    for (int k = 0; k < 4; ++k) {
      const uint32_t a = q[k], c = q[(k + 1) & 3];
      ++edges[{std::min(a, c), std::max(a, c)}];
      ++val[a];
    }
  }
  r.closed = !r.degenerate;
  for (const auto& e : edges) r.closed &= e.second == 2;
  r.faces = int(b.size());
  r.nodes = int(val.size());
  r.euler = r.nodes - int(edges.size()) + r.faces;
  for (const auto& v : val)
    if (v.second == 2) r.valence2.push_back(v.first);
  return r;
}

bool sphere(const Shape& sh) { return sh.closed && sh.euler == 2; }

// Hex fillings of a closed boundary with one or two hexes on its own nodes: every hex with a
// boundary face as its z- face (counterclockwise from outside the hex, as the boundary is from
// outside the cavity) and four more of the nodes on top, in any order; a filling's faces, each
// face met twice in opposite orientations dropped, are the boundary faces.
int small_fillings(const std::vector<Quad>& b) {
  std::multiset<Quad> target;
  std::set<uint32_t> nodes;
  for (const Quad& q : b) {
    target.insert(canon(q));
    nodes.insert(q.begin(), q.end());
  }
  std::set<std::vector<Quad>> hexes;  // each hex as its six faces (canonical, sorted)
  for (const Quad& q : b) {
    std::vector<uint32_t> rest;
    for (uint32_t v : nodes)
      if (std::find(q.begin(), q.end(), v) == q.end()) rest.push_back(v);
    const size_t m = rest.size();
    for (size_t i = 0; i < m; ++i)
      for (size_t j = 0; j < m; ++j)
        for (size_t k = 0; k < m; ++k)
          for (size_t l = 0; l < m; ++l) {
            if (i == j || i == k || i == l || j == k || j == l || k == l) continue;
            Hex8 h;
            const uint32_t n[8] = {q[0], q[3], q[2], q[1], rest[i], rest[j], rest[k], rest[l]};
            for (int c = 0; c < 8; ++c) h.n[c] = NodeId(n[c] - 1);
            std::vector<Quad> fs;
            for (uint32_t f = 0; f < 6; ++f) fs.push_back(canon(hex_face(h, f)));
            std::sort(fs.begin(), fs.end());
            hexes.insert(fs);
          }
  }
  // A face of a filling hex that is no boundary face is shared with the other hex, reversed: a
  // hex pairs only with hexes whose other faces are its own reversed.
  auto split = [&](const std::vector<Quad>& fs, std::multiset<Quad>& on, std::vector<Quad>& off) {
    for (const Quad& f : fs)
      if (target.count(f)) on.insert(f);
      else off.push_back(f);
    std::sort(off.begin(), off.end());
  };
  std::map<std::vector<Quad>, std::vector<std::multiset<Quad>>> by_off;
  int found = 0;
  for (const auto& fs : hexes) {
    std::multiset<Quad> on;
    std::vector<Quad> off;
    split(fs, on, off);
    if (off.empty() && on == target) ++found;
    std::vector<Quad> rev;
    for (const Quad& f : off) rev.push_back(reversed(f));
    std::sort(rev.begin(), rev.end());
    auto it = by_off.find(rev);
    if (it != by_off.end())
      for (const auto& other : it->second) {
        std::multiset<Quad> both = on;
        both.insert(other.begin(), other.end());
        if (both == target) ++found;
      }
    by_off[off].push_back(on);
  }
  return found;
}

}  // namespace

TEST_CASE("sphere flip: the only drive into the ball's outside hexes is wedge 940's, between 936 and 939, and it forms a degree-2 2-cell and leaves the knot") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  Diag d;
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  Vec<Wedge> ws;
  REQUIRE_OK(find_wedges(s, ws, d));
  REQUIRE(ws.size() == 4);
  DriveCandidate only;
  uint32_t total = 0;
  for (const Wedge& w : ws) {
    DriveCandidates dc;
    REQUIRE_OK(drive_candidates(s, w, dc, d));
    CAPTURE(w.hex.idx() + 1);
    CHECK(!dc.can_open);
    CHECK(dc.count == (w.hex.idx() + 1 == 940 ? 1u : 0u));
    if (dc.count) only = dc.c[0];
    total += dc.count;
  }
  REQUIRE(total == 1);
  // Its faces are 936's z+ (the hex with 938's eight nodes) and 939's x-: it drives into 939.
  CHECK(hex_of(only.f1).idx() + 1 == 936);
  CHECK(hex_of(only.f2).idx() + 1 == 939);
  CHECK(only.new_apex.idx() + 1 == 972);
  CHECK(only.doublet);
  StepValidator v;
  WedgeOptions o;
  o.on_step = &StepValidator::on_step;
  o.user = &v;
  WedgeStep st;
  REQUIRE_OK(drive_wedge(s, ws[0], only, o, st, d));
  CHECK(v.errors.empty());
  CHECK(st.wedges == 4);
  CHECK(st.degree2 > 0);
  // The knot search from there finds no path either, and leaves the state as it was.
  StcSnapshot driven;
  REQUIRE_OK(driven.save(s, d));
  ResolveOptions ro;
  ResolutionReport rr;
  Diag rd;
  CHECK(resolve_wedges(s, ro, rr, rd) != Status::ok);
  MESSAGE("after the drive: " << std::string(rd.message()));
  CHECK(rr.searched);
  CHECK(driven.same_as(s));
  REQUIRE_OK(snap.restore(s, d));
  CHECK(snap.same_as(s));
}

TEST_CASE("sphere flip: at doublet 976, 938 and 939 have the same three edges, and 938 shares all eight nodes and two opposite faces with 936") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  // Hex corners at node 976 outside the ball, with their three neighbours (the corner's
  // triangle in 976's link): 938's and 939's are the same triangle, 934's and 936's too, so
  // the link holds two pairs of corners on one node triple; no change of 938 and 939 at 976
  // alone gives Q1 and Q3 another diagonal without also changing 934 and 936.
  std::map<std::vector<uint32_t>, std::vector<uint32_t>> corners;  // sorted neighbours -> hexes
  for (HexId h : s.hex_nodes.ids()) {
    if (!(s.hex_flags[h] & kHexAlive) || (s.hex_flags[h] & kHexWedge)) continue;
    for (int c = 0; c < 8; ++c) {
      if (s.hex_nodes[h].n[c].idx() + 1 != 976) continue;
      std::vector<uint32_t> nb;
      for (int k = 0; k < 3; ++k) nb.push_back(s.hex_nodes[h].n[hex::kCornerNeighbours[c][k]].idx() + 1);
      std::sort(nb.begin(), nb.end());
      corners[nb].push_back(h.idx() + 1);
    }
  }
  uint32_t outside = 0;
  for (const auto& c : corners) outside += uint32_t(c.second.size());
  CHECK(outside == 8);
  CHECK(corners[(std::vector<uint32_t>{645, 972, 980})] == std::vector<uint32_t>{938, 939});
  CHECK(corners[(std::vector<uint32_t>{482, 972, 980})] == std::vector<uint32_t>{934, 936});
  // 936 and 938: one node set, linked across 938's z- and z+ (a blind chord of two hexes).
  auto node_set = [&](uint32_t x) {
    std::set<uint32_t> n;
    for (int c = 0; c < 8; ++c) n.insert(s.hex_nodes[HexId(x - 1)].n[c].idx() + 1);
    return n;
  };
  CHECK(node_set(936) == node_set(938));
  CHECK(node_set(938).size() == 8);
  for (uint32_t f : {4u, 5u}) {
    const Link l = s.link[half_face(HexId(938 - 1), f)];
    REQUIRE(l.is_half_face());
    CHECK(hex_of(l.half_face()).idx() + 1 == 936);
  }
}

TEST_CASE("sphere flip: every cavity of the ball and up to five outside hexes keeps a valence-2 node, and the small ones have no filling of one or two hexes") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  std::set<uint32_t> ball;
  for (HexId h : s.hex_nodes.ids())
    if ((s.hex_flags[h] & kHexAlive) && (s.hex_flags[h] & kHexWedge)) ball.insert(h.idx() + 1);
  REQUIRE(ball == std::set<uint32_t>{940, 941, 942, 943});
  // The cavity the brief names: 937, 938, 939 and the ball: eight faces, ten nodes, valence-2
  // nodes 439 and 976 still (the faces of 926, 928, 934, 935 and 936 around it).
  {
    std::set<uint32_t> c = ball;
    c.insert({937, 938, 939});
    const Shape sh = shape_of(cavity_boundary(s, c));
    CHECK(sphere(sh));
    CHECK(sh.faces == 8);
    CHECK(sh.nodes == 10);
    CHECK(sh.valence2 == std::vector<uint32_t>{439, 976});
  }
  // Absorbing 939, the hex on both sides of the ball, moves the doublets to 975 and 980.
  {
    std::set<uint32_t> c = ball;
    c.insert(939);
    const Shape sh = shape_of(cavity_boundary(s, c));
    CHECK(sphere(sh));
    CHECK(sh.faces == 6);
    CHECK(sh.nodes == 8);
    CHECK(sh.valence2 == std::vector<uint32_t>{975, 980});
  }
  // The filling search finds the hexes of a plain cavity: hex 1, and hex 1 with its neighbour
  // across its x+ face.
  {
    const Link l = s.link[half_face(HexId(0), 1)];
    REQUIRE(l.is_half_face());
    const uint32_t nb = hex_of(l.half_face()).idx() + 1;
    REQUIRE(!is_wedge(s, 1));
    REQUIRE(!is_wedge(s, nb));
    CHECK(small_fillings(cavity_boundary(s, {1})) == 1);
    CHECK(small_fillings(cavity_boundary(s, {1, nb})) >= 1);
  }
  // Every connected cavity: the ball and up to five non-wedge hexes, grown across faces.
  const int kMaxAdded = 5;
  std::set<std::set<uint32_t>> seen{ball};
  std::vector<std::set<uint32_t>> level{ball};
  int cavities = 0, spheres = 0, clean = 0, small = 0, filled = 0;
  for (int added = 0; added <= kMaxAdded; ++added) {
    std::vector<std::set<uint32_t>> next;
    for (const auto& c : level) {
      ++cavities;
      const std::vector<Quad> b = cavity_boundary(s, c);
      const Shape sh = shape_of(b);
      if (sphere(sh)) {
        ++spheres;
        clean += sh.valence2.empty();
        if (sh.nodes <= 10) {
          ++small;
          filled += small_fillings(b);
        }
      }
      if (added == kMaxAdded) continue;
      for (uint32_t x : c)
        for (uint32_t f = 0; f < 6; ++f) {
          const Link l = s.link[half_face(HexId(x - 1), f)];
          if (!l.is_half_face()) continue;
          const uint32_t y = hex_of(l.half_face()).idx() + 1;
          if (c.count(y) || is_wedge(s, y)) continue;
          std::set<uint32_t> n = c;
          n.insert(y);
          if (seen.insert(n).second) next.push_back(n);
        }
    }
    level.swap(next);
  }
  MESSAGE("cavities " << cavities << ": " << spheres << " bounded by a sphere, " << clean
                      << " of them without a valence-2 node; " << small
                      << " with at most ten nodes, " << filled << " fillings of one or two hexes");
  CHECK(cavities == 1204);
  CHECK(spheres > 0);
  CHECK(clean == 0);
  CHECK(small > 0);
  CHECK(filled == 0);
}
#endif
