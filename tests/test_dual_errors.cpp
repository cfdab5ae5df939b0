// Invalid hex meshes get their own status and a message naming the element; corrupted STCs
// make check_stc name the broken invariant; a partial STC (open links) passes the partial check.
#include <doctest/doctest.h>

#include <cstring>
#include <string>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "support/box.h"

using namespace stc;
using namespace stc::testmesh;

namespace {

Status build(const Mesh& m, Stc& s, std::string* msg) {
  Diag d;
  const Status st = build_stc_from_hexes(m, s, d);
  *msg = d.message();
  return st;
}

bool has(const std::string& msg, const char* part) { return msg.find(part) != std::string::npos; }

// Two unit cubes meeting only at node (1,1,1), or only along the edge x = y = 1.
void two_cubes(Mesh& m, bool share_edge) {
  m.clear();
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) add_node(m, i + c, j + c, k + (share_edge ? 0 : c));
  // Node of cube c at (i,j,k): 8c + i + 2j + 4k. Merge cube 1's shared nodes into cube 0's.
  auto id = [&](int c, int i, int j, int k) -> uint32_t {
    if (c == 1 && i == 0 && j == 0 && share_edge) return uint32_t(3 + 4 * k);  // (1,1,k)
    if (c == 1 && i == 0 && j == 0 && k == 0) return 7u;                       // (1,1,1)
    return uint32_t(8 * c + i + 2 * j + 4 * k);
  };
  for (int c = 0; c < 2; ++c) {
    const uint32_t n[8] = {id(c, 0, 0, 0), id(c, 1, 0, 0), id(c, 1, 1, 0), id(c, 0, 1, 0),
                           id(c, 0, 0, 1), id(c, 1, 0, 1), id(c, 1, 1, 1), id(c, 0, 1, 1)};
    add_hex(m, n);
  }
}

}  // namespace

TEST_CASE("invalid meshes: each error has its status and names the element") {
  std::string msg;
  Stc s;
  SUBCASE("a hex repeating a node") {
    Mesh m;
    make_box(m, 2, 1, 1);
    m.hexes[HexId(1)].n[7] = m.hexes[HexId(1)].n[0];
    CHECK(build(m, s, &msg) == Status::repeated_node);
    CHECK(has(msg, "hex 2"));
  }
  SUBCASE("a node index out of range") {
    Mesh m;
    make_box(m, 1, 1, 1);
    m.hexes[HexId(0)].n[3] = NodeId(99);
    CHECK(build(m, s, &msg) == Status::index_out_of_range);
    CHECK(has(msg, "hex 1"));
  }
  SUBCASE("no hexes") {
    Mesh m;
    CHECK(build(m, s, &msg) == Status::empty_mesh);
  }
  SUBCASE("a face in three hexes") {
    Mesh m;
    make_box(m, 2, 1, 1);
    // A third hex on the face between hexes 1 and 2, laid out like hex 2 (its x- face is the
    // shared face) with four new nodes.
    Hex8 h = m.hexes[HexId(1)];
    for (int i : {1, 2, 5, 6}) {
      const Vec3 p = m.xyz[h.n[i]];
      h.n[i] = NodeId(static_cast<uint32_t>(m.xyz.size()));
      add_node(m, p.x + 5, p.y, p.z);
    }
    REQUIRE(m.hexes.push_back(h));
    CHECK(build(m, s, &msg) == Status::non_manifold_face);
    CHECK(has(msg, "three or more hexes: 1, 2 and 3"));
  }
  SUBCASE("an inverted hex (mixed orientation)") {
    Mesh m;
    make_box(m, 2, 1, 1);
    Hex8& h = m.hexes[HexId(1)];
    for (int i = 0; i < 4; ++i) {
      const NodeId t = h.n[i];
      h.n[i] = h.n[i + 4];
      h.n[i + 4] = t;
    }
    CHECK(build(m, s, &msg) == Status::inconsistent_orientation);
    CHECK(has(msg, "hexes 1 and 2"));
  }
  SUBCASE("a duplicated hex") {
    Mesh m;
    make_box(m, 1, 1, 1);
    const Hex8 h = m.hexes[HexId(0)];
    REQUIRE(m.hexes.push_back(h));
    CHECK(build(m, s, &msg) == Status::duplicate_element);
    CHECK(has(msg, "hexes 1 and 2"));
  }
  SUBCASE("two cubes touching at a node") {
    Mesh m;
    two_cubes(m, false);
    CHECK(build(m, s, &msg) == Status::non_manifold_vertex);
    INFO(msg);
    CHECK(has(msg, "node 8 "));
  }
  SUBCASE("two cubes touching along an edge") {
    Mesh m;
    two_cubes(m, true);
    CHECK(build(m, s, &msg) == Status::non_manifold_edge);
    CHECK(has(msg, "surface edge 4-8"));
  }
  INFO(msg);
  CHECK(s.num_hexes() == 0);  // a failed build leaves the STC empty
  CHECK(!s.dual_valid);
}

namespace {

struct Box {
  Mesh m;
  Stc s;
  explicit Box(uint32_t n) {
    make_box(m, n, n, n);
    Diag d;
    REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
  }
};

std::string checked(const Stc& s, uint32_t flags = 0) {
  Diag d;
  const Status st = check_stc(s, flags, d);
  return st == Status::ok ? std::string("ok") : std::string(d.message());
}

}  // namespace

TEST_CASE("corrupted STCs: check_stc names the broken invariant") {
  Box b(3);
  Stc& s = b.s;
  REQUIRE(checked(s) == "ok");
  const HalfFaceId hf = half_face(HexId(13), 5);  // centre hex, z+
  const HalfFaceId other = s.link[hf].half_face();
  SUBCASE("link symmetry") {
    s.link[hf] = Link::to(half_face(HexId(4), 0));
    const std::string m = checked(s);
    CHECK(has(m,
              "invariant 'link-symmetry' broken: half-face 84 (hex 14 face 6 z+) links to "
              "half-face 25 (hex 5 face 1 x-) which links to half-face 20 (hex 4 face 2 x+)"));
    Diag d;
    CHECK(build_dual(s, d) == Status::invalid_stc);
    CHECK(has(d.message(), "link-symmetry"));
  }
  SUBCASE("a dropped link") {
    s.link[hf] = Link::open();
    // Finished: the open side is the first thing wrong; partial: the partner's dangling link.
    CHECK(has(checked(s), "invariant 'no-open-link' broken: half-face 84 (hex 14 face 6 z+)"));
    CHECK(has(checked(s, kCheckPartial),
              "invariant 'link-symmetry' broken: half-face 137 (hex 23 face 5 z-) links to "
              "half-face 84 (hex 14 face 6 z+) which links to nothing (open)"));
    s.link[other] = Link::open();  // both sides open: fine while weaving, not when finished
    CHECK(has(checked(s), "invariant 'no-open-link' broken: half-face 84 (hex 14 face 6 z+)"));
    // The dual is stale (those 2-cells are now chains): the validator says so until rebuilt.
    CHECK(has(checked(s, kCheckPartial), "invariant 'two-cell-cycle' broken"));
    Diag d;
    REQUIRE(build_dual(s, d) == Status::ok);
    CHECK(checked(s, kCheckPartial) == "ok");
  }
  SUBCASE("swapped corners of a hex") {
    Hex8& h = s.hex_nodes[HexId(13)];
    const NodeId t = h.n[0];
    h.n[0] = h.n[1];
    h.n[1] = t;
    // The first side found in half-face order is hex 5's top, linked to hex 14's bottom.
    CHECK(has(checked(s), "invariant 'link-nodes' broken: half-face 30 (hex 5 face 6 z+)"));
    CHECK(has(checked(s), "half-face 83 (hex 14 face 5 z-)"));
  }
  SUBCASE("a quad link") {
    const QuadId q = s.link[half_face(HexId(0), 0)].quad();
    s.quad_link[q] = half_face(HexId(0), 2);
    CHECK(has(checked(s), "invariant 'quad-link-symmetry' broken"));
  }
  SUBCASE("a link to a removed hex") {
    s.hex_flags[HexId(14)] = 0;
    CHECK(has(checked(s), "invariant 'link-dead' broken"));
  }
  SUBCASE("stale dual: a hex's sheet") {
    s.dual.hex_sheet[3 * 13] = s.dual.hex_sheet[3 * 13 + 1];
    CHECK(has(checked(s), "invariant 'two-cell-sheet' broken"));
  }
  SUBCASE("stale dual: a chord flag") {
    s.dual.chord_flags[ChordId(0)] |= kChordBlind;
    CHECK(has(checked(s), "invariant 'chord-ends' broken: blind chord 1 does not close"));
  }
  SUBCASE("stale dual: a chord step") {
    ChordStep* st = s.dual.chord_steps.row(ChordId(4));
    const ChordStep t = st[0];
    st[0] = st[1];
    st[1] = t;
    CHECK(has(checked(s), "invariant 'chord-steps' broken"));
  }
  SUBCASE("stale dual: a loop's sheet") {
    s.dual.loop_sheet[LoopId(0)] = s.dual.loop_sheet[LoopId(1)];
    CHECK(has(checked(s), "invariant 'loop-sheet' broken: loop 1 should bound sheet"));
  }
  SUBCASE("stale dual: a sheet's Euler characteristic") {
    s.dual.sheet_euler[SheetId(2)] = 0;
    CHECK(has(checked(s), "invariant 'sheet-euler' broken: sheet 3"));
  }
  SUBCASE("stale dual: a 2-cell's nodes") {
    s.dual.edge_b[EdgeId(0)] = s.dual.edge_b[EdgeId(1)];
    CHECK(has(checked(s), "invariant 'two-cell-nodes' broken"));
  }
}

TEST_CASE("a partial STC: open links pass the partial check, not the full one") {
  // A 3^3 box whose top layer is removed as if not woven yet: the hexes below have open tops
  // (the front), the top surface quads are uncrossed whiskers.
  Box b(3);
  Stc& s = b.s;
  for (uint32_t h = 18; h < 27; ++h) {
    s.hex_flags[HexId(h)] = 0;
    for (uint32_t f = 0; f < 6; ++f) {
      const Link l = s.link[half_face(HexId(h), f)];
      if (l.is_quad())
        s.quad_link[l.quad()] = HalfFaceId::invalid();
      else if (l.is_half_face() && hex_of(l.half_face()).idx() < 18)
        s.link[l.half_face()] = Link::open();
      s.link[half_face(HexId(h), f)] = Link::open();
    }
  }
  Diag d;
  const Status st = build_dual(s, d);
  INFO(std::string(d.message()));
  REQUIRE(st == Status::ok);
  CHECK(checked(s, kCheckPartial) == "ok");
  CHECK(has(checked(s), "invariant 'no-open-link' broken"));
  CHECK(s.dual.num_open_faces == 9);
  size_t incomplete = 0, open_cells = 0;
  for (ChordId c : s.dual.chord_flags.ids())
    incomplete += (s.dual.chord_flags[c] & kChordIncomplete) != 0;
  for (EdgeId e : s.dual.edge_boundary.ids()) open_cells += s.dual.edge_boundary[e] == kTwoCellOpen;
  CHECK(incomplete == 9);   // the z chords end on the front
  CHECK(open_cells == 24);  // the 2-cells of the 24 edges of the 3 x 3 front
  // The removed hexes have no chords or sheets.
  CHECK(!s.dual.hex_chord[3 * 20].valid());
  CHECK(!s.dual.hex_sheet[3 * 20].valid());
}

TEST_CASE("random corruption never crashes the builder or the validator") {
  // Links, quad links, corners and flags overwritten with arbitrary values (in and out of
  // range): build_dual and check_stc must return a status, whatever it is.
  uint64_t seed = 12345;
  auto rnd = [&]() {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t(seed >> 33);
  };
  int failures = 0;
  for (int round = 0; round < 300; ++round) {
    Box b(2);
    Stc& s = b.s;
    const int edits = 1 + int(rnd() % 3);
    for (int k = 0; k < edits; ++k) {
      const uint32_t what = rnd() % 5;
      if (what == 0) {
        const uint32_t hf = rnd() % uint32_t(s.link.size());
        const uint32_t v = rnd() % 4 == 0 ? rnd() : rnd() % uint32_t(s.link.size() + 4);
        s.link[HalfFaceId(hf)] = rnd() % 3 == 0   ? Link::to(QuadId(v % 40))
                                 : rnd() % 5 == 0 ? Link::open()
                                                  : Link::to(HalfFaceId(v));
      } else if (what == 1) {
        s.quad_link[QuadId(rnd() % uint32_t(s.quad_link.size()))] = HalfFaceId(rnd() % 60);
      } else if (what == 2) {
        s.hex_nodes[HexId(rnd() % 8)].n[rnd() % 8] = NodeId(rnd() % 30);
      } else if (what == 3) {
        s.hex_flags[HexId(rnd() % 8)] = uint8_t(rnd() % 4);
      } else {
        s.quad_nodes[QuadId(rnd() % uint32_t(s.quad_nodes.size()))].n[rnd() % 4] =
            NodeId(rnd() % 40);
      }
    }
    Diag d;
    const Status c1 = check_stc(s, kCheckPartial, d);  // the stale dual against edited primal
    const Status st = build_dual(s, d);
    if (st == Status::ok) {
      Vec<HalfFaceId> faces;
      uint8_t kind;
      for (uint32_t h = 0; h < 8; ++h)
        for (uint32_t e = 0; e < 12; ++e) (void)two_cell_faces(s, HexId(h), e, faces, &kind);
      (void)build_two_cell_index(s, d);
    }
    const Status c2 = check_stc(s, d);
    failures += c1 != Status::ok || st != Status::ok || c2 != Status::ok;
  }
  CHECK(failures > 250);  // nearly every corruption is caught
}

TEST_CASE("Vec::push_back of one of its own elements survives the growth it causes") {
  // The weave-invariants test once appended s.hex_block[first] to s.hex_block at full capacity:
  // the reference pointed into the block that reserve() freed (ASan: heap-use-after-free).
  Vec<uint64_t> v;
  for (uint64_t i = 0; i < 8; ++i) REQUIRE(v.push_back(i * 1000003));
  for (int round = 0; round < 6; ++round) {
    const size_t n = v.size();
    for (size_t k = 0; k < n; ++k) REQUIRE(v.push_back(v[k]));  // grows at least once
    for (size_t k = 0; k < n; ++k) CHECK(v[n + k] == v[k]);
  }
  CHECK(v.size() == 8 * 64);
  CHECK(v[511] == 7 * 1000003);
}
