// Resolution steps the validator would refuse: on cube_coarse woven with
// WeaveOptions::avoid_folds = 1, a wedge's collapse would merge two nodes both joined to a third
// (one mesh edge on two 2-cells). collapse_wedge refuses it up front, and resolve_wedges, every
// step validated, ends wedge_stuck with the STC as it was, never invalid_stc; on an STC that is
// invalid already, every step is refused, undone and counted, and the call says so.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

bool contains(const char* text, const char* part) { return std::string(text).find(part) != std::string::npos; }

}  // namespace

// Release only for the cube: its weave (about 18 s of CPU in Release) would take many minutes in
// the ASan Debug suite. The box case below runs in both.
#ifdef NDEBUG
namespace {

// The closing `stc weave` would keep with avoid_folds = 1: every closing tested with the
// resolution (none resolves, so the first is kept). Woven once for the whole file (about 18 s
// of CPU in Release). False when ../shared is absent.
struct Woven {
  bool present = false;
  Stc s;
  WeaveReport wr;
  Status st = Status::ok;
  std::string message;
};

const Woven& cube_avoid_folds() {
  static Woven w;
  static bool done = false;
  if (done) return w;
  done = true;
  Mesh m;
  Diag d;
  if (read_obj(STC_SHARED_DIR "/surfaces/gmsh/cube_coarse.obj", m, d) != Status::ok) return w;
  w.present = true;
  ResolveOptions ro;
  ro.wedge.validate = true;
  WeaveOptions wo;
  wo.avoid_folds = 1;
  wo.resolve = &ro;
  w.st = weave(m, wo, w.s, w.wr, d);
  w.message = d.message();
  return w;
}

// The closing of cube_avoid_folds copied into s; false (the case is skipped) when ../shared is
// absent or the weave failed.
bool copy_cube_avoid_folds(Stc& s, Diag& d) {
  const Woven& w = cube_avoid_folds();
  if (!w.present || w.st != Status::ok) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent or the weave failed");
    return false;
  }
  StcSnapshot copy;
  REQUIRE_OK(copy.save(w.s, d));
  REQUIRE_OK(copy.restore(s, d));
  return true;
}

// Whether a live hex has a mesh edge a-b.
bool hex_has_edge(const Stc& s, HexId h, uint32_t a, uint32_t b) {
  if (!(s.hex_flags[h] & kHexAlive)) return false;
  for (int e = 0; e < hex::kEdges; ++e) {
    const uint32_t x = s.hex_nodes[h].n[hex::kEdgeCorners[e][0]].idx();
    const uint32_t y = s.hex_nodes[h].n[hex::kEdgeCorners[e][1]].idx();
    if ((x == a && y == b) || (x == b && y == a)) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("invalid steps: the weave's trials of cube_coarse (avoid_folds 1) do not resolve, and "
          "that does not fail the weave") {
  const Woven& w = cube_avoid_folds();
  if (!w.present) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent");
    return;
  }
  REQUIRE_MESSAGE(w.st == Status::ok, w.message);
  CHECK(w.wr.hexes == 289);
  CHECK(w.wr.wedges == 4);
  // Every tested closing's resolution failed (before the fix, with invalid_stc): the first
  // closing is kept as one whose wedges do not resolve.
  CHECK(w.wr.closings_tested >= 1);
  CHECK(w.wr.closings_resolved == 0);
  CHECK(w.wr.closing_kinds[3] == 1);
  Diag d;
  CHECK(check_wedge_state(w.s, d) == Status::ok);
}

TEST_CASE("invalid steps: collapse_wedge refuses a merge that would put a mesh edge on two "
          "2-cells, naming the hexes") {
  Stc s;
  Diag d;
  if (!copy_cube_avoid_folds(s, d)) return;
  Vec<Wedge> ws;
  REQUIRE_OK(find_wedges(s, ws, d));
  REQUIRE(ws.size() == 4);
  REQUIRE(ws[0].hex.idx() + 1 == 286);
  const Wedge wd = ws[0];
  uint8_t zc[4], yc[4];
  wedge_corners(wd, zc, yc);
  const uint32_t y0 = s.hex_nodes[wd.hex].n[yc[0]].idx(), y2 = s.hex_nodes[wd.hex].n[yc[2]].idx();
  // The base diagonal the collapse merges, 86-197 (1-based), and node 78, joined to 86 in hex
  // 263 and to 197 in hex 287 (the wedge at 287: 78 is on its base face), off the faces a-b and
  // c-d the collapse glues (apex 127; y1, y3: 193, 194).
  CHECK(y0 + 1 == 86);
  CHECK(y2 + 1 == 197);
  CHECK(wd.apex.idx() + 1 == 127);
  CHECK(hex_has_edge(s, HexId(262), 77, y0));
  CHECK(hex_has_edge(s, HexId(286), 77, y2));
  CHECK_FALSE(hex_has_edge(s, wd.hex, 77, y0));
  WedgeOptions o;
  StepValidator v;
  o.on_step = &StepValidator::on_step;
  o.user = &v;
  WedgeStep st;
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  CHECK(collapse_wedge(s, wd, o, st, d) == Status::invalid_argument);
  CHECK_MESSAGE(contains(d.message(), "collapse_wedge at hex 286"), d.message());
  CHECK_MESSAGE(contains(d.message(), "mesh edges 78-86 (hex 263) and 78-197 (hex 287)"), d.message());
  CHECK_MESSAGE(contains(d.message(), "two 2-cells"), d.message());
  CHECK(snap.same_as(s));
  CHECK(v.steps == 0);
  // The wedge's resolution by collapse meets the same refusal at its first step.
  ResolveReport rr;
  CHECK(collapse_to_surface(s, wd, o, rr, d) == Status::invalid_argument);
  CHECK(rr.steps == 0);
  CHECK(snap.same_as(s));
  CHECK(v.errors.empty());
}

TEST_CASE("invalid steps: resolve_wedges on cube_coarse (avoid_folds 1) ends wedge_stuck, every "
          "step validated, the STC as it was") {
  Stc s;
  Diag d;
  if (!copy_cube_avoid_folds(s, d)) return;
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  ResolveOptions ro;
  StepValidator v;
  ro.wedge.validate = true;
  ro.wedge.on_step = &StepValidator::on_step;
  ro.wedge.user = &v;
  ResolutionReport r;
  const Status st = resolve_wedges(s, ro, r, d);
  // Before: invalid_stc ("collapse_wedge (step 1) undone: invariant 'two-cell-distinct'
  // broken: the mesh edge 78-86 is on two 2-cells"). Now the first wedge's collapse is refused
  // up front, and so are the knot search's two knot collapses that the validator refused
  // ('hex-corners-distinct': hex 268 has node 60 at two corners): no step is left for the
  // validator to refuse.
  CHECK_MESSAGE(st == Status::wedge_stuck, d.message());
  CHECK_MESSAGE(contains(d.message(), "resolving the wedge at hex 286"), d.message());
  CHECK_MESSAGE(contains(d.message(), "two 2-cells"), d.message());
  CHECK(r.searched);
  CHECK(r.search_trials == 692);
  CHECK(r.invalid_steps_undone == 0);
  CHECK(r.invalid_finishes == 0);
  CHECK(r.wedges == 4);
  CHECK(v.steps > 0);
  for (const std::string& e : v.errors) FAIL_CHECK(e);
  CHECK(snap.same_as(s));
  CHECK(check_wedge_state(s, d) == Status::ok);
}

#endif  // NDEBUG

TEST_CASE("invalid steps: on an STC that is invalid already, every step is refused and undone, "
          "and the call names the invariant") {
  // One wedge (the top quad of hex (1,1,3) of the 4x4x4 box collapsed), then a face between
  // hexes (3,3,0) and (3,3,1) opened: their chord ends inside at no wedge.
  Stc s;
  box_one_wedge(s);
  Diag d;
  const HalfFaceId up = half_face(HexId(box_hex(3, 3, 0)), 5);
  REQUIRE(s.link[up].is_half_face());
  REQUIRE(hex_of(s.link[up].half_face()).idx() == box_hex(3, 3, 1));
  s.link[s.link[up].half_face()] = Link::open();
  s.link[up] = Link::open();
  REQUIRE_OK(build_wedge_dual(s, d));
  CHECK(check_wedge_state(s, d) == Status::invalid_stc);
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  ResolveOptions ro;
  StepValidator v;
  ro.wedge.on_step = &StepValidator::on_step;
  ro.wedge.user = &v;
  ResolutionReport r;
  CHECK(resolve_wedges(s, ro, r, d) == Status::invalid_stc);
  CHECK_MESSAGE(contains(d.message(), "the STC given to the wedge resolution is invalid"), d.message());
  CHECK_MESSAGE(contains(d.message(), "hex 16 face 6 (z+) is open"), d.message());
  // One at a time: three drive directions twice (then with doublets) and the collapse; then the
  // knot search's 24 trials: each refused by the validator and undone.
  CHECK(r.invalid_steps_undone == 31);
  CHECK(r.search_trials == 24);
  CHECK(r.invalid_finishes == 0);
  CHECK(v.steps == 0);  // no step passed the validator
  CHECK(snap.same_as(s));
}
