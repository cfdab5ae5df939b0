// count_folds (stc/weave/folds.h): pairs of faces sharing two edges at a node on hand-made
// hexes and a box, and on the gmsh sphere_coarse weave, whose knot is one of many folds.
#include <doctest/doctest.h>

#include <algorithm>

#include "stc/weave/folds.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

Hex8 hex_of_nodes(const uint32_t* n) {
  Hex8 h;
  for (int k = 0; k < 8; ++k) h.n[k] = NodeId(n[k]);
  return h;
}

// The number of edges (node pairs of consecutive corners) two hex sides share.
int shared_edges(const Hex8& x, uint32_t fx, const Hex8& y, uint32_t fy) {
  int n = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const NodeId a = x.n[hex::kFaceCorners[fx][i]], b = x.n[hex::kFaceCorners[fx][(i + 1) & 3]];
      const NodeId c = y.n[hex::kFaceCorners[fy][j]], e = y.n[hex::kFaceCorners[fy][(j + 1) & 3]];
      n += (a == c && b == e) || (a == e && b == c);
    }
  return n;
}

}  // namespace

TEST_CASE("folds: a 4x4x4 box has none, and every node is in at most eight hexes") {
  Stc s;
  build_box(s);
  FoldCount c;
  Diag d;
  REQUIRE_OK(count_stc_folds(s, 0, c, nullptr, 0, d));
  CHECK(c.faces == 6 * 64 - (3 * 3 * 4 * 4));  // sides minus the interior faces counted twice
  CHECK(c.folds == 0);
  CHECK(c.duplicate_hexes == 0);
  CHECK(c.degenerate_faces == 0);
  CHECK(c.max_node_hexes == 8);
}

TEST_CASE("folds: a hex and its copy with one corner moved fold at the three far corners") {
  const uint32_t a[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  const uint32_t b[8] = {0, 1, 2, 3, 4, 5, 8, 7};  // corner 6 replaced by node 8
  const Hex8 hs[3] = {hex_of_nodes(a), hex_of_nodes(b), hex_of_nodes(a)};
  Vec<Fold> list;
  FoldCount c;
  Diag d;
  REQUIRE_OK(count_folds(hs, 2, nullptr, 9, 8, c, &list, 16, default_alloc(), d));
  // The three faces at corner 6 against those at 8, each pair meeting at the corner opposite.
  CHECK(c.folds == 3);
  CHECK(c.same_hex == 0);
  CHECK(c.boundary_both == 3);
  CHECK(c.apex_nodes == 3);
  CHECK(c.apex_surface == 3);
  CHECK(c.duplicate_hexes == 0);
  CHECK(c.faces == 9);  // three shared, three of each hex's own
  REQUIRE(list.size() == 3);
  for (const Fold& f : list) {
    CHECK(f.hex_a != f.hex_b);
    CHECK(shared_edges(hs[f.hex_a], f.face_a, hs[f.hex_b], f.face_b) == 2);
    CHECK((f.v == NodeId(1) || f.v == NodeId(3) || f.v == NodeId(4)));
  }
  // The same hex twice: a duplicate, and no fold (its faces coincide rather than fold).
  REQUIRE_OK(count_folds(hs + 1, 2, nullptr, 9, 8, c, nullptr, 0, default_alloc(), d));
  CHECK(c.duplicate_hexes == 0);
  const Hex8 twice[2] = {hs[0], hs[2]};
  REQUIRE_OK(count_folds(twice, 2, nullptr, 8, 8, c, nullptr, 0, default_alloc(), d));
  CHECK(c.duplicate_hexes == 1);
  CHECK(c.folds == 0);
  CHECK(c.faces == 6);
}

TEST_CASE("folds: a hex with two opposite corners of a face merged folds on itself only") {
  const uint32_t w[8] = {0, 1, 0, 3, 4, 5, 6, 7};  // corner 2 merged into corner 0
  const Hex8 h = hex_of_nodes(w);
  FoldCount c;
  Diag d;
  REQUIRE_OK(count_folds(&h, 1, nullptr, 8, 0, c, nullptr, 0, default_alloc(), d));
  CHECK(c.degenerate_faces == 1);  // z-: (0, 3, 0, 1)
  CHECK(c.folds == 2);             // x+ with y- at node 1, x- with y+ at node 3
  CHECK(c.same_hex == 2);
  CHECK(c.apex_nodes == 0);
  // Through a map the same: corner 2 a node of its own, mapped onto node 0.
  const uint32_t w2[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  const Hex8 h2 = hex_of_nodes(w2);
  const NodeId map[8] = {NodeId(0), NodeId(1), NodeId(0), NodeId(3),
                         NodeId(4), NodeId(5), NodeId(6), NodeId(7)};
  FoldCount c2;
  REQUIRE_OK(count_folds(&h2, 1, map, 8, 0, c2, nullptr, 0, default_alloc(), d));
  CHECK(c2.folds == 2);
  CHECK(c2.same_hex == 2);
}

TEST_CASE("folds: the 3x3x3 box weaves without folds, and avoid_folds keeps its 27 hexes") {
  Mesh m;
  Diag d;
  REQUIRE_OK(read_obj(STC_SOURCE_DIR "/examples/data/box_3x3x3.obj", m, d));
  for (uint8_t level = 0; level <= 2; ++level) {
    CAPTURE(int(level));
    WeaveOptions o;
    o.avoid_folds = level;
    Stc s;
    WeaveReport wr;
    REQUIRE_OK(weave(m, o, s, wr, d));
    REQUIRE_OK(check_stc(s, d));
    FoldCount c;
    REQUIRE_OK(count_stc_folds(s, m.xyz.size(), c, nullptr, 0, d));
    CHECK(wr.hexes == 27);
    CHECK(wr.wedges == 0);
    CHECK(c.folds == 0);
    CHECK(c.duplicate_hexes == 0);
    // Level 1 refuses placements leaving a valence-2 front node that a later glue joins away
    // (measured: 8); level 2 counts folds and finds none made.
    if (level == 1) CHECK(wr.fold_refusals > 0);
    else CHECK(wr.fold_refusals == 0);
  }
}

// Release only: the weave of the sphere takes about a second here, tens under ASan.
#ifdef NDEBUG
TEST_CASE("folds: sphere_coarse's first closing folds all over, at interior nodes") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  Vec<Fold> list;
  FoldCount c;
  Diag d;
  size_t ns = 0;  // the input nodes come first: those the surface quads use
  for (QuadId q : s.quad_nodes.ids())
    for (NodeId n : s.quad_nodes[q].n) ns = std::max<size_t>(ns, n.idx() + 1);
  REQUIRE_OK(count_stc_folds(s, ns, c, &list, 100000, d));
  MESSAGE("sphere_coarse woven: " << c.folds - c.same_hex << " folds (" << c.same_hex
                                  << " in one hex) at " << c.apex_nodes << " nodes ("
                                  << c.apex_surface << " on the surface), "
                                  << c.duplicate_hexes << " duplicate hex pairs, a node in "
                                  << c.max_node_hexes << " hexes");
  // Measured: 185 folds at 46 nodes, none on the surface; one pair of hexes with the same
  // eight nodes; a node in 86 hexes.
  CHECK(c.folds - c.same_hex > 100);
  CHECK(c.apex_surface == 0);
  CHECK(c.duplicate_hexes >= 1);
  CHECK(c.max_node_hexes > 40);
  REQUIRE(list.size() == c.folds - c.same_hex);
  // Nodes of the wedge hexes: a fold away from them is not the knot's own.
  std::vector<char> wedge_node(s.node_xyz.size(), 0);
  for (HexId h : s.hex_nodes.ids())
    if (s.hex_flags[h] & kHexWedge)
      for (NodeId n : s.hex_nodes[h].n) wedge_node[n.idx()] = 1;
  size_t at_wedge = 0, wedge_hex = 0;
  for (const Fold& f : list) {
    const Hex8& x = s.hex_nodes[HexId(f.hex_a)];
    const Hex8& y = s.hex_nodes[HexId(f.hex_b)];
    CHECK(shared_edges(x, f.face_a, y, f.face_b) >= 2);
    at_wedge += wedge_node[f.v.idx()];
    wedge_hex += (s.hex_flags[HexId(f.hex_a)] & kHexWedge) || (s.hex_flags[HexId(f.hex_b)] & kHexWedge);
  }
  MESSAGE(at_wedge << " folds at a node of a wedge hex, " << wedge_hex << " with a face of one");
  // Measured: most folds are away from the four wedges.
  CHECK(at_wedge < list.size() / 2);
}
#endif
