// reweave_cavity (stc/wedge/cavity.h): a cavity around the wedges grown until its boundary is a
// quad sphere, woven on its own and spliced in: on two wedges in the 4x4x4 box, and on the gmsh
// knots no local move resolves (cube_coarse, sphere_coarse: what each try finds).
#include <doctest/doctest.h>

#include <string>

#include "stc/check/check.h"
#include "stc/wedge/cavity.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

std::string tries_text(const CavityReport& r) {
  std::string out;
  for (uint32_t k = 0; k < r.tries; ++k) {
    const CavityTry& t = r.tried[k];
    out += "ring " + std::to_string(t.ring) + ": " + std::to_string(t.hexes) + " hexes, " +
           std::to_string(t.quads) + " quads, " + std::to_string(t.grows) + " grows, plain weave " +
           std::to_string(t.plain_hexes) + " hexes " + std::to_string(t.plain_wedges) +
           " wedges (" + status_name(t.plain_resolve) + "), weave " + status_name(t.weave) + " (" +
           std::to_string(t.weave_hexes) + " hexes, " + std::to_string(t.weave_wedges) +
           " wedges, " + std::to_string(t.closings_tested) + " closings tested): " + t.why + "\n";
  }
  return out;
}

// The surface quads are those of the snapshot, in its order, corner by corner at the same
// coordinates exactly (compaction renumbers the box's nodes: its surface nodes are not first).
void check_surface_kept(const Stc& s, const StcSnapshot& before) {
  const IdVec<QuadId, Quad4>& q0 = before.quad_nodes();
  REQUIRE(s.quad_nodes.size() == q0.size());
  for (QuadId q : q0.ids())
    for (int i = 0; i < 4; ++i) {
      const Vec3 a = s.node_xyz[s.quad_nodes[q].n[i]], b = before.node_xyz()[q0[q].n[i]];
      REQUIRE((a.x == b.x && a.y == b.y && a.z == b.z));
    }
}

// The 4x4x4 box with the face above hex (1,1,1) collapsed, the collapse's every step
// validated: two wedges at the collapsed interior face.
void box_with_two_wedges(Stc& s, Diag& d) {
  build_box(s);
  WedgeOptions o;
  StepValidator v;
  o.on_step = &StepValidator::on_step;
  o.user = &v;
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 1)), 5), 0, o, st, d));
  REQUIRE(v.errors.empty());
  REQUIRE(count_wedge_hexes(s) == 2);
}

}  // namespace

TEST_CASE("reweave_cavity: two wedges of a collapsed interior face in the 4x4x4 box") {
  Stc s;
  Diag d;
  box_with_two_wedges(s, d);
  REQUIRE_OK(check_wedge_state(s, d));
  StcSnapshot before;
  REQUIRE_OK(before.save(s, d));
  CavityReport r;
  const Status cs = reweave_cavity(s, CavityOptions(), r, d);
  MESSAGE(tries_text(r));
  REQUIRE_OK(cs);
  // The two wedges' boundary: 10 quads of two components (the collapsed face's edge 57-62 in
  // four quads); the ring of that edge makes a cavity of 14 hexes bounded by 38 quads, which
  // the weave fills with 14 hexes and no wedge.
  CHECK(r.wedges == 2);
  CHECK(r.seed_quads == 10);
  CHECK(r.seed_doublets == 0);
  CHECK(r.tries == 1);
  CHECK(r.ring == 0);
  CHECK(r.tried[0].grows == 1);
  CHECK(r.boundary_quads == 38);
  CHECK(r.surface_quads == 8);
  CHECK(r.hexes_removed == 14);
  CHECK(r.hexes_added == 14);
  CHECK(r.tried[0].plain_wedges == 0);
  CHECK(r.tried[0].weave_hexes == 14);
  CHECK(count_live_hexes(s) == 64);
  const geom::MeshCheckReport mr = check_resolved(s);
  CHECK(mr.hexes == 64);
  CHECK(mr.boundary_quads == 96);
  check_surface_kept(s, before);
  // The hexes' boundary is the input surface, matched by coordinates.
  Mesh hm, surf;
  REQUIRE_OK(stc_to_mesh(s, nullptr, hm, d));
  REQUIRE(surf.xyz.copy_from(before.node_xyz()));
  REQUIRE(surf.quads.copy_from(before.quad_nodes()));
  geom::MeshCheckReport sr;
  REQUIRE_OK(geom::check_hex_mesh(hm, &surf, sr, d));
  CHECK_MESSAGE(sr.valid, sr.message);
  CHECK(sr.input_quads_missing == 0);
  CHECK(sr.extra_boundary_quads == 0);
}

TEST_CASE("reweave_cavity: CavityOptions::total is a deadline: one passed before the call stops it with no try, s unchanged") {
  // The 4x4x4 box's cavity re-weaves in one try of a few milliseconds; a limit of 50 ms started
  // earlier and passed (waited for, whatever the load) leaves nothing to the tries, where a
  // relative limit of the same 50 ms, started by the call, would have been enough.
  for (int cpu = 0; cpu < 2; ++cpu) {
    CAPTURE(cpu);
    Stc s;
    Diag d;
    box_with_two_wedges(s, d);
    StcSnapshot before;
    REQUIRE_OK(before.save(s, d));
    const uint32_t hexes = count_live_hexes(s);
    CavityOptions co;
    co.total = cpu ? TimeLimit(0, 0.05) : TimeLimit(0.05, 0);
    volatile double x = 0;
    while (co.total.reached() == TimeLimit::none) x = x + 1;
    CavityReport r;
    CHECK(reweave_cavity(s, co, r, d) == Status::limit_exceeded);
    CHECK(std::string(d.message()) == std::string(cpu ? "CPU time limit of 0.05 s" : "time limit of 0.05 s") +
                                          " reached after 0 tries of re-weaving a cavity");
    CHECK(r.tries == 0);
    CHECK(r.wedges == 2);
    CHECK(count_wedge_hexes(s) == 2);
    CHECK(count_live_hexes(s) == hexes);
    check_surface_kept(s, before);
    REQUIRE_OK(check_wedge_state(s, d));
    // A deadline far away: the one try, as without limits.
    co.total = TimeLimit(1000, 1000);
    REQUIRE_OK(reweave_cavity(s, co, r, d));
    CHECK(r.tries == 1);
    CHECK(r.hexes_added == 14);
    CHECK(count_wedge_hexes(s) == 0);
    CHECK(count_live_hexes(s) == 64);
  }
}

// Release only: each case weaves a gmsh surface (the ASan Debug suite is about 50x slower).
#ifdef NDEBUG
TEST_CASE("reweave_cavity: cube_coarse's knot re-woven in a cavity forms a knot again") {
  Stc s;
  if (!weave_cube_coarse(s)) return;
  Diag d;
  REQUIRE(count_live_hexes(s) == 217);
  REQUIRE(count_wedge_hexes(s) == 4);
  REQUIRE_OK(check_wedge_state(s, d));
  StcSnapshot before;
  REQUIRE_OK(before.save(s, d));
  CavityOptions co;
  co.max_rings = 0;  // rings 1-3: cavities of 199, 207, 217 hexes, about 2 CPU minutes more
  CavityReport r;
  const Status st = reweave_cavity(s, co, r, d);
  MESSAGE(tries_text(r));
  MESSAGE(std::string(d.message()));
  CHECK(st == Status::unsupported);
  CHECK(before.same_as(s));
  // The four wedges' ball: six faces, three valence-2 nodes. The smallest boundary the weave
  // takes grown from it holds 201 of the 217 hexes (41 star and edge-ring growths: on the way
  // the boundary touches itself along edges, in four quads), bounded by 150 quads; its weave
  // closes with 220 hexes and four wedges again, which no resolution keeping the cavity's
  // surface removes, and so do the closings the weave tests.
  CHECK(r.seed_quads == 6);
  CHECK(r.seed_doublets == 3);
  REQUIRE(r.tries == 1);
  const CavityTry& t = r.tried[0];
  CHECK(t.clean);
  CHECK(t.hexes == 201);
  CHECK(t.quads == 150);
  CHECK(t.grows == 41);
  CHECK(t.plain_hexes == 220);
  CHECK(t.plain_wedges == 4);
  CHECK(t.plain_resolve == Status::unsupported);
  CHECK(t.weave == Status::ok);
  CHECK(t.weave_wedges == 4);
  CHECK(t.closings_tested == 4);
  CHECK(t.closing_kinds[3] == 1);
  CHECK(t.resolve != Status::ok);
  CHECK(!t.accepted);
}

TEST_CASE("reweave_cavity: sphere_coarse's knot has no clean cavity within 300 hexes") {
  Stc s;
  if (!weave_sphere_coarse(s)) return;
  Diag d;
  REQUIRE(count_live_hexes(s) == 943);
  REQUIRE(count_wedge_hexes(s) == 4);
  StcSnapshot before;
  REQUIRE_OK(before.save(s, d));
  CavityReport r;
  const Status st = reweave_cavity(s, CavityOptions(), r, d);
  MESSAGE(tries_text(r));
  CHECK(st == Status::unsupported);
  CHECK(before.same_as(s));
  // The ball of four faces with two valence-2 nodes; every ring's growth passes 300 hexes with
  // the boundary still touching itself along edges (a clean boundary first appears at 747 hexes,
  // 490 quads, whose weave did not close in 10 s).
  CHECK(r.seed_quads == 4);
  CHECK(r.seed_doublets == 2);
  CHECK(r.tries == 4);
  for (uint32_t k = 0; k < r.tries; ++k) {
    CHECK(!r.tried[k].clean);
    CHECK(r.tried[k].hexes > 300);
  }
}
#endif
