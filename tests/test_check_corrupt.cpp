// check_stc's messages on STCs broken in the ways its cheaper walks must still catch: a node
// whose hexes meet only at the node (vertex-link), a face cut into two surface quads
// (face-in-two-hexes, face-digon), and build_dual on a removed hex still linked both ways.
#include <doctest/doctest.h>

#include <string>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "support/box.h"

using namespace stc;
using namespace stc::testmesh;

namespace {

std::string checked(const Stc& s, uint32_t flags) {
  Diag d;
  const Status st = check_stc(s, flags, d);
  return st == Status::ok ? std::string("ok") : std::string(d.message());
}

void box_stc(uint32_t nx, uint32_t ny, uint32_t nz, Stc& s) {
  Mesh m;
  REQUIRE(make_box(m, nx, ny, nz));
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
  REQUIRE(checked(s, kCheckStrict) == "ok");
}

// Node b replaced by node a in every hex and quad.
void glue(Stc& s, uint32_t a, uint32_t b) {
  for (uint32_t h = 0; h < s.num_hexes(); ++h)
    for (NodeId& n : s.hex_nodes[HexId(h)].n)
      if (n == NodeId(b)) n = NodeId(a);
  for (uint32_t q = 0; q < s.quad_nodes.size(); ++q)
    for (NodeId& n : s.quad_nodes[QuadId(q)].n)
      if (n == NodeId(b)) n = NodeId(a);
}

// Both sides of the interior face on `side` become surface quads of their own.
void cut_face(Stc& s, HalfFaceId side) {
  REQUIRE(s.link[side].is_half_face());
  const HalfFaceId other = s.link[side].half_face();
  for (HalfFaceId x : {side, other}) {
    Quad4 q;
    for (int i = 0; i < 4; ++i)
      q.n[i] = s.hex_nodes[hex_of(x)].n[hex::kFaceCorners[local_face(x)][i]];
    const QuadId id(static_cast<uint32_t>(s.quad_nodes.size()));
    REQUIRE(s.quad_nodes.push_back(q));
    REQUIRE(s.quad_link.push_back(x));
    s.link[x] = Link::to(id);
  }
}

}  // namespace

TEST_CASE("vertex-link: hexes meeting only at a node are two groups") {
  Stc s;
  box_stc(3, 1, 1, s);
  glue(s, 0, 3);  // node (3,0,0) of hex 3 becomes node (0,0,0) of hex 1
  Diag d;
  REQUIRE(build_dual(s, d) == Status::ok);
  const char* want =
      "invariant 'vertex-link' broken: node 1: its hexes form separate groups not joined through "
      "faces at the node (hex 3 corner 2 is apart from hex 1 corner 1)";
  CHECK(checked(s, 0) == want);
  CHECK(checked(s, kCheckStrict) == want);
  CHECK(checked(s, kCheckPartial) == "ok");  // vertex links are not checked while weaving
}

TEST_CASE("vertex-link: a wedge hex's repeated node is searched from its own side") {
  // Hex 2 of a 2 x 1 x 1 box with corner 2 (node (2,1,0)) merged into corner 1 everywhere: a
  // wedge next to a regular hex. Its links still match, so the check reaches the vertex links.
  Stc s;
  box_stc(2, 1, 1, s);
  const Hex8 h = s.hex_nodes[HexId(1)];
  glue(s, h.n[1].idx(), h.n[2].idx());
  s.hex_flags[HexId(1)] |= kHexWedge;
  Diag d;
  REQUIRE(build_dual(s, d) == Status::ok);
  // The wedge's two corners on node 3 are joined to no other corner through a face: the
  // finished check calls them apart; the partial check does not look at vertex links.
  CHECK(checked(s, 0) ==
        "invariant 'vertex-link' broken: node 3: its hexes form separate groups not joined "
        "through faces at the node (hex 2 corner 3 is apart from hex 2 corner 2)");
  CHECK(checked(s, kCheckPartial) == "ok");
  CHECK(checked(s, kCheckStrict) == "invariant 'two-cell-degree' broken: hex 2 is a wedge");
}

TEST_CASE("face-in-two-hexes and face-digon: a face cut into two surface quads") {
  Stc s;
  box_stc(3, 3, 3, s);
  cut_face(s, half_face(HexId(13), 5));  // the centre hex's z+ side and hex 23's z-
  Diag d;
  REQUIRE(build_dual(s, d) == Status::ok);
  const char* twice =
      "invariant 'face-in-two-hexes' broken: half-face 84 (hex 14 face 6 z+) and half-face 137 "
      "(hex 23 face 5 z-) are on the same nodes 38 39 42 43 but not linked to each other";
  CHECK(checked(s, 0) == twice);
  CHECK(checked(s, kCheckStrict) == twice);
  // While weaving two open or surface sides on one node set are a seam still to be made; the
  // strict check still finds the two faces sharing two edges at their first node.
  CHECK(checked(s, kCheckPartial) == "ok");
  CHECK(checked(s, kCheckPartial | kCheckStrict) ==
        "invariant 'face-digon' broken: half-faces 83 (hex 14 face 6) and 136 (hex 23 face 5) "
        "share the edges 38-39 and 38-42");  // (this message numbers half-faces from 0)
}

TEST_CASE("build_dual refuses a removed hex still linked both ways") {
  // A 3 x 3 x 3 box with its centre hex listed first: removed, it is on no surface quad and its
  // six neighbours, all after it, still link to it and back. Only their own sides see those
  // links (removed hexes are skipped); the chords walked into it used to overrun chord_steps.
  Mesh m;
  REQUIRE(make_box(m, 3, 3, 3));
  const Hex8 centre = m.hexes[HexId(13)];
  m.hexes[HexId(13)] = m.hexes[HexId(0)];
  m.hexes[HexId(0)] = centre;
  Stc s;
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
  REQUIRE(checked(s, kCheckStrict) == "ok");
  s.hex_flags[HexId(0)] = 0;
  CHECK(build_dual(s, d) == Status::invalid_stc);
  CHECK(std::string(d.message()).find("invariant 'link-dead' broken") != std::string::npos);
  CHECK(!s.dual_valid);
  CHECK(checked(s, kCheckPartial).find("invariant 'link-dead' broken") != std::string::npos);
}
