// The two plantri surfaces whose wedges did not resolve (issue 5): c3_F08_00000 (two wedges glued
// side to side under the surface, each collapse alone leaving a node of surface valence two) and
// c3_F14_00000 (a knot of four wedges, a refused collapse reported as the final answer).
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

using Validator = wedgetest::StepValidator;

bool read_plantri(const char* name, Mesh& m) {
  Diag d;
  return read_obj((kPlantri + name).c_str(), m, d) == Status::ok;
}

// What `stc weave` does: the weave tests closings with these resolve options, then the wedges of
// the closing it kept are resolved, here with every step validated.
void weave_and_resolve(const char* name, Stc& s, ResolutionReport& r, Validator& v) {
  Mesh m;
  REQUIRE(read_plantri(name, m));
  Diag d;
  ResolveOptions ro;
  WeaveOptions wo;
  wo.resolve = &ro;
  WeaveReport wr;
  REQUIRE_OK(weave(m, wo, s, wr, d));
  CHECK(wr.wedges > 0);
  CHECK(wr.closings_resolved > 0);
  ResolveOptions ro2 = ro;
  ro2.wedge.on_step = &Validator::on_step;
  ro2.wedge.user = &v;
  REQUIRE_OK(resolve_wedges(s, ro2, r, d));
  CHECK(v.errors.empty());
  CHECK(v.steps > 0);
  CHECK(r.collapsed + r.driven + r.met == r.wedges);
}

// Wedge-free, no degree-2 2-cell and no face digon, strictly valid, a valid hex mesh (hexcheck's
// checks) that is a ball.
void check_finished(const Stc& s) {
  Diag d;
  Degree2Count dc;
  REQUIRE_OK(count_degree2(s, dc, d, true));
  CHECK(dc.two_cells == 0);
  CHECK(dc.hex_pairs == 0);
  CHECK(dc.face_digons == 0);
  check_resolved(s);
}

}  // namespace

TEST_CASE("plantri hard: c3_F08_00000's two wedges each leave a surface doublet alone and go together") {
  Mesh m;
  if (!read_plantri("c3_F08_00000.obj", m)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  // The first closing: a layer of eight hexes on the surface around one hex, two of the layer
  // folded into wedges glued to each other across one side face, their bases surface quads.
  Stc s;
  WeaveReport wr;
  Diag d;
  REQUIRE_OK(weave(m, WeaveOptions(), s, wr, d));
  REQUIRE(count_live_hexes(s) == 9);
  Vec<Wedge> ws;
  REQUIRE_OK(find_wedges(s, ws, d));
  REQUIRE(ws.size() == 2);
  {
    StcSnapshot snap;
    REQUIRE_OK(snap.save(s, d));
    WedgeOptions o;
    for (const Wedge& w : ws) {
      CHECK(s.link[half_face(w.hex, w.base_face)].is_quad());
      WedgeStep st;
      CHECK(collapse_wedge(s, w, o, st, d) == Status::invalid_argument);
      CHECK_MESSAGE(std::string(d.message()).find("2 surface quads") != std::string::npos,
                    d.message());
      CHECK(snap.same_as(s));
    }
  }
  // The knot search collapses one leaving a doublet, then the other, which takes the doublet's
  // other quad: six quads, seven hexes (a pillowed cube), every step validated.
  Validator v;
  ResolveOptions ro;
  ro.wedge.on_step = &Validator::on_step;
  ro.wedge.user = &v;
  ResolutionReport r;
  REQUIRE_OK(resolve_wedges(s, ro, r, d));
  CHECK(v.errors.empty());
  CHECK(r.searched);
  CHECK(r.search_trials <= ro.search_trials);
  CHECK(r.wedges == 2);
  CHECK(r.collapsed == 2);
  CHECK(r.quads_collapsed == 2);
  CHECK(r.pillows_before == 0);
  CHECK(s.quad_nodes.size() == 6);
  check_finished(s);
  CHECK(count_live_hexes(s) == 7);

#ifndef NDEBUG
  // Unoptimised (the sanitizer build): the weave's closing tests are ~20x slower; the knot
  // search above ran, the Release suite weaves as `stc weave` does.
  MESSAGE("debug build: the weave with closing tests is left to the Release suite");
  return;
#endif
  // As `stc weave` does it, twice: the same mesh.
  Stc a, b;
  ResolutionReport ra, rb;
  Validator va, vb;
  weave_and_resolve("c3_F08_00000.obj", a, ra, va);
  check_finished(a);
  weave_and_resolve("c3_F08_00000.obj", b, rb, vb);
  REQUIRE(a.hex_nodes.size() == b.hex_nodes.size());
  REQUIRE(a.node_xyz.size() == b.node_xyz.size());
  CHECK(memcmp(a.hex_nodes.data(), b.hex_nodes.data(), a.hex_nodes.size() * sizeof(Hex8)) == 0);
  CHECK(memcmp(a.node_xyz.data(), b.node_xyz.data(), a.node_xyz.size() * sizeof(Vec3)) == 0);
}

TEST_CASE("plantri hard: c3_F14_00000's first closing is stuck (not invalid_argument); stc weave's closing resolves") {
  Mesh m;
  if (!read_plantri("c3_F14_00000.obj", m)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  // The first closing: seven hexes, a knot of four wedges. Each wedge's collapse is refused (a
  // hex glued to itself, the surface pinched, ...) and no search path within a small bound
  // resolves them: the resolution is stuck, nothing changed.
  {
    Stc s;
    WeaveReport wr;
    Diag d;
    REQUIRE_OK(weave(m, WeaveOptions(), s, wr, d));
    CHECK(count_live_hexes(s) == 7);
    CHECK(count_wedge_hexes(s) == 4);
    StcSnapshot snap;
    REQUIRE_OK(snap.save(s, d));
    ResolveOptions ro;
    ro.search_trials = 200;
    ResolutionReport r;
    const Status st = resolve_wedges(s, ro, r, d);
    CHECK(st == Status::wedge_stuck);
    CHECK_MESSAGE(std::string(d.message()).find("none of the") != std::string::npos, d.message());
    CHECK(snap.same_as(s));
  }
#ifndef NDEBUG
  MESSAGE("debug build: the weave with closing tests is left to the Release suite");
  return;
#endif
  // With closings tested, the weave keeps one (from a layer on the surface) whose wedges resolve
  // by the knot search's doublet collapses.
  Stc s;
  ResolutionReport r;
  Validator v;
  weave_and_resolve("c3_F14_00000.obj", s, r, v);
  CHECK(r.wedges >= 2);
  check_finished(s);
}
