// The fast paths of the weave and the validator keep their invariants: the front's cached edge
// record of every dart agrees with the edge lists after every operation (joins and wedges
// included), and check_stc's node-grouped face checks still find a face on three hex sides.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "support/box.h"
#include "tests/support/weave_surfaces.h"

using namespace stc;

namespace {

bool has(const std::string& msg, const char* part) { return msg.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("a box woven with the front validated after every operation is the structured grid") {
  Mesh m;
  weave_test::make_box_surface(4, 5, 6, m);
  WeaveOptions opt;
  opt.validate_each_step = true;  // Front::validate: cached dart records against the lists
  opt.check_result = true;        // check_stc, strict: face-in-two-hexes and face-digon
  Stc s;
  WeaveReport rep;
  Diag d;
  REQUIRE_MESSAGE(weave(m, opt, s, rep, d) == Status::ok, d.message());
  CHECK(rep.hexes == 120);
  CHECK(weave_test::structured_grid_error(s, 4, 5, 6) == "");
  CHECK(check_stc(s, kCheckStrict, d) == Status::ok);
}

TEST_CASE("plantri surfaces that form wedges: every operation keeps the cached edge records") {
  // Wedges merge opposite corners of a whisker (merge_node folds edge records): the case where
  // cached records must be renewed. Both surfaces weave with two wedges.
  for (const char* name : {"c3_F10_00001.obj", "c3_F12_00000.obj"}) {
    const std::string path = std::string(STC_SHARED_DIR "/surfaces/plantri/") + name;
    Mesh m;
    Diag d;
    if (read_obj(path.c_str(), m, d) != Status::ok) {
      MESSAGE("skipped: " << path << " is absent");
      continue;
    }
    WeaveOptions opt;
    opt.validate_each_step = true;
    opt.check_result = true;
    Stc s;
    WeaveReport rep;
    INFO(name);
    REQUIRE_MESSAGE(weave(m, opt, s, rep, d) == Status::ok, d.message());
    CHECK(rep.wedges == 2);
    CHECK(rep.hexes > 0);
  }
}

TEST_CASE("check_stc finds a face on three hex sides (nodes grouped by their smallest)") {
  Mesh m;
  REQUIRE(testmesh::make_box(m, 2, 1, 1));
  Stc s;
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
  REQUIRE(check_stc(s, 0, d) == Status::ok);
  // A third hex on the nodes of hex 1, linked to nothing: partial, its sides are fine where
  // hex 1's are on the surface, but the face hexes 1 and 2 share is now on three sides.
  const Hex8 copy = s.hex_nodes[HexId(0)];
  REQUIRE(s.hex_nodes.push_back(copy));
  REQUIRE(s.hex_flags.push_back(kHexAlive));
  REQUIRE(s.hex_block.push_back(s.hex_block[HexId(0)]));
  REQUIRE(s.link.resize(s.link.size() + 6, Link::open()));
  s.dual_valid = false;
  REQUIRE(check_stc(s, kCheckPartial, d) == Status::invalid_stc);
  const std::string msg = d.message();
  INFO(msg);
  CHECK(has(msg, "invariant 'face-in-two-hexes' broken"));
  CHECK(has(msg, "hex sides"));
  CHECK(has(msg, "hex 3 face"));
}
