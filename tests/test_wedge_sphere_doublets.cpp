// gmsh sphere_coarse's knot of four wedges (hexes 940-943, issue 5): the ball they fill meets the
// mesh through four faces with two valence-2 nodes (doublets), why no collapse or pillow removes
// them, and that every pillow of the ball and its neighbours is refused unchanged or valid.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

// Release only: each case weaves the sphere (the ASan Debug suite is about 50x slower).
#ifdef NDEBUG
namespace {

// A face where the wedges' ball meets the rest: the outside hex and the face's corners (1-based
// node numbers, counterclockwise seen from the ball).
struct BallFace {
  uint32_t hex = 0;
  uint32_t n[4] = {};
};

// The faces of the wedge hexes (live, flagged kHexWedge) linked to hexes that are not wedges.
std::vector<BallFace> ball_faces(const Stc& s) {
  std::vector<BallFace> out;
  for (HexId h : s.hex_nodes.ids()) {
    if (!(s.hex_flags[h] & kHexAlive) || !(s.hex_flags[h] & kHexWedge)) continue;
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(h, f)];
      if (!l.is_half_face() || (s.hex_flags[hex_of(l.half_face())] & kHexWedge)) continue;
      BallFace b;
      b.hex = hex_of(l.half_face()).idx() + 1;
      for (int k = 0; k < 4; ++k) b.n[k] = s.hex_nodes[h].n[hex::kFaceCorners[f][k]].idx() + 1;
      out.push_back(b);
    }
  }
  return out;
}

// Each node of the faces with the number of faces it is on.
std::vector<std::pair<uint32_t, int>> valences(const std::vector<BallFace>& fs) {
  std::vector<std::pair<uint32_t, int>> v;
  for (const BallFace& f : fs)
    for (uint32_t n : f.n) {
      auto it = std::find_if(v.begin(), v.end(), [n](const std::pair<uint32_t, int>& p) { return p.first == n; });
      if (it == v.end()) v.push_back({n, 1});
      else ++it->second;
    }
  std::sort(v.begin(), v.end());
  return v;
}

bool has_edge(const BallFace& f, uint32_t a, uint32_t b) {
  for (int k = 0; k < 4; ++k)
    if ((f.n[k] == a && f.n[(k + 1) & 3] == b) || (f.n[k] == b && f.n[(k + 1) & 3] == a)) return true;
  return false;
}

int shared_edges(const BallFace& a, const BallFace& b) {
  int n = 0;
  for (int k = 0; k < 4; ++k) n += has_edge(b, a.n[k], a.n[(k + 1) & 3]);
  return n;
}

// The node identifications of gluing face a onto face b as a collapse of the ball glues them
// (folded over their shared edges, which stay): pairs (from, to).
std::vector<std::pair<uint32_t, uint32_t>> glue(const BallFace& a, const BallFace& b) {
  std::vector<std::pair<uint32_t, uint32_t>> m;
  for (int k = 0; k < 4; ++k) {
    const uint32_t u = a.n[k], w = a.n[(k + 1) & 3];
    if (!has_edge(b, u, w)) continue;
    // b's cycle aligned so that it starts u, w: the nodes after them correspond.
    int j = 0;
    while (b.n[j] != u) ++j;
    const int dir = b.n[(j + 1) & 3] == w ? 1 : 3;
    m.push_back({a.n[(k + 2) & 3], b.n[(j + 2 * dir) & 3]});
    m.push_back({a.n[(k + 3) & 3], b.n[(j + 3 * dir) & 3]});
  }
  return m;
}

uint32_t find_root(std::vector<std::pair<uint32_t, uint32_t>>& parent, uint32_t v) {
  for (;;) {
    auto it = std::find_if(parent.begin(), parent.end(), [v](const std::pair<uint32_t, uint32_t>& p) { return p.first == v; });
    if (it == parent.end() || it->second == v) return v;
    v = it->second;
  }
}

}  // namespace

TEST_CASE("sphere doublets: the knot's ball meets the mesh through four faces with two valence-2 nodes, and every pairing of them degenerates") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  Diag d;
  REQUIRE(count_live_hexes(s) == 943);
  REQUIRE(count_wedge_hexes(s) == 4);
  const std::vector<BallFace> fs = ball_faces(s);
  REQUIRE(fs.size() == 4);
  // The outside hexes: 938, 939 (twice), 937.
  std::vector<uint32_t> hexes;
  for (const BallFace& f : fs) hexes.push_back(f.hex);
  std::sort(hexes.begin(), hexes.end());
  CHECK(hexes == std::vector<uint32_t>{937, 938, 939, 939});
  // A closed quad surface of 4 quads, 8 edges, 6 nodes: nodes 976 and 439 on two faces each (the
  // doublets), the other four on three.
  const auto val = valences(fs);
  REQUIRE(val.size() == 6);
  std::vector<uint32_t> doublets;
  for (const auto& p : val) {
    CHECK((p.second == 2 || p.second == 3));
    if (p.second == 2) doublets.push_back(p.first);
  }
  CHECK(doublets == std::vector<uint32_t>{439, 976});
  int edges = 0;
  for (size_t i = 0; i < 4; ++i)
    for (size_t j = i + 1; j < 4; ++j) edges += shared_edges(fs[i], fs[j]);
  CHECK(edges == 8);
  // At each doublet two faces share both edges there, and the two faces at 976 and the two at
  // 439 bound the same four-cycle (980 979 645 975) split by crossing diagonals: the ball is a
  // pillow whose two sides are divided differently. A hex fill of it would keep both doublets
  // (the faces are the outside hexes'), so node 976's link would hold two edges on one node
  // pair: no valid mesh. Only moves that change the outside faces can help.
  for (uint32_t v : doublets) {
    std::vector<size_t> at;
    for (size_t i = 0; i < 4; ++i)
      if (std::find(fs[i].n, fs[i].n + 4, v) != fs[i].n + 4) at.push_back(i);
    REQUIRE(at.size() == 2);
    CHECK(shared_edges(fs[at[0]], fs[at[1]]) == 2);
  }
  // The three ways to glue the four faces in pairs (what collapsing the ball does): each glues a
  // hex to itself or merges two nodes of one face.
  const int pairings[3][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}};
  for (const auto& p : pairings) {
    CAPTURE(p[0]);
    CAPTURE(p[1]);
    bool self = false, degenerate = false;
    std::vector<std::pair<uint32_t, uint32_t>> parent;
    for (int k = 0; k < 4; k += 2) {
      const BallFace &a = fs[p[k]], &b = fs[p[k + 1]];
      self |= a.hex == b.hex;
      for (const auto& m : glue(a, b)) {
        const uint32_t ra = find_root(parent, m.first), rb = find_root(parent, m.second);
        if (ra != rb) parent.push_back({ra, rb});
      }
    }
    for (const BallFace& f : fs)
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) degenerate |= find_root(parent, f.n[i]) == find_root(parent, f.n[j]);
    CHECK((self || degenerate));
  }
}

TEST_CASE("sphere doublets: pillows of the ball and its three neighbours: each refused unchanged or valid, and a pillow around the whole ball or outside it keeps both doublets") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  Diag d;
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  const uint32_t pool[7] = {937, 938, 939, 940, 941, 942, 943};
  int refused = 0, pillowed = 0, kept = 0;
  for (uint32_t mask = 1; mask < 128; ++mask) {
    CAPTURE(mask);
    std::vector<HexId> set;
    for (int k = 0; k < 7; ++k)
      if (mask >> k & 1) set.push_back(HexId(pool[k] - 1));
    const uint32_t ball = mask >> 3;
    StepValidator v;
    WedgeOptions o;
    o.on_step = &StepValidator::on_step;
    o.user = &v;
    WedgeStep st;
    const Status ps = pillow_hexes(s, set.data(), set.size(), o, st, d);
    if (ps != Status::ok) {
      // Refused (the set's boundary is no closed surface) or undone (an invariant broke).
      CHECK((ps == Status::invalid_argument || ps == Status::invalid_stc));
      CHECK(snap.same_as(s));
      ++refused;
      continue;
    }
    ++pillowed;
    CHECK(v.errors.empty());
    CHECK(count_wedge_hexes(s) == 4);
    if (ball == 0 || ball == 15) {
      // The wedges stay glued to each other and their ball keeps its four faces and doublets.
      const std::vector<BallFace> fs = ball_faces(s);
      CHECK(fs.size() == 4);
      int two = 0;
      for (const auto& p : valences(fs)) two += p.second == 2;
      CHECK(two == 2);
      ++kept;
    }
    REQUIRE_OK(snap.restore(s, d));
  }
  MESSAGE("pillows: " << refused << " refused, " << pillowed << " valid (" << kept
                      << " keeping the ball whole)");
  CHECK(refused + pillowed == 127);
  CHECK(kept > 0);
}
#endif
