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

// The loops of a closed quad surface (the chords of its quads: a loop enters a quad across one
// edge and leaves across the opposite one): the length of each, in quads passed.
std::vector<int> loop_lengths(const std::vector<Quad>& b) {
  auto edge_key = [](uint32_t a, uint32_t c) {
    return std::make_pair(std::min(a, c), std::max(a, c));
  };
  // Each edge's two (quad, edge index) places.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<size_t, int>>> at;
  for (size_t i = 0; i < b.size(); ++i)
    for (int k = 0; k < 4; ++k) at[edge_key(b[i][k], b[i][(k + 1) & 3])].push_back({i, k});
  std::vector<uint8_t> used(2 * b.size(), 0);  // slot k & 1 of each quad
  std::vector<int> out;
  for (size_t i0 = 0; i0 < b.size(); ++i0)
    for (int s0 = 0; s0 < 2; ++s0) {
      if (used[2 * i0 + s0]) continue;
      int len = 0;
      size_t i = i0;
      int k = s0;  // entering across edge k
      while (!used[2 * i + (k & 1)]) {
        used[2 * i + (k & 1)] = 1;
        ++len;
        const int leave = (k + 2) & 3;
        const auto& e = at[edge_key(b[i][leave], b[i][(leave + 1) & 3])];
        const auto& nx = e[0].first == i && e[0].second == leave ? e[1] : e[0];
        i = nx.first;
        k = nx.second;
      }
      out.push_back(len);
    }
  std::sort(out.begin(), out.end());
  return out;
}

// A hex filling of a closed boundary with at most `max_hexes` hexes on its own nodes and at most
// `new_nodes` more: a depth-first advance of the front (the faces still to fill, each as the
// face of a hex to come, counterclockwise from outside that hex): the hex on the front's
// smallest face takes it as its z- face, with any four other nodes on top; each of its faces
// fills a front face or becomes one (reversed); an oriented face twice on the front, or a face
// whose reverse is already there, cannot be. True when the front empties.
bool fill_front(std::vector<Quad>& front, const std::vector<uint32_t>& nodes, int hexes_left) {
  if (front.empty()) return true;
  if (hexes_left == 0 || front.size() > size_t(6 * hexes_left)) return false;
  const Quad f = *std::min_element(front.begin(), front.end());
  std::vector<uint32_t> rest;
  for (uint32_t v : nodes)
    if (std::find(f.begin(), f.end(), v) == f.end()) rest.push_back(v);
  const size_t m = rest.size();
  for (size_t i = 0; i < m; ++i)
    for (size_t j = 0; j < m; ++j)
      for (size_t k = 0; k < m; ++k)
        for (size_t l = 0; l < m; ++l) {
          if (i == j || i == k || i == l || j == k || j == l || k == l) continue;
          Hex8 h;
          const uint32_t n[8] = {f[0], f[3], f[2], f[1], rest[i], rest[j], rest[k], rest[l]};
          for (int c = 0; c < 8; ++c) h.n[c] = NodeId(n[c] - 1);
          std::vector<Quad> next = front;
          bool ok = true;
          for (uint32_t g = 0; g < 6 && ok; ++g) {
            const Quad q = canon(hex_face(h, g));
            auto it = std::find(next.begin(), next.end(), q);
            if (it != next.end()) {
              next.erase(it);
              continue;
            }
            const Quad r = reversed(q);
            ok = std::find(next.begin(), next.end(), r) == next.end();
            next.push_back(r);
          }
          if (!ok) continue;
          std::vector<Quad> sorted = next;
          std::sort(sorted.begin(), sorted.end());
          if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) continue;
          if (fill_front(next, nodes, hexes_left - 1)) return true;
        }
  return false;
}

bool has_filling(const std::vector<Quad>& b, int max_hexes, int new_nodes) {
  std::vector<Quad> front;
  std::set<uint32_t> ns;
  for (const Quad& q : b) {
    front.push_back(canon(q));
    ns.insert(q.begin(), q.end());
  }
  std::vector<uint32_t> nodes(ns.begin(), ns.end());
  for (int k = 0; k < new_nodes; ++k) nodes.push_back(0xffffff00u + uint32_t(k));
  return fill_front(front, nodes, max_hexes);
}

}  // namespace

TEST_CASE_FIXTURE(SphereKnot, "sphere flip: the only drive into the ball's outside hexes is wedge 940's, between 936 and 939, and it forms a degree-2 2-cell and leaves the knot") {
  if (!ready) return;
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
  REQUIRE(s.dual_valid);
  Degree2Count before;
  REQUIRE_OK(count_degree2(s, before, d));
  WedgeStep st;
  REQUIRE_OK(drive_wedge(s, ws[0], only, o, st, d));
  CHECK(v.errors.empty());
  CHECK(v.steps == 1);
  CHECK(st.wedges == 4);
  MESSAGE("degree-2 2-cells: " << before.two_cells << " before the drive, " << st.degree2 << " after");
  CHECK(st.degree2 > before.two_cells);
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

TEST_CASE_FIXTURE(SphereKnot, "sphere flip: at doublet 976, 938 and 939 have the same three edges, and 938 shares all eight nodes and two opposite faces with 936") {
  if (!ready) return;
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
      for (int k = 0; k < 3; ++k)
        nb.push_back(s.hex_nodes[h].n[hex::kCornerNeighbours[c][k]].idx() + 1);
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

// Wider bounds, measured once (the enumeration in a script, the search with has_filling; minutes
// each, so not run here): cavities of the ball and up to eight outside hexes, 855,449 of them, 125
// bounded by a sphere, each with one to three valence-2 nodes; the ball has no filling of up to
// eight hexes with two new nodes nor of up to five with three; ball and 939 none of up to five
// hexes on its nodes, four with one new node, three with two; ball and 937-939 none of three with
// two. A filling exists in principle (the ball's boundary has an even number of quads: Mitchell
// 1996, Eppstein 1999), but not among these small ones, and every filling keeps the doublets' face
// digons (the faces are the outside hexes'). Also measured: the 38 valid pillows among the 127
// subsets of 937-943 and seven sets with 933-936 added (936 and 938, 936-939, ..., 936-943), each
// followed by the knot search (resolve_wedges, default bounds): none resolves.
TEST_CASE_FIXTURE(SphereKnot, "sphere flip: every cavity of the ball and up to five outside hexes keeps a valence-2 node, and the small ones have no filling of up to three hexes with one new node") {
  if (!ready) return;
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
  // The ball's four faces carry one loop, through both slots of every face: the sheet filling it
  // is bounded by one curve crossing itself at all four faces.
  CHECK(loop_lengths(cavity_boundary(s, ball)) == std::vector<int>{8});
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
    CHECK(loop_lengths(cavity_boundary(s, {1})) == std::vector<int>{4, 4, 4});
    CHECK(has_filling(cavity_boundary(s, {1}), 1, 0));
    CHECK(has_filling(cavity_boundary(s, {1, nb}), 2, 0));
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
          filled += has_filling(b, 3, 1);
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
                      << " with at most ten nodes, " << filled
                      << " of those with a filling of up to three hexes and one new node");
  CHECK(cavities == 1204);
  CHECK(spheres > 0);
  CHECK(clean == 0);
  CHECK(small > 0);
  CHECK(filled == 0);
}
#endif
