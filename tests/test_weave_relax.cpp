// The front's positions after a node is made (issue 4): Front::move_node, Front::relax and the
// geometry checks of placements (OpEffect::flat), on small box fronts (bentrod_fine's fill is in
// test_weave_surfaces.cpp).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "stc/weave/front.h"
#include "stc/weave/surface_check.h"
#include "stc/weave/weave.h"
#include "tests/support/weave_surfaces.h"

using namespace stc;

namespace {

struct BoxFront {
  Mesh m;
  SurfaceInfo info;
  Front f;
  Diag d;
  bool ok = false;
  explicit BoxFront(int n) {
    weave_test::make_box_surface(n, n, n, m);
    ok = check_surface(m, info, d) == Status::ok &&
         f.init(m, info.adj.data(), info.comp_quads.data(), info.comp_quads.size(),
                uint32_t(m.xyz.size()), 0, BlockId(0), d) == Status::ok;
  }
};

// Applies up to n valid hex placements (the first found in dart order, crosses first): a front
// with interior nodes and hexes behind them.
int grow(Front& f, int n, Diag& d) {
  static const OpKind kinds[] = {OpKind::cross, OpKind::strip, OpKind::blind};
  int made = 0;
  for (int k = 0; k < n; ++k) {
    bool done = false;
    for (OpKind kind : kinds) {
      for (uint32_t q = 0; q < f.num_quad_slots() && !done; ++q) {
        if (!f.quad_alive(q)) continue;
        for (uint32_t i = 0; i < 4 && !done; ++i) {
          const Op op{kind, 4 * q + i};
          if (f.check(op).refusal != Refusal::ok) continue;
          if (f.apply(op, nullptr, d) != Status::ok) return -1;
          done = true;
        }
      }
      if (done) break;
    }
    if (!done) break;
    ++made;
  }
  return made;
}

bool same(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

}  // namespace

TEST_CASE("relax moves only interior front nodes, records each move, and keeps the front valid") {
  BoxFront b(3);
  REQUIRE_MESSAGE(b.ok, b.d.message());
  REQUIRE(grow(b.f, 12, b.d) == 12);
  REQUIRE(b.f.validate(b.d) == Status::ok);
  std::vector<Vec3> before(b.f.num_nodes());
  for (uint32_t v = 0; v < b.f.num_nodes(); ++v) before[v] = b.f.xyz(NodeId(v));
  b.f.touched().clear();
  const uint32_t moves0 = b.f.stats().relaxed;
  REQUIRE(b.f.relax(3, b.d) == Status::ok);
  CHECK(b.f.stats().relaxed > moves0);  // the crosses' corners are not where paving puts them
  CHECK(b.f.validate(b.d) == Status::ok);
  size_t moved = 0;
  for (uint32_t v = 0; v < b.f.num_nodes(); ++v) {
    const NodeId n(v);
    if (same(before[v], b.f.xyz(n))) continue;
    ++moved;
    CHECK_MESSAGE(!b.f.is_surface_node(n), "surface node ", v + 1, " moved");
    CHECK(v >= b.m.xyz.size());
    bool recorded = false;
    for (NodeId t : b.f.touched()) recorded |= t == n;
    CHECK_MESSAGE(recorded, "node ", v + 1, " moved without being recorded as touched");
    CHECK(std::isfinite(b.f.xyz(n).x + b.f.xyz(n).y + b.f.xyz(n).z));
  }
  CHECK(moved > 0);
  // A move never leaves more of a node's hexes without positive volume: none was flat here.
  for (uint32_t h = b.f.first_hex(); h < b.f.next_hex(); ++h) CHECK(b.f.hex_volume(h) > 0);
}

TEST_CASE("move_node refuses an input surface node") {
  BoxFront b(2);
  REQUIRE_MESSAGE(b.ok, b.d.message());
  const Vec3 p0 = b.f.xyz(NodeId(0));
  CHECK(b.f.move_node(NodeId(0), Vec3{9, 9, 9}, b.d) == Status::weave_failed);
  CHECK(same(b.f.xyz(NodeId(0)), p0));
  CHECK(b.f.touched().empty());
}

TEST_CASE("geometry checks: a placement is flagged flat exactly when the hex it makes is flat") {
  BoxFront b(3);
  REQUIRE_MESSAGE(b.ok, b.d.message());
  REQUIRE(grow(b.f, 6, b.d) == 6);
  // Push every interior node out through the box's lower corner: hexes on them turn over.
  for (uint32_t v = uint32_t(b.m.xyz.size()); v < b.f.num_nodes(); ++v) {
    const NodeId n(v);
    if (b.f.find(n) != n || !b.f.on_front(n)) continue;
    const Vec3 p = b.f.xyz(n);
    REQUIRE(b.f.move_node(n, Vec3{-p.x - 1, -p.y - 1, -p.z - 1}, b.d) == Status::ok);
  }
  size_t tried = 0, flat = 0, off_flags = 0;
  static const OpKind kinds[] = {OpKind::cross, OpKind::blind, OpKind::strip, OpKind::cap,
                                 OpKind::pillow};
  for (bool on : {false, true}) {
    b.f.set_geometry_checks(on);
    for (OpKind kind : kinds)
      for (uint32_t q = 0; q < b.f.num_quad_slots(); ++q) {
        if (!b.f.quad_alive(q)) continue;
        for (uint32_t i = 0; i < 4; ++i) {
          const Op op{kind, 4 * q + i};
          const OpEffect fx = b.f.check(op);
          if (fx.refusal != Refusal::ok) continue;
          if (!on) {
            off_flags += fx.flat;  // not measured with the checks off
            continue;
          }
          Front c;
          REQUIRE(c.copy_from(b.f, b.d) == Status::ok);
          REQUIRE(c.apply(op, nullptr, b.d) == Status::ok);
          const bool is_flat = c.hex_volume(c.next_hex() - 1) <= 0;
          CHECK_MESSAGE(bool(fx.flat) == is_flat, op_name(kind), " at dart ", op.dart);
          CHECK(c.stats().flat_hexes == b.f.stats().flat_hexes + (is_flat ? 1u : 0u));
          ++tried;
          flat += is_flat;
        }
      }
  }
  CHECK(off_flags == 0);
  CHECK(tried > 10);
  CHECK(flat > 0);
  CHECK(flat < tried);
}

TEST_CASE("a box weaves into its structured grid with the relaxation and geometry checks on") {
  Mesh m;
  weave_test::make_box_surface(4, 3, 5, m);
  WeaveOptions opt;
  opt.relax_every = 1;  // enabled as often as possible: still never triggered on a box
  opt.flat_checks = true;
  Stc s;
  WeaveReport rep;
  Diag d;
  REQUIRE_MESSAGE(weave(m, opt, s, rep, d) == Status::ok, d.message());
  CHECK(rep.hexes == 60);
  CHECK(weave_test::structured_grid_error(s, 4, 3, 5) == "");
}
