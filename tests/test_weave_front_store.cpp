// Where the weaving front keeps what it made: its hexes' corners in the Stc it writes them to
// (its own copy only for hexes made without one), and earlier volumes' node merges and
// positions kept across Front::init.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "stc/check/check.h"
#include "stc/core/hex_table.h"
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
  Stc s;  // the STC the front writes to, set up as the weave sets it up
  Diag d;
  bool ok = false;
  explicit BoxFront(int n) {
    weave_test::make_box_surface(n, n, n, m);
    ok = check_surface(m, info, d) == Status::ok &&
         f.init(m, info.adj.data(), info.comp_quads.data(), info.comp_quads.size(),
                uint32_t(m.xyz.size()), 0, BlockId(0), d) == Status::ok &&
         s.node_xyz.copy_from(m.xyz) && s.quad_nodes.copy_from(m.quads) &&
         s.quad_link.assign(m.quads.size(), HalfFaceId());
  }
};

bool copy_stc(const Stc& a, Stc& b) {
  return b.node_xyz.copy_from(a.node_xyz) && b.hex_nodes.copy_from(a.hex_nodes) &&
         b.hex_flags.copy_from(a.hex_flags) && b.hex_block.copy_from(a.hex_block) &&
         b.link.copy_from(a.link) && b.quad_nodes.copy_from(a.quad_nodes) &&
         b.quad_link.copy_from(a.quad_link);
}

// The first valid hex placement in dart order, crosses first (none: kind none).
Op first_op(const Front& f) {
  static const OpKind kinds[] = {OpKind::cross, OpKind::strip, OpKind::blind};
  for (OpKind kind : kinds)
    for (uint32_t q = 0; q < f.num_quad_slots(); ++q) {
      if (!f.quad_alive(q)) continue;
      for (uint32_t i = 0; i < 4; ++i)
        if (f.check(Op{kind, 4 * q + i}).refusal == Refusal::ok) return Op{kind, 4 * q + i};
    }
  return Op{};
}

// The validators after an operation: the front's own, and check_stc (partial) of s when the
// front writes to it (its nodes' positions taken from the front).
void validate(Front& f, Stc* s, std::vector<std::string>& errors) {
  Diag d;
  if (f.validate(d) != Status::ok) errors.push_back(std::string("front: ") + d.message());
  if (!s) return;
  if (!s->node_xyz.copy_from(f.positions())) errors.push_back("out of memory");
  if (check_stc(*s, kCheckPartial, d) != Status::ok) errors.push_back(std::string("stc: ") + d.message());
}

// Applies up to n operations (first_op), writing to s when not null; the ops applied.
std::vector<Op> grow(Front& f, int n, Stc* s, std::vector<std::string>& errors) {
  std::vector<Op> ops;
  Diag d;
  for (int k = 0; k < n; ++k) {
    const Op op = first_op(f);
    if (op.kind == OpKind::none) break;
    if (f.apply(op, s, d) != Status::ok) {
      errors.push_back(d.message());
      break;
    }
    ops.push_back(op);
    validate(f, s, errors);
  }
  return ops;
}

// Front::hex_volume's formula, from corner ids of an Stc at the front's positions.
double volume_of(const Front& f, const Hex8& hx) {
  Vec3 p[8];
  for (int k = 0; k < 8; ++k) p[k] = f.xyz(f.find(hx.n[k]));
  Vec3 ax[3] = {};
  for (int e = 0; e < 12; ++e) {
    const Vec3 a = p[hex::kEdgeCorners[e][0]], b = p[hex::kEdgeCorners[e][1]];
    Vec3& x = ax[e / 4];
    x = Vec3{x.x + 0.25 * (b.x - a.x), x.y + 0.25 * (b.y - a.y), x.z + 0.25 * (b.z - a.z)};
  }
  const Vec3 &x = ax[0], &y = ax[1], &z = ax[2];
  return x.x * (y.y * z.z - y.z * z.y) - x.y * (y.x * z.z - y.z * z.x) +
         x.z * (y.x * z.y - y.y * z.x);
}

}  // namespace

TEST_CASE("hex corners: read from the Stc written to; a copy growing without one keeps its own") {
  BoxFront b(3);
  REQUIRE_MESSAGE(b.ok, b.d.message());
  std::vector<std::string> errors;
  REQUIRE(grow(b.f, 6, &b.s, errors).size() == 6);
  CHECK(errors.empty());
  REQUIRE(b.s.num_hexes() == 6);
  for (uint32_t h = 0; h < 6; ++h) {
    CHECK(b.f.hex_volume(h) == volume_of(b.f, b.s.hex_nodes[HexId(h)]));
    CHECK(b.f.hex_volume(h) > 0);
  }

  // c grows 4 hexes without an Stc (a search on a copy); g replays them writing to t.
  Front c, g;
  REQUIRE(c.copy_from(b.f, b.d) == Status::ok);
  REQUIRE(g.copy_from(b.f, b.d) == Status::ok);
  const std::vector<Op> ops = grow(c, 4, nullptr, errors);
  REQUIRE(ops.size() == 4);
  Stc t;
  REQUIRE(copy_stc(b.s, t));
  for (const Op& op : ops) {
    REQUIRE(g.apply(op, &t, b.d) == Status::ok);
    validate(g, &t, errors);
  }
  CHECK(errors.empty());
  REQUIRE(t.num_hexes() == 10);
  for (uint32_t h = 0; h < 10; ++h) CHECK(c.hex_volume(h) == volume_of(c, t.hex_nodes[HexId(h)]));
  bool three = true;
  Vec<unsigned __int128> keys;
  REQUIRE(c.has_face_on_three_sides(keys, &three));
  CHECK(!three);
  CHECK(b.s.num_hexes() == 6);  // the copies left the original's Stc alone
  CHECK(b.f.next_hex() == 6);

  // c writes to an Stc again: its own hexes must be that Stc's.
  const Op next = first_op(c);
  REQUIRE(next.kind != OpKind::none);
  {
    Front c2;
    Stc bad;
    REQUIRE(c2.copy_from(c, b.d) == Status::ok);
    REQUIRE(copy_stc(t, bad));
    Hex8& hx = bad.hex_nodes[HexId(8)];  // one of c's own hexes, two corners swapped
    const NodeId k = hx.n[0];
    hx.n[0] = hx.n[6];
    hx.n[6] = k;
    Diag d;
    CHECK(c2.apply(next, &bad, d) == Status::weave_failed);
    CHECK(std::string(d.message()).find("hex 9 of the STC differs") != std::string::npos);
  }
  Stc t2;
  REQUIRE(copy_stc(t, t2));
  REQUIRE(c.apply(next, &t2, b.d) == Status::ok);
  validate(c, &t2, errors);
  CHECK(errors.empty());
  REQUIRE(t2.num_hexes() == 11);
  for (uint32_t h = 0; h < 11; ++h) CHECK(c.hex_volume(h) == volume_of(c, t2.hex_nodes[HexId(h)]));
}

TEST_CASE("three boxes in one surface: each volume's nodes keep their merges and positions") {
  struct Box {
    int n, m, k;
    Vec3 o;
  };
  const Box boxes[3] = {{2, 3, 2, {0, 0, 0}}, {3, 3, 3, {10, 0, 0}}, {1, 2, 4, {0, 10, 0}}};
  Mesh m;
  for (const Box& x : boxes) weave_test::append_box_surface(x.n, x.m, x.k, m, 1.0, x.o);
  WeaveOptions opt;
  opt.validate_each_step = true;  // Front::validate after every operation
  opt.check_result = true;        // check_stc, strict
  Stc s;
  WeaveReport rep;
  Diag d;
  REQUIRE_MESSAGE(weave(m, opt, s, rep, d) == Status::ok, d.message());
  CHECK(rep.volumes == 3);
  CHECK(rep.hexes == 12 + 27 + 8);
  CHECK(s.node_xyz.size() == 36 + 64 + 30);  // (n+1)(m+1)(k+1) each: no node lost or doubled
  CHECK(check_stc(s, kCheckStrict, d) == Status::ok);
  // Every hex is one unit cell of its own box, each cell once: the positions of the interior
  // nodes of the first volumes survived the later volumes' fronts.
  std::set<std::tuple<int, int, int, int>> cells;
  for (HexId h : s.hex_nodes.ids()) {
    const uint32_t c = s.hex_block[h].idx();
    REQUIRE(c < 3);
    const Box& x = boxes[c];
    Vec3 lo = s.node_xyz[s.hex_nodes[h].n[0]];
    for (NodeId v : s.hex_nodes[h].n) {
      const Vec3 p = s.node_xyz[v];
      lo = Vec3{std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    }
    std::set<std::tuple<double, double, double>> corners;
    for (NodeId v : s.hex_nodes[h].n) {
      const Vec3 p = s.node_xyz[v];
      const double dx = p.x - lo.x, dy = p.y - lo.y, dz = p.z - lo.z;
      CHECK(((dx == 0 || dx == 1) && (dy == 0 || dy == 1) && (dz == 0 || dz == 1)));
      corners.emplace(p.x, p.y, p.z);
    }
    CHECK(corners.size() == 8);
    const int i = int(lo.x - x.o.x), j = int(lo.y - x.o.y), l = int(lo.z - x.o.z);
    CHECK(lo.x - x.o.x == i);
    CHECK(lo.y - x.o.y == j);
    CHECK(lo.z - x.o.z == l);
    CHECK((i >= 0 && i < x.n && j >= 0 && j < x.m && l >= 0 && l < x.k));
    CHECK(cells.emplace(int(c), i, j, l).second);
  }
  CHECK(cells.size() == 47);
}
