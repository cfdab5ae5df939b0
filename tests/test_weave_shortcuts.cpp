// The weave's evaluation of candidates rules some out without their check (weave.cpp, evaluate):
// with WeaveOptions::check_shortcuts every one is checked anyway and none may pass, and the
// weave gives the same STC as without the checks.
#include <doctest/doctest.h>

#include <string>

#include "stc/dual/stc.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "tests/support/weave_surfaces.h"

using namespace stc;

namespace {

// Weaves m twice, with and without check_shortcuts; both must succeed with the same hexes, node
// positions and operations. Returns the candidates the checked weave ruled out and checked.
size_t weave_checked(const Mesh& m) {
  WeaveOptions plain;
  WeaveOptions checked;
  checked.check_shortcuts = true;
  Stc a, b;
  WeaveReport ra, rb;
  Diag da, db;
  REQUIRE_MESSAGE(weave(m, plain, a, ra, da) == Status::ok, da.message());
  REQUIRE_MESSAGE(weave(m, checked, b, rb, db) == Status::ok, db.message());
  CHECK(ra.shortcut_checks == 0);
  REQUIRE(a.hex_nodes.size() == b.hex_nodes.size());
  REQUIRE(a.node_xyz.size() == b.node_xyz.size());
  size_t hex_diff = 0, node_diff = 0;
  for (uint32_t h = 0; h < a.hex_nodes.size(); ++h)
    for (int c = 0; c < 8; ++c) hex_diff += a.hex_nodes[HexId(h)].n[c] != b.hex_nodes[HexId(h)].n[c];
  for (uint32_t v = 0; v < a.node_xyz.size(); ++v) {
    const Vec3 p = a.node_xyz[NodeId(v)], q = b.node_xyz[NodeId(v)];
    node_diff += p.x != q.x || p.y != q.y || p.z != q.z;
  }
  CHECK(hex_diff == 0);
  CHECK(node_diff == 0);
  CHECK(ra.steps == rb.steps);
  MESSAGE(rb.shortcut_checks << " candidates ruled out and checked, " << rb.hexes << " hexes");
  return rb.shortcut_checks;
}

// A shared surface (skipped when absent); `queue`: its weave goes through the ideal queue, so
// candidates are ruled out.
void weave_shared(const char* name, bool queue) {
  const std::string path = std::string(STC_SHARED_DIR "/surfaces/") + name;
  Mesh m;
  Diag d;
  if (read_obj(path.c_str(), m, d) != Status::ok) {
    MESSAGE("skipped: " << path << " is absent");
    return;
  }
  INFO(name);
  const size_t checks = weave_checked(m);
  if (queue) CHECK(checks > 0);
}

}  // namespace

TEST_CASE("boxes: no candidate the evaluation rules out unchecked passes its check") {
  struct Dims {
    int n, m, k;
  };
  for (const Dims& b : {Dims{3, 3, 3}, Dims{4, 5, 6}, Dims{7, 2, 9}, Dims{12, 12, 12}}) {
    Mesh m;
    weave_test::make_box_surface(b.n, b.m, b.k, m);
    INFO("box " << b.n << " x " << b.m << " x " << b.k);
    // Box fronts have quads whose corners all have valence 3 with sides not one hex short:
    // the close5 candidates ruled out.
    const size_t checks = weave_checked(m);
    CHECK(checks > 0);
    if (b.n == 12) CHECK(checks > 1000);
  }
}

// The shared surfaces take seconds in Release (two weaves each), minutes unoptimised.
TEST_CASE("cube_coarse and two plantri surfaces: the same STC with the shortcuts checked") {
#ifndef NDEBUG
  MESSAGE("debug build: the shared surfaces are woven by the Release suite only");
#else
  weave_shared("gmsh/cube_coarse.obj", true);  // the first way's ideal queue
  // At most 14 quads: closed by the search from the start (no evaluation), else greedily.
  weave_shared("plantri/c3_F10_00001.obj", false);
  weave_shared("plantri/c3_F14_00033.obj", false);
#endif
}
