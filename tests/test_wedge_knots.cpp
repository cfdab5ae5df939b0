// Knots of wedges (issue 5): plantri first closings whose wedges are glued to each other, which the
// one-at-a-time resolution cannot resolve, resolved by the knot search (resolve_wedges) and by the
// collapse of a wedge pair; every step validated, the results strict STCs and valid hex meshes.
#include <doctest/doctest.h>

#include <cstring>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

const std::string kPlantri = STC_SHARED_DIR "/surfaces/plantri/";

// The weave's first closing (no closing tests), wedges in place.
bool weave_first(const char* name, Stc& s, WeaveReport& wr) {
  Mesh m;
  Diag d;
  if (read_obj((kPlantri + name).c_str(), m, d) != Status::ok) return false;
  WeaveOptions plain;
  REQUIRE_OK(weave(m, plain, s, wr, d));
  return true;
}

// Every step, from the test: check_wedge_state while wedges are left, check_stc after.
struct Validator {
  int steps = 0, pairs = 0, pillows = 0;
  std::vector<std::string> errors;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Validator* v = static_cast<Validator*>(u);
    validate_step(s, st, v->errors);
    ++v->steps;
    if (st.op == WedgeOp::pillow) ++v->pillows;
  }
};

bool same_core(const Stc& a, const Stc& b) {
  if (a.hex_nodes.size() != b.hex_nodes.size() || a.node_xyz.size() != b.node_xyz.size() ||
      a.quad_nodes.size() != b.quad_nodes.size())
    return false;
  return memcmp(a.hex_nodes.data(), b.hex_nodes.data(), a.hex_nodes.size() * sizeof(Hex8)) == 0 &&
         memcmp(a.node_xyz.data(), b.node_xyz.data(), a.node_xyz.size() * sizeof(Vec3)) == 0 &&
         memcmp(a.quad_nodes.data(), b.quad_nodes.data(), a.quad_nodes.size() * sizeof(Quad4)) == 0;
}

Wedge wedge_at(const Stc& s, uint32_t hex) {
  Vec<Wedge> ws;
  Diag d;
  REQUIRE_OK(find_wedges(s, ws, d));
  for (const Wedge& w : ws)
    if (w.hex == HexId(hex)) return w;
  FAIL("no wedge at hex " << hex + 1);
  return Wedge{};
}

}  // namespace

TEST_CASE("knots: the one-at-a-time pass fails on a knot of four wedges in five hexes") {
  Stc s;
  WeaveReport wr;
  if (!weave_first("c3_F10_00000.obj", s, wr)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  CHECK(wr.wedges == 4);
  CHECK(count_live_hexes(s) == 5);
  StcSnapshot snap;
  Diag d;
  REQUIRE_OK(snap.save(s, d));
  ResolveOptions o;
  o.search_trials = 0;
  ResolutionReport r;
  const Status st = resolve_wedges(s, o, r, d);
  CHECK(st == Status::wedge_stuck);
  CHECK_MESSAGE(std::string(d.message()).find("would be glued to itself") != std::string::npos,
                d.message());
  CHECK_FALSE(r.searched);
  CHECK(snap.same_as(s));

  // A bound too small for the search: the same failure, the STC as it was.
  o.search_trials = 8;
  const Status st2 = resolve_wedges(s, o, r, d);
  CHECK(st2 == Status::wedge_stuck);
  CHECK(r.searched);
  CHECK(r.search_trials == 8);
  CHECK_MESSAGE(std::string(d.message()).find("no knot search path resolves in 8 trials") !=
                    std::string::npos, d.message());
  CHECK(snap.same_as(s));
}

TEST_CASE("knots: the knot search resolves a first closing of c3_F10_00000, every step validated") {
  Stc s;
  WeaveReport wr;
  if (!weave_first("c3_F10_00000.obj", s, wr)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  Validator v;
  ResolveOptions o;
  o.wedge.on_step = &Validator::on_step;
  o.wedge.user = &v;
  ResolutionReport r;
  Diag d;
  REQUIRE_OK(resolve_wedges(s, o, r, d));
  CHECK(v.errors.empty());
  CHECK(v.steps > 4);  // the steps tried, those undone included, each validated
  CHECK(r.searched);
  CHECK(r.search_trials > 0);
  CHECK(r.search_trials <= o.search_trials);
  // The path: two blades opened on the surface, the glued pair collapsed at once, the wedge it
  // left collapsed to the surface.
  CHECK(r.wedges == 4);
  CHECK(r.driven == 2);
  CHECK(r.collapsed == 2);
  CHECK(r.met == 0);
  CHECK(r.collapsed + r.driven + r.met == r.wedges);
  CHECK(r.quads_opened == 2);
  CHECK(r.pillows_before == 0);
  CHECK(count_live_hexes(s) == 2);
  CHECK_FALSE(r.changes.empty());
  const geom::MeshCheckReport mc = check_resolved(s);
  CHECK(mc.hexes == 2);
}

TEST_CASE("knots: the glued pair of c3_F10_00000 collapses at once; alone, either glues the other") {
  Stc s;
  WeaveReport wr;
  if (!weave_first("c3_F10_00000.obj", s, wr)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  Diag d;
  WedgeOptions o;
  std::vector<std::string> errors;
  // The two wedges whose blades are on the surface open first (hexes 3 and 2).
  for (uint32_t h : {2u, 1u}) {
    WedgeStep st;
    REQUIRE_OK(open_face(s, wedge_at(s, h), o, st, d));
    CHECK(st.resolved);
    validate_step(s, st, errors);
  }
  REQUIRE(count_wedge_hexes(s) == 2);
  const Wedge w4 = wedge_at(s, 3), w5 = wedge_at(s, 4);
  // Each lies across two faces of the other: a collapse of one alone folds the other.
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  WedgeStep st;
  CHECK(collapse_wedge(s, w4, o, st, d) == Status::invalid_argument);
  CHECK_MESSAGE(std::string(d.message()).find("hex 5 would be glued to itself") != std::string::npos,
                d.message());
  CHECK(collapse_wedge(s, w5, o, st, d) == Status::invalid_argument);
  CHECK_MESSAGE(std::string(d.message()).find("hex 4 would be glued to itself") != std::string::npos,
                d.message());
  CHECK(snap.same_as(s));
  // Together: both go; w4's base was a surface quad (collapsed), w5's base chord goes on into
  // hex 3, the next wedge.
  const size_t quads = s.quad_nodes.size();
  REQUIRE_OK(collapse_wedge_pair(s, w4, w5, o, st, d));
  validate_step(s, st, errors);
  CHECK_FALSE(st.resolved);
  CHECK(st.next.hex == HexId(2));
  CHECK_FALSE(st.second.hex.valid());
  CHECK(st.loop_case != LoopCase::none);
  CHECK(count_wedge_hexes(s) == 1);
  CHECK(count_live_hexes(s) == 3);
  CHECK(s.quad_nodes.size() == quads - 1);
  // The wedge left collapses to the surface.
  ResolveReport rr;
  REQUIRE_OK(collapse_to_surface(s, st.next, o, rr, d));
  CHECK(rr.resolved);
  CHECK(rr.steps == 1);
  CHECK(errors.empty());
  REQUIRE_OK(compact_stc(s, d));
  const geom::MeshCheckReport mc = check_resolved(s);
  CHECK(mc.hexes == 2);
  // A pair that is not glued that way is refused, changing nothing.
  Stc t;
  WeaveReport wt;
  REQUIRE(weave_first("c3_F10_00000.obj", t, wt));
  StcSnapshot tsnap;
  REQUIRE_OK(tsnap.save(t, d));
  CHECK(collapse_wedge_pair(t, wedge_at(t, 1), wedge_at(t, 2), o, st, d) != Status::ok);
  CHECK(tsnap.same_as(t));
}

TEST_CASE("knots: more knots resolved by the search, and the same result every time") {
  struct Case {
    const char* name;
    uint32_t wedges, hexes_before, hexes_after;
  };
  // First closings that no one-at-a-time order resolves.
  const Case cases[] = {{"c3_F10_00000.obj", 4, 5, 2},
                        {"c3_F12_00003.obj", 4, 5, 3},
                        {"c3_F12_00009.obj", 4, 6, 2}};
  for (const Case& c : cases) {
    CAPTURE(c.name);
    Stc s;
    WeaveReport wr;
    if (!weave_first(c.name, s, wr)) {
      MESSAGE("skipped: ../shared/surfaces/plantri is absent");
      return;
    }
    CHECK(wr.wedges == c.wedges);
    CHECK(count_live_hexes(s) == c.hexes_before);
    Stc s2;
    WeaveReport wr2;
    REQUIRE(weave_first(c.name, s2, wr2));
    Diag d;
    ResolveOptions once;
    once.search_trials = 0;
    ResolutionReport r0;
    {
      StcSnapshot snap;
      REQUIRE_OK(snap.save(s, d));
      CHECK(resolve_wedges(s, once, r0, d) != Status::ok);
      CHECK(snap.same_as(s));
    }
    Validator v;
    ResolveOptions o;
    o.wedge.on_step = &Validator::on_step;
    o.wedge.user = &v;
    ResolutionReport r1, r2;
    REQUIRE_OK(resolve_wedges(s, o, r1, d));
    CHECK(v.errors.empty());
    REQUIRE_OK(resolve_wedges(s2, o, r2, d));
    CHECK(v.errors.empty());
    CHECK(r1.searched);
    CHECK(r1.collapsed + r1.driven + r1.met == c.wedges);
    CHECK(count_live_hexes(s) == c.hexes_after);
    check_resolved(s);
    // Deterministic: bit for bit, with the same trials.
    CHECK(same_core(s, s2));
    CHECK(r1.search_trials == r2.search_trials);
    CHECK(r1.steps == r2.steps);
    CHECK(r1.changes.size() == r2.changes.size());
  }
}
