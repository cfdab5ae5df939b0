// Two wedges meeting out of line (issue 5): wedges on one chord of two hexes whose folds cross
// (their apexes lie over the two diagonals of the shared base face), made in a 4x4x4 box by two
// interior face collapses, resolved by collapsing the pair at once; every step validated.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/geom/mesh_check.h"
#include "stc/wedge/wedge.h"
#include "support/box.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

// Every step: check_wedge_state (or check_stc once no wedge is left), from the test itself.
struct Validator {
  int steps = 0, pair_steps = 0;
  std::vector<std::string> errors;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Validator* v = static_cast<Validator*>(u);
    wedgetest::validate_step(s, st, v->errors);
    if (st.op == WedgeOp::collapse_wedge && st.second.hex.valid()) ++v->pair_steps;
    ++v->steps;
  }
};

// The column (1,1,*) of a 4x4x4 box: the face between k = 0 and 1 collapsed along diagonal 0,
// the face between k = 2 and 3 along diagonal 1. Hexes (1,1,1) and (1,1,2) are then wedges on
// the chord of length two between those faces, sharing their base face, with crossed folds;
// (1,1,0) and (1,1,3) are wedges whose base chords end on the bottom and top surface.
void crossed_pair(Stc& s) {
  Mesh m;
  REQUIRE(testmesh::make_box(m, 4, 4, 4));
  Diag d;
  REQUIRE_OK(build_stc_from_hexes(m, s, d));
  WedgeOptions o;
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 0)), 5), 0, o, st, d));
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 2)), 5), 1, o, st, d));
  REQUIRE(count_wedge_hexes(s) == 4);
  REQUIRE_OK(check_wedge_state(s, d));
}

Wedge wedge_of(const Stc& s, HexId h) {
  Vec<Wedge> ws;
  Diag d;
  REQUIRE_OK(find_wedges(s, ws, d));
  for (const Wedge& w : ws)
    if (w.hex == h) return w;
  FAIL("no wedge at hex " << h.idx() + 1);
  return Wedge{};
}

}  // namespace

TEST_CASE("wedge pairs: the crossed pair is collapsed in one step without touching the surface") {
  Stc s;
  crossed_pair(s);
  const Wedge w1 = wedge_of(s, HexId(box_hex(1, 1, 1)));
  const Wedge w2 = wedge_of(s, HexId(box_hex(1, 1, 2)));
  // The configuration: one chord, shared base face, apexes over the two diagonals.
  REQUIRE(s.link[half_face(w1.hex, w1.base_face)] == Link::to(half_face(w2.hex, w2.base_face)));
  uint8_t zc1[4], yc1[4], zc2[4], yc2[4];
  wedge_corners(w1, zc1, yc1);
  wedge_corners(w2, zc2, yc2);
  const Hex8& h1 = s.hex_nodes[w1.hex];
  const Hex8& h2 = s.hex_nodes[w2.hex];
  const NodeId p1 = h1.n[yc1[1]], p3 = h1.n[yc1[3]];
  CHECK(((h2.n[yc2[0]] == p1 && h2.n[yc2[2]] == p3) || (h2.n[yc2[0]] == p3 && h2.n[yc2[2]] == p1)));
  const NodeId p0 = h1.n[yc1[0]], p2 = h1.n[yc1[2]];

  StcSnapshot before;
  Diag d;
  REQUIRE_OK(before.save(s, d));
  const uint32_t quads = static_cast<uint32_t>(s.quad_nodes.size());
  std::vector<Quad4> quad_nodes(s.quad_nodes.data(), s.quad_nodes.data() + quads);
  Validator v;
  WedgeOptions o;
  o.on_step = &Validator::on_step;
  o.user = &v;
  WedgeStep st;
  REQUIRE_OK(collapse_wedge(s, w1, o, st, d));
  CHECK(v.errors.empty());
  CHECK(v.steps == 1);
  CHECK(st.resolved);
  CHECK(st.second.hex == w2.hex);
  CHECK(st.loop_case == LoopCase::none);
  CHECK(st.hexes == 62);
  CHECK(st.wedges == 2);
  CHECK(count_live_hexes(s) == 62);
  // Both diagonals of the shared face merged, and nothing else: p0 and p1 are what is left.
  uint32_t uses[4] = {};
  for (HexId h : s.hex_nodes.ids()) {
    if (!(s.hex_flags[h] & kHexAlive)) continue;
    for (int i = 0; i < 8; ++i) {
      uses[0] += s.hex_nodes[h].n[i] == p0;
      uses[1] += s.hex_nodes[h].n[i] == p1;
      uses[2] += s.hex_nodes[h].n[i] == p2;
      uses[3] += s.hex_nodes[h].n[i] == p3;
    }
  }
  // Each of the four interior nodes of the box had 8 hexes, two of them the pair's: the kept
  // nodes have the 2 x 6 others.
  CHECK(uses[0] == 12);
  CHECK(uses[1] == 12);
  CHECK(uses[2] == 0);
  CHECK(uses[3] == 0);
  // The surface is untouched.
  REQUIRE(s.quad_nodes.size() == quads);
  for (uint32_t q = 0; q < quads; ++q)
    for (int i = 0; i < 4; ++i) CHECK(s.quad_nodes[QuadId(q)].n[i] == quad_nodes[q].n[i]);
  Degree2Count dc;
  REQUIRE_OK(count_degree2(s, dc, d));
  printf("crossed pair collapsed: %u hexes, %u wedges, %u sheets, %u degree-2 2-cells\n", st.hexes,
         st.wedges, st.sheets, dc.two_cells);
  CHECK(dc.two_cells == st.degree2);
  // Collapsing from the other wedge of the pair is the same operation seen from the other side.
  Stc t;
  crossed_pair(t);
  WedgeStep st2;
  REQUIRE_OK(collapse_wedge(t, wedge_of(t, w2.hex), o, st2, d));
  CHECK(st2.resolved);
  CHECK(st2.second.hex == w1.hex);
  CHECK(st2.hexes == 62);
  CHECK(st2.degree2 == st.degree2);
  CHECK(v.errors.empty());
}

TEST_CASE("wedge pairs: resolve_wedges finishes a box holding a crossed pair") {
  for (int strategy = 0; strategy < 2; ++strategy) {
    Stc s;
    crossed_pair(s);
    Validator v;
    ResolveOptions o;
    o.strategy = strategy ? ResolveStrategy::drive_then_collapse : ResolveStrategy::collapse_only;
    o.wedge.on_step = &Validator::on_step;
    o.wedge.user = &v;
    ResolutionReport r;
    Diag d;
    REQUIRE_OK(resolve_wedges(s, o, r, d));
    printf("%s: wedges %u collapsed %u driven %u met %u steps %u hexes %+d degree-2 %u/%u "
           "boundary -%u +%u, %u pillows, %u hexes (%d validated steps, %d pair steps)\n",
           resolve_strategy_name(o.strategy), r.wedges, r.collapsed, r.driven, r.met, r.steps,
           r.hexes_delta, r.degree2_found, r.degree2_removed, r.quads_removed, r.quads_added,
           r.pillows, count_live_hexes(s), v.steps, v.pair_steps);
    CHECK(v.errors.empty());
    CHECK(r.wedges == 4);
    CHECK(r.collapsed + r.driven + r.met == 4);  // a met pair counts in both
    CHECK(r.degree2_found == r.degree2_removed);
    CHECK(r.changes.size() == r.quads_removed + r.quads_added);
    if (strategy == 0) {
      CHECK(r.met == 1);
      CHECK(v.pair_steps == 1);
      CHECK(r.driven == 0);
      // The chord (1,1,*) of four hexes went; degree-2 pillows add hexes back.
      CHECK(r.quads_collapsed == 2);
      CHECK(r.hexes_delta == -4);
      // Two face digons around the merged edge of the shared face, pillowed in pairs.
      CHECK(r.pillows == 2);
      CHECK(count_live_hexes(s) == 80);
    }
    const geom::MeshCheckReport m = check_resolved(s);
    CHECK(m.hexes == count_live_hexes(s));
    CHECK(m.boundary_quads == s.quad_nodes.size());
  }
}
