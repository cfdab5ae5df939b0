// The fill way (issue 4): bentrod_coarse, which none of the three usual ways closes, is closed by
// the fourth (the search at every step once the hexes fill the volume, one front component at
// a time) into a validated STC (with wedges that do not resolve yet), the same twice, and, with
// closings tested, the same closing after one trial; a box never reaches that way.
#include <doctest/doctest.h>

#include <cstring>
#include <string>

#include "stc/check/check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "support/weave_surfaces.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

const std::string kGmsh = STC_SHARED_DIR "/surfaces/gmsh/";

// Reads bentrod_coarse into m; false (with the reason) when the file is absent or the build is
// a debug one: about 6 s of Release CPU per weave, ~50x that unoptimised, so the sanitizer run
// would spend many minutes here and the fill way is woven by the Release suite only (as the
// gmsh survey).
bool read_bentrod_coarse(Mesh& m) {
  Diag d;
  if (read_obj((kGmsh + "bentrod_coarse.obj").c_str(), m, d) != Status::ok) {
    MESSAGE("../shared/surfaces/gmsh/bentrod_coarse.obj not found: skipped");
    return false;
  }
#ifndef NDEBUG
  MESSAGE("debug build: the fill way on bentrod_coarse is woven by the Release suite only");
  return false;
#else
  return true;
#endif
}

}  // namespace

TEST_CASE("fill way: bentrod_coarse closes into a validated STC with wedges, deterministically") {
  Mesh m;
  if (!read_bentrod_coarse(m)) return;
  Diag d;
  WeaveOptions o;  // no closing trials: the first closing
  Stc a, b;
  WeaveReport ra, rb;
  REQUIRE_OK(weave(m, o, a, ra, d));
  CHECK(ra.fill_volumes == 1);
  CHECK(ra.volumes == 1);
  CHECK(ra.wedges == ra.wedge_records.size());
  // The weave checked it (check_result); checked again here, and its wedges found.
  REQUIRE_OK(check_wedge_state(a, d));
  Vec<Wedge> ws;
  REQUIRE_OK(find_wedges(a, ws, d));
  CHECK(ws.size() == ra.wedges);
  // Every input quad is the side of a hex.
  for (QuadId q : a.quad_nodes.ids()) CHECK(a.quad_link[q].valid());
  REQUIRE_OK(weave(m, o, b, rb, d));
  REQUIRE(a.hex_nodes.size() == b.hex_nodes.size());
  REQUIRE(a.node_xyz.size() == b.node_xyz.size());
  CHECK(memcmp(a.hex_nodes.data(), b.hex_nodes.data(), a.hex_nodes.size() * sizeof(Hex8)) == 0);
  CHECK(memcmp(a.node_xyz.data(), b.node_xyz.data(), a.node_xyz.size() * sizeof(Vec3)) == 0);
}

// With closings tested (WeaveOptions::resolve) the fill way tests its first closing only and
// keeps it (a trial of its hundreds of hexes costs seconds; sphere_fine tested three of 947
// hexes, the first kept): the same volume as without tests, one trial at most.
TEST_CASE("fill way: with closings tested, bentrod_coarse keeps the first closing after one trial") {
  Mesh m;
  if (!read_bentrod_coarse(m)) return;
  Diag d;
  ResolveOptions ro;
  WeaveOptions tested;
  tested.resolve = &ro;
  const WeaveOptions plain;
  Stc a, b;
  WeaveReport ra, rb;
  REQUIRE_OK(weave(m, tested, a, ra, d));
  REQUIRE_OK(weave(m, plain, b, rb, d));
  CHECK(ra.fill_volumes == 1);
  CHECK(ra.closings_tested <= 1);
  CHECK(ra.closing_kinds[0] + ra.closing_kinds[1] + ra.closing_kinds[2] + ra.closing_kinds[3] == 1);
  REQUIRE(a.hex_nodes.size() == b.hex_nodes.size());
  CHECK(memcmp(a.hex_nodes.data(), b.hex_nodes.data(), a.hex_nodes.size() * sizeof(Hex8)) == 0);
  CHECK(ra.wedges == rb.wedges);
  REQUIRE_OK(check_wedge_state(a, d));
}

TEST_CASE("fill way: a box is woven by the first way into its grid") {
  Mesh m;
  weave_test::make_box_surface(3, 4, 5, m);
  WeaveOptions o;
  Stc s;
  WeaveReport r;
  Diag d;
  REQUIRE_OK(weave(m, o, s, r, d));
  CHECK(r.fill_volumes == 0);
  CHECK(r.wedges == 0);
  CHECK(s.hex_nodes.size() == 3 * 4 * 5);
  REQUIRE_OK(check_stc(s, kCheckStrict, d));
}
