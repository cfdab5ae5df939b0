// The weave and the resolution in surface-preserving mode (ResolveOptions::preserve_surface):
// small plantri surfaces whose wedges cannot be resolved keeping the surface fail with a
// specific status (unsupported or wedge_stuck) naming the wedges, the STC left as it was.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

using Validator = wedgetest::StepValidator;

// Weaves `name` with closings rated in preserving mode (a small trial budget, to keep the test
// short), then resolves its wedges in preserving mode with the validator after every step.
// The result is ok (the boundary is the input) or a refusal naming the wedges, never
// invalid_argument (that code is for bad input).
void weave_preserving(const char* name) {
  const std::string path = std::string(STC_SHARED_DIR "/surfaces/plantri/") + name + ".obj";
  Mesh surface;
  Diag d;
  if (read_obj(path.c_str(), surface, d) != Status::ok) {
    MESSAGE("skipped: " << path << " is absent");
    return;
  }
  ResolveOptions o;
  o.preserve_surface = true;
  WeaveOptions wopt;
  wopt.resolve = &o;
  wopt.resolve_trials = 8;
  wopt.search_states = 4000;
  Stc s;
  WeaveReport wr;
  REQUIRE_OK(weave(surface, wopt, s, wr, d));
  size_t kinds = 0;
  for (size_t k : wr.closing_kinds) kinds += k;
  CHECK(kinds == wr.volumes);
  if (wr.wedges == 0) {
    CHECK(wr.closing_kinds[0] == wr.volumes);
    return;
  }
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  const uint32_t wedges = count_wedge_hexes(s);
  Validator v;
  o.wedge.on_step = &Validator::on_step;
  o.wedge.user = &v;
  ResolutionReport r;
  const Status rs = resolve_wedges(s, o, r, d);
  const std::string msg = d.message();
  printf("%s: %zu wedges, closing kinds %zu %zu %zu %zu: %s %s\n", name, wr.wedges,
         wr.closing_kinds[0], wr.closing_kinds[1], wr.closing_kinds[2], wr.closing_kinds[3],
         status_name(rs), msg.c_str());
  CHECK(v.errors.empty());
  for (const std::string& e : v.errors) MESSAGE(e);
  if (rs == Status::ok) {
    // Kept only when it resolves keeping the surface (kind 1 for the one volume).
    CHECK(r.changes.empty());
    CHECK(wr.closing_kinds[1] == wr.volumes);
    REQUIRE_OK(check_stc(s, kCheckStrict, d));
    return;
  }
  CHECK_MESSAGE((rs == Status::unsupported || rs == Status::wedge_stuck), status_name(rs));
  CHECK_MESSAGE(msg.find("apex node") != std::string::npos, msg);
  // A refusal because of the surface is what a closing of kind 2 gets; its counts say so.
  if (msg.find("surface must be preserved") != std::string::npos) {
    CHECK(rs == Status::unsupported);
    CHECK(r.quads_removed + r.quads_added > 0);
  } else {
    CHECK(r.quads_removed + r.quads_added == 0);
  }
  CHECK(r.changes.empty());
  CHECK(snap.same_as(s));
  CHECK(count_wedge_hexes(s) == wedges);
}

}  // namespace

TEST_CASE("weave, preserving: c3_F10_00000 is refused naming the wedges") {
  weave_preserving("c3_F10_00000");
}

TEST_CASE("weave, preserving: c3_F10_00001 is refused naming the wedges") {
  weave_preserving("c3_F10_00001");
}

TEST_CASE("weave, preserving: c3_F12_00001 is refused naming the wedges") {
  weave_preserving("c3_F12_00001");
}
