// Driving (paper Section 5, Figures 9, 13, 14, 19): two surface edges opened into a face and the
// wedge driven straight, left and right through a 4 x 4 x 4 box; a stuck drive changing nothing;
// drive and collapse undoing each other. Validated after every step.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/wedge/wedge.h"
#include "support/box.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

struct Log {
  std::vector<WedgeStep> steps;
  std::vector<std::string> errors;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Log* l = static_cast<Log*>(u);
    wedgetest::validate_step(s, st, l->errors);
    l->steps.push_back(st);
    printf("  step %u %-22s hex %u (%s): hexes %u quads %u sheets %u (self %u) loops %u wedges %u "
           "degree-2 %u%s%s\n",
           st.index + 1, wedge_op_name(st.op), st.hex.idx() + 1, drive_direction_name(st.direction),
           st.hexes, st.quads, st.sheets, st.self_sheets, st.loops, st.wedges, st.degree2,
           st.loop_case != LoopCase::none ? "  " : "",
           st.loop_case != LoopCase::none ? loop_change_name(st.loop_case, st.op) : "");
  }
};

WedgeOptions opts(Log& log) {
  WedgeOptions o;
  o.on_step = &Log::on_step;
  o.user = &log;
  return o;
}

Vec3 centroid(const Stc& s, HexId h) {
  Vec3 c{0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    const Vec3 p = s.node_xyz[s.hex_nodes[h].n[i]];
    c = Vec3{c.x + p.x / 8, c.y + p.y / 8, c.z + p.z / 8};
  }
  return c;
}

// Every interior edge of the box has four hexes around it, every boundary edge one or two: the
// 2-cell sizes, as a fingerprint of the regular box's connectivity.
std::vector<int> two_cell_histogram(const Stc& s) {
  std::vector<int> count(s.dual.num_edges(), 0), hist(16, 0);
  for (HexId h : s.hex_nodes.ids())
    if (s.hex_flags[h] & kHexAlive)
      for (int e = 0; e < 12; ++e) ++count[s.dual.hex_edge[h.idx() * 12 + e].idx()];
  for (size_t e = 0; e < count.size(); ++e)
    ++hist[std::min(15, count[e] + (s.dual.edge_boundary[EdgeId(uint32_t(e))] ? 8 : 0))];
  return hist;
}

}  // namespace

TEST_CASE("drive: open two collinear surface edges of the box and drive straight through") {
  Stc s;
  build_box(s);
  Log log;
  const WedgeOptions o = opts(log);
  Diag d;
  DrivePolicy p;  // straight
  printf("refine the box: open edges %u-%u-%u on the top, drive straight\n", 1 + 5 * (2 + 5 * 4) + 1,
         2 + 5 * (2 + 5 * 4) + 1, 3 + 5 * (2 + 5 * 4) + 1);
  WedgeStep st;
  REQUIRE_OK(open_edges(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(3, 2, 4), p, o, st, d));
  CHECK(st.hexes == 65);
  CHECK(st.quads == 97);
  CHECK(st.wedges == 1);
  // The new wedge's apex is the node under the split one, its blade the edges under the opened
  // ones.
  CHECK(st.next.apex == box_node(2, 2, 3));
  CHECK(st.next.blade_end[0] == box_node(1, 2, 3));
  CHECK(st.next.blade_end[1] == box_node(3, 2, 3));
  DriveCandidates c;
  REQUIRE_OK(drive_candidates(s, st.next, c, d));
  // A regular neighbourhood: three ways (Figure 13 left), straight in the middle.
  CHECK(c.count == 3);
  CHECK(c.straight >= 0);
  CHECK(c.left >= 0);
  CHECK(c.right >= 0);
  CHECK_FALSE(c.can_open);
  CHECK(c.c[c.straight].new_apex == box_node(2, 2, 2));
  ResolveReport rr;
  REQUIRE_OK(drive_to_surface(s, st.next, p, 1, o, rr, d));
  CHECK(rr.resolved);
  CHECK(rr.steps == 4);  // three drives (layers 3, 2, 1) and the opening at the bottom
  CHECK(count_live_hexes(s) == 68);
  CHECK(s.quad_nodes.size() == 98);
  CHECK(count_wedge_hexes(s) == 0);
  REQUIRE_OK(check_stc(s, 0, d));
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  printf("  refined: %u hexes, %zu quads, %zu sheets, %zu loops; opening %s, closing %s\n",
         count_live_hexes(s), s.quad_nodes.size(), s.dual.num_sheets(), s.dual.num_loops(),
         loop_change_name(log.steps.front().loop_case, log.steps.front().op), loop_change_name(log.steps.back().loop_case, log.steps.back().op));
  Degree2Count dc;
  REQUIRE_OK(count_degree2(s, dc, d));
  CHECK(dc.two_cells == 0);
}

TEST_CASE("drive: left turns bring the wedge back to the surface near its start (Figure 19)") {
  Stc s;
  build_box(s);
  Log log;
  const WedgeOptions o = opts(log);
  Diag d;
  DrivePolicy p;
  p.direction = DriveDirection::left;
  WedgeStep st;
  REQUIRE_OK(open_edges(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(3, 2, 4), p, o, st, d));
  // Walking the opened edges from n1 to n3 (+x) seen from outside (+z), left is +y: the first
  // left drive takes the apex from (2,2,3) to (2,3,3).
  DriveCandidates c;
  REQUIRE_OK(drive_candidates(s, st.next, c, d));
  REQUIRE(c.left >= 0);
  CHECK(c.c[c.left].new_apex == box_node(2, 3, 3));
  REQUIRE(c.right >= 0);
  CHECK(c.c[c.right].new_apex == box_node(2, 1, 3));
  ResolveReport rr;
  REQUIRE_OK(drive_to_surface(s, st.next, p, 1, o, rr, d));
  CHECK(rr.resolved);
  // left (toward +y), left (up to the top surface), then the blade opens on the top at y = 3.
  CHECK(rr.steps == 3);
  CHECK(count_live_hexes(s) == 64 + 3);
  const WedgeStep& last = log.steps.back();
  CHECK(last.op == WedgeOp::open_face);
  const Vec3 at = s.node_xyz[last.node_a];
  CHECK(at.z == doctest::Approx(4));
  CHECK(at.y > 2.5);
  CHECK(at.y < 3.5);
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  REQUIRE_OK(check_stc(s, 0, d));
  printf("  Figure 19: opened at node %u, closed at node %u (%.2f, %.2f, %.2f): %u hexes, %zu "
         "sheets, %zu loops; opening %s, closing %s\n",
         box_node(2, 2, 4).idx() + 1, last.node_a.idx() + 1, at.x, at.y, at.z, count_live_hexes(s),
         s.dual.num_sheets(), s.dual.num_loops(), loop_change_name(log.steps.front().loop_case, log.steps.front().op),
         loop_change_name(last.loop_case, last.op));
}

TEST_CASE("drive: a wedge that cannot go on is stuck and changes nothing (Figure 13)") {
  Stc s;
  build_box(s);
  Diag d;
  Log log;
  const WedgeOptions o = opts(log);
  // Edges at a right angle on one surface quad: refused by default (two quads would share two
  // edges at n2); allowed here to make a wedge whose blade wraps a hex corner.
  DrivePolicy plain;
  WedgeStep st;
  const Status refused = open_edges(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(2, 3, 4), plain, o, st, d);
  CHECK(refused == Status::invalid_argument);
  MESSAGE(std::string(d.message()));
  DrivePolicy doublets;
  doublets.allow_doublets = true;
  REQUIRE_OK(open_edges(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(2, 3, 4), doublets, o, st, d));
  CHECK(st.degree2 == 1);  // the corner hex touches the new wedge on two faces
  DriveCandidates c;
  REQUIRE_OK(drive_candidates(s, st.next, c, d));
  // One way on, and it would pinch the corner hex's column against the new hex again.
  CHECK(c.count == 1);
  CHECK(c.straight == 0);
  CHECK(c.c[0].doublet);
  CHECK(c.left < 0);
  CHECK(c.right < 0);
  StcSnapshot before;
  REQUIRE_OK(before.save(s, d));
  ResolveReport rr;
  CHECK(drive_to_surface(s, st.next, plain, 1, o, rr, d) == Status::wedge_stuck);
  MESSAGE(std::string(d.message()));
  CHECK(before.same_as(s));
  CHECK(rr.last.hex == st.next.hex);
  DrivePolicy left = doublets;
  left.direction = DriveDirection::left;
  CHECK(drive_to_surface(s, st.next, left, 1, o, rr, d) == Status::wedge_stuck);
  MESSAGE(std::string(d.message()));
  CHECK(before.same_as(s));

  // refine() as a whole: straight once, then a left turn that does not exist: stuck at the
  // second drive, and the mesh is as it was before the refine.
  Stc t;
  build_box(t);
  StcSnapshot start;
  REQUIRE_OK(start.save(t, d));
  const DriveDirection seq[2] = {DriveDirection::straight, DriveDirection::left};
  EditOptions eo;
  eo.policy.sequence = seq;
  eo.policy.sequence_len = 2;
  eo.policy.allow_doublets = true;
  EditReport r;
  const Status s2 = refine(t, box_node(1, 2, 4), box_node(2, 2, 4), box_node(2, 3, 4), eo, r, d);
  CHECK(s2 == Status::wedge_stuck);
  MESSAGE(std::string(d.message()));
  CHECK(r.stuck_step == 1);
  CHECK(r.stuck_hex.valid());
  CHECK(start.same_as(t));
  printf("  stuck as asked: %s\n", d.message());
}

TEST_CASE("drive and collapse undo each other in the box") {
  Stc s;
  build_box(s);
  const std::vector<int> regular = two_cell_histogram(s);
  Log log;
  const WedgeOptions o = opts(log);
  Diag d;
  // A wedge made by collapsing a surface face (issue 5 item 6), collapsed two steps into the box.
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 3)), 5), 0, o, st, d));
  Wedge w = st.next;
  for (int k = 0; k < 2; ++k) {
    WedgeStep c;
    c.index = uint32_t(k + 1);
    REQUIRE_OK(collapse_wedge(s, w, o, c, d));
    REQUIRE_FALSE(c.resolved);
    w = c.next;
  }
  CHECK(count_live_hexes(s) == 62);
  // Driving it: the only way is back up its old chord (straight), then the blade reaches the
  // surface and opens into a quad again.
  DriveCandidates c;
  REQUIRE_OK(drive_candidates(s, w, c, d));
  CHECK(c.count == 1);
  CHECK(c.straight == 0);
  ResolveReport rr;
  DrivePolicy p;
  REQUIRE_OK(drive_to_surface(s, w, p, 3, o, rr, d));
  CHECK(rr.resolved);
  CHECK(rr.steps == 3);
  CHECK(count_live_hexes(s) == 64);
  CHECK(s.quad_nodes.size() == 96);
  CHECK(s.dual.num_sheets() == 12);
  CHECK(s.dual.num_loops() == 12);
  CHECK(s.dual.num_chords() == 48);
  CHECK(two_cell_histogram(s) == regular);
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);

  // The surface wedge itself is resolved by driving at once: its blade is on the surface, so
  // driving opens it into a quad (the collapse read backwards).
  Stc t;
  build_box(t);
  REQUIRE_OK(collapse_face(t, half_face(HexId(box_hex(2, 1, 3)), 5), 1, o, st, d));
  REQUIRE_OK(drive_candidates(t, st.next, c, d));
  CHECK(c.can_open);
  CHECK(c.count == 0);
  REQUIRE_OK(drive_to_surface(t, st.next, p, 1, o, rr, d));
  CHECK(rr.steps == 1);
  CHECK(count_live_hexes(t) == 64);
  CHECK(two_cell_histogram(t) == regular);
}
