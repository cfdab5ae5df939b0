// Collapsing (paper Section 5, Figures 11, 14, 17, 18): surface and interior faces collapsed into
// wedges and the wedges collapsed to the surface in a 4 x 4 x 4 box, validated after every step.
#include <doctest/doctest.h>

#include <cstdio>
#include <set>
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

// Every step: the validator (check_stc itself when no wedge is left, else the wedge-state
// validator, which runs check_stc in partial mode plus the wedge checks), and a log line.
struct Log {
  std::vector<WedgeStep> steps;
  std::vector<std::string> errors;
  bool print = true;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Log* l = static_cast<Log*>(u);
    wedgetest::validate_step(s, st, l->errors);
    l->steps.push_back(st);
    if (l->print)
      printf("  step %u %-22s hex %u: hexes %u quads %u sheets %u (self %u) loops %u wedges %u "
             "degree-2 %u%s%s\n",
             st.index + 1, wedge_op_name(st.op), st.hex.idx() + 1, st.hexes, st.quads, st.sheets,
             st.self_sheets, st.loops, st.wedges, st.degree2,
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

// The old sheet of every (hex, axis) slot.
std::vector<uint32_t> slot_sheets(const Stc& s) {
  std::vector<uint32_t> v(s.hex_nodes.size() * 3, 0xffffffffu);
  for (HexId h : s.hex_nodes.ids())
    if (s.hex_flags[h] & kHexAlive)
      for (int a = 0; a < 3; ++a) v[h.idx() * 3 + a] = s.dual.hex_sheet[h.idx() * 3 + a].idx();
  return v;
}

}  // namespace

TEST_CASE("collapse: a surface face of the 4x4x4 box, then its wedge to the far side (Figures 17, 18)") {
  Stc s;
  build_box(s);
  const std::vector<uint32_t> before = slot_sheets(s);
  CHECK(s.dual.num_sheets() == 12);
  CHECK(s.dual.num_loops() == 12);
  // The top face of column (1, 1): its chord runs down through hexes (1,1,3) .. (1,1,0).
  const HexId top(box_hex(1, 1, 3));
  const HalfFaceId face = half_face(top, 5);
  const ChordId chord = s.dual.hex_chord[top.idx() * 3 + 2];
  const uint32_t chord_len = s.dual.chord_steps.row_size(chord);
  CHECK(chord_len == 4);
  const SheetId sa = s.dual.chord_sheet_a[chord], sb = s.dual.chord_sheet_b[chord];
  CHECK(sa != sb);
  Log log;
  WedgeOptions o = opts(log);
  Diag d;
  WedgeStep st;
  printf("coarsen the box at hex %u face z+ (chord of %u hexes on sheets %u and %u)\n",
         top.idx() + 1, chord_len, sa.idx() + 1, sb.idx() + 1);
  REQUIRE_OK(collapse_face(s, face, 0, o, st, d));
  CHECK(st.loop_case == LoopCase::splice);  // Figure 14 case 3: two loops into one
  CHECK(st.loops == 11);
  CHECK(st.sheets == 11);  // the two sheets of the chord are spliced
  CHECK(st.wedges == 1);
  CHECK(st.quads == 95);
  ResolveReport rr;
  REQUIRE_OK(collapse_to_surface(s, st.next, o, rr, d));
  CHECK(rr.resolved);
  CHECK(rr.steps == chord_len);
  CHECK(rr.last_case == LoopCase::split);  // case 1 at the far side
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  CHECK(count_live_hexes(s) == 64 - chord_len);
  CHECK(count_wedge_hexes(s) == 0);
  CHECK(s.quad_nodes.size() == 94);
  CHECK(s.dual.num_loops() == 12);
  CHECK(s.dual.num_sheets() == 12);
  REQUIRE_OK(check_stc(s, 0, d));
  // Each final sheet through the removed chord's neighbourhood holds pieces of both old sheets.
  std::vector<std::set<uint32_t>> origin(s.dual.num_sheets());
  for (HexId h : s.hex_nodes.ids())
    if (s.hex_flags[h] & kHexAlive)
      for (int a = 0; a < 3; ++a) origin[s.dual.hex_sheet[h.idx() * 3 + a].idx()].insert(before[h.idx() * 3 + a]);
  int mixed = 0;
  for (size_t k = 0; k < origin.size(); ++k) {
    if (origin[k].size() > 1) {
      ++mixed;
      CHECK(origin[k] == std::set<uint32_t>{sa.idx(), sb.idx()});
    }
  }
  CHECK(mixed == 2);
  printf("  final: %u hexes, %zu sheets (%d made of pieces of old sheets %u and %u), %zu loops\n",
         count_live_hexes(s), s.dual.num_sheets(), mixed, sa.idx() + 1, sb.idx() + 1,
         s.dual.num_loops());
}

TEST_CASE("collapse: an interior face forms two wedges; each is collapsed to its side of the box") {
  Stc s;
  build_box(s);
  const std::vector<uint32_t> before = slot_sheets(s);
  Log log;
  WedgeOptions o = opts(log);
  Diag d;
  // The face between hexes (1,1,1) and (1,1,2): their chord is the column (1,1,*).
  const HexId lower(box_hex(1, 1, 1)), upper(box_hex(1, 1, 2));
  const SheetId sa = s.dual.chord_sheet_a[s.dual.hex_chord[lower.idx() * 3 + 2]];
  const SheetId sb = s.dual.chord_sheet_b[s.dual.hex_chord[lower.idx() * 3 + 2]];
  printf("collapse the interior face between hexes %u and %u\n", lower.idx() + 1, upper.idx() + 1);
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(lower, 5), 0, o, st, d));
  CHECK(st.op == WedgeOp::collapse_interior_face);
  CHECK(st.wedges == 2);
  CHECK(st.hexes == 64);
  CHECK(st.quads == 96);
  CHECK(st.loops == 12);   // the surface is untouched
  CHECK(st.sheets == 11);  // the two sheets through the chord are joined between the wedges
  CHECK(st.self_sheets == 1);
  CHECK(st.loop_case == LoopCase::none);
  const Wedge up = st.next, down = st.second;  // z up (base chord down) and z down
  CHECK(up.hex == lower);
  CHECK(down.hex == upper);
  CHECK(up.apex == down.apex);  // both wedges share the collapsed face's merged diagonal
  ResolveReport r1, r2;
  REQUIRE_OK(collapse_to_surface(s, up, o, r1, d));
  CHECK(r1.steps == 2);
  CHECK(r1.last_case == LoopCase::splice);  // two loops of the joined sheet spliced at the bottom
  CHECK(s.dual.num_loops() == 11);
  REQUIRE_OK(collapse_to_surface(s, down, o, r2, d));
  CHECK(r2.steps == 2);
  CHECK(r2.last_case == LoopCase::split);   // and split again at the top
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  CHECK(count_live_hexes(s) == 60);
  CHECK(s.dual.num_sheets() == 12);
  CHECK(s.dual.num_loops() == 12);
  REQUIRE_OK(check_stc(s, 0, d));
  int mixed = 0;
  std::vector<std::set<uint32_t>> origin(s.dual.num_sheets());
  for (HexId h : s.hex_nodes.ids())
    if (s.hex_flags[h] & kHexAlive)
      for (int a = 0; a < 3; ++a) origin[s.dual.hex_sheet[h.idx() * 3 + a].idx()].insert(before[h.idx() * 3 + a]);
  for (const auto& o2 : origin)
    if (o2.size() > 1) {
      ++mixed;
      CHECK(o2 == std::set<uint32_t>{sa.idx(), sb.idx()});
    }
  CHECK(mixed == 2);
}

TEST_CASE("collapse: refusals change nothing") {
  Stc s;
  build_box(s);
  Diag d;
  Log log;
  log.print = false;
  WedgeOptions o = opts(log);
  StcSnapshot before;
  REQUIRE_OK(before.save(s, d));
  WedgeStep st;
  // The corner column's top face along the diagonal through the box corner (kFaceCorners[z+] =
  // 4 5 6 7; diagonal 1 merges corners 5 and 7): corner 4 is the box corner, in three surface
  // quads, and would be left in two sharing two edges.
  const HalfFaceId corner_top = half_face(HexId(box_hex(0, 0, 3)), 5);
  CHECK(collapse_face(s, corner_top, 1, o, st, d) == Status::invalid_argument);
  MESSAGE(std::string(d.message()));
  CHECK(before.same_as(s));
  // Allowed, the wedge forms, but its side faces a and b meet at the box's vertical edge, where
  // both are on the surface: collapsing it would glue two surface quads together.
  WedgeOptions loose = o;
  loose.allow_surface_doublets = true;
  REQUIRE_OK(collapse_face(s, corner_top, 1, loose, st, d));
  StcSnapshot wedged;
  REQUIRE_OK(wedged.save(s, d));
  WedgeStep c;
  const Status refused = collapse_wedge(s, st.next, loose, c, d);
  CHECK(refused == Status::invalid_argument);
  MESSAGE(std::string(d.message()));
  CHECK(wedged.same_as(s));
  // The other diagonal collapses the corner column all the way.
  Stc u;
  build_box(u);
  REQUIRE_OK(collapse_face(u, corner_top, 0, o, st, d));
  ResolveReport rr;
  REQUIRE_OK(collapse_to_surface(u, st.next, o, rr, d));
  CHECK(count_live_hexes(u) == 60);
  // An interior face across the box's vertical edge column joins two surface nodes diagonally.
  Stc t;
  build_box(t);
  StcSnapshot tb;
  REQUIRE_OK(tb.save(t, d));
  const Status pinch = collapse_face(t, half_face(HexId(box_hex(0, 0, 1)), 5), 1, o, st, d);
  CHECK(pinch == Status::invalid_argument);
  MESSAGE(std::string(d.message()));
  CHECK(tb.same_as(t));
  CHECK(log.errors.empty());
}

TEST_CASE("collapse: a wedge given as the weaver records it (stc/weave/front.h WedgeRecord)") {
  Stc s;
  build_box(s);
  Diag d;
  Log log;
  log.print = false;
  WedgeOptions o = opts(log);
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(2, 2, 3)), 5), 1, o, st, d));
  // The record as Front::commit_glue fills it: side faces in local face order, the apex, and the
  // two blade ends.
  WedgeRecord r;
  r.hex = st.next.hex;
  r.z_face = st.next.z_face;
  r.base_face = st.next.base_face;
  int k = 0;
  for (uint32_t f = 0; f < 6; ++f)
    if (axis_of(f) != axis_of(r.z_face)) r.side_faces[k++] = uint8_t(f);
  r.blade_apex = st.next.apex;
  r.blade_ends[0] = st.next.blade_end[0];
  r.blade_ends[1] = st.next.blade_end[1];
  Wedge w;
  REQUIRE_OK(wedge_from_record(s, r, w, d));
  CHECK(w.hex == st.next.hex);
  CHECK(w.apex == st.next.apex);
  Vec<Wedge> all;
  REQUIRE_OK(find_wedges(s, all, d));
  REQUIRE(all.size() == 1);
  CHECK(all[0].hex == w.hex);
  WedgeRecord bad = r;
  bad.blade_apex = NodeId(0);
  CHECK(wedge_from_record(s, bad, w, d) == Status::invalid_argument);
  ResolveReport rr;
  REQUIRE_OK(collapse_to_surface(s, all[0], o, rr, d));
  CHECK(count_live_hexes(s) == 60);
  CHECK(log.errors.empty());
}

TEST_CASE("collapse: an interior face on a blind chord: the two wedges meet and the ring goes") {
  Mesh m;
  testmesh::extrude(testmesh::annulus(3, 8), 3, m);  // 3 rings x 8 sectors x 3 layers
  Stc s;
  Diag d;
  REQUIRE_OK(build_stc_from_hexes(m, s, d));
  const uint32_t hexes0 = count_live_hexes(s);
  // Hex 32 (ring 1, sector 0, layer 1, away from the surface): the chord running round.
  const HexId h0(1 * 24 + 1 * 8 + 0);
  uint32_t axis = 3;
  for (uint32_t a = 0; a < 3; ++a)
    if (s.dual.chord_flags[s.dual.hex_chord[h0.idx() * 3 + a]] & kChordBlind) axis = a;
  REQUIRE(axis < 3);
  const ChordId ring = s.dual.hex_chord[h0.idx() * 3 + axis];
  const uint32_t len = s.dual.chord_steps.row_size(ring);
  CHECK(len == 8);
  const size_t sheets0 = s.dual.num_sheets(), loops0 = s.dual.num_loops();
  Log log;
  WedgeOptions o = opts(log);
  WedgeStep st;
  printf("collapse an interior face of the blind chord through hex %u of an annulus (%u hexes)\n",
         h0.idx() + 1, hexes0);
  REQUIRE_OK(collapse_face(s, half_face(h0, 2 * axis + 1), 0, o, st, d));
  CHECK(st.wedges == 2);
  ResolveReport rr;
  REQUIRE_OK(collapse_to_surface(s, st.next, o, rr, d));
  CHECK(rr.resolved);
  CHECK(rr.steps == len - 1);  // the last step removes the meeting wedge too
  CHECK(count_wedge_hexes(s) == 0);
  CHECK(count_live_hexes(s) == hexes0 - len);
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  REQUIRE_OK(check_stc(s, 0, d));
  CHECK(s.quad_nodes.size() == 2 * 3 * 8 + 2 * 8 * 3);  // the surface is untouched
  CHECK(s.dual.num_loops() == loops0);
  printf("  ring removed: %u hexes, sheets %zu -> %zu, loops %zu -> %zu\n", count_live_hexes(s),
         sheets0, s.dual.num_sheets(), loops0, s.dual.num_loops());
}

TEST_CASE("collapse: a surface quad without the kept corner is refused, nothing changed") {
  // A state no operation makes (the quad on a hex face lost one of the face's nodes): the
  // quad's diagonal cannot be found, so the collapse must refuse before reading past the quad.
  Stc s;
  build_box(s);
  const HexId top(box_hex(1, 1, 3));
  const HalfFaceId face = half_face(top, 5);
  REQUIRE(s.link[face].is_quad());
  const QuadId q = s.link[face].quad();
  const NodeId p = s.hex_nodes[top].n[hex::kFaceCorners[5][0]];
  Quad4& qd = s.quad_nodes[q];
  for (int i = 0; i < 4; ++i)
    if (qd.n[i] == p) qd.n[i] = box_node(0, 0, 0);
  StcSnapshot before;
  Diag d;
  REQUIRE_OK(before.save(s, d));
  WedgeOptions o;
  o.validate = false;
  WedgeStep st;
  CHECK(collapse_face(s, face, 0, o, st, d) == Status::invalid_argument);
  char want[80];
  snprintf(want, sizeof want, "collapse_face: quad %u lost a corner", q.idx() + 1);
  CHECK(std::string(d.message()) == want);
  CHECK(before.same_as(s));
}

TEST_CASE("check_wedge_state: a mesh edge on two 2-cells away from the wedge is refused") {
  Stc s;
  build_box(s);
  Log log;
  log.print = false;
  WedgeOptions o = opts(log);
  Diag d;
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 3)), 5), 0, o, st, d));
  REQUIRE(count_wedge_hexes(s) == 1);
  REQUIRE_OK(check_wedge_state(s, d));
  // Interior node (1,2,2) replaced by (3,2,2), below the wedge: the edge (2,2,2)-(3,2,2) is now
  // held by the four hexes at i = 2 and, apart from them, by the four at i = 1: two 2-cells.
  const NodeId a = box_node(2, 2, 2), b = box_node(3, 2, 2), c = box_node(1, 2, 2);
  for (HexId h : s.hex_nodes.ids())
    for (NodeId& n : s.hex_nodes[h].n)
      if (n == c) n = b;
  for (QuadId q : s.quad_nodes.ids())
    for (NodeId& n : s.quad_nodes[q].n)
      if (n == c) n = b;
  REQUIRE_OK(build_wedge_dual(s, d));
  const Status v = check_wedge_state(s, d);
  CHECK(v == Status::invalid_stc);
  char want[160];
  snprintf(want, sizeof want,
           "invariant 'two-cell-distinct' broken: the mesh edge %u-%u is on two 2-cells and is "
           "no wedge's blade edge",
           a.idx() + 1, b.idx() + 1);
  CHECK(std::string(d.message()) == want);
}
