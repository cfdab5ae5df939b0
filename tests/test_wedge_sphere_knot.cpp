// The knot of four wedges in gmsh sphere_coarse's first closing (issue 5): which face of which
// wedge lies on which, why no step resolves it, what a pillow separating the wedges does, and
// that the knot search's budget is not what stops it; and the collapse that goes on through a
// wedge (WedgeStep::through) and on through a chain of them, on the sphere (where the chain
// takes the whole knot in one step and the knot comes back one layer out) and on c3_F14_00009.
// Every state validated.
#include <doctest/doctest.h>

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

// What face of which wedge a link reaches (wedge_fixtures.h).
std::string role(const Stc& s, const Vec<Wedge>& ws, Link l) { return wedge_role(s, ws, l); }

std::string base_role(const Stc& s, const Vec<Wedge>& ws, const Wedge& w) {
  return role(s, ws, s.link[half_face(w.hex, w.base_face)]);
}

std::string side_role(const Stc& s, const Vec<Wedge>& ws, const Wedge& w, int k) {
  return role(s, ws, s.link[half_face(w.hex, w.sides[k])]);
}

}  // namespace

TEST_CASE_FIXTURE(SphereKnot, "sphere knot: the four wedges, the faces they lie on, and the collapse left unhandled") {
  if (!ready) return;
  REQUIRE(count_live_hexes(s) == 943);
  REQUIRE(ws.size() == 4);
  const Wedge *w940 = wedge_at(ws, 940), *w941 = wedge_at(ws, 941), *w942 = wedge_at(ws, 942),
              *w943 = wedge_at(ws, 943);
  REQUIRE(w940);
  REQUIRE(w941);
  REQUIRE(w942);
  REQUIRE(w943);
  // 941 and 943: a blind chord collapsed from one face, the two bases facing each other, their
  // apexes over the same diagonal (they would meet in line).
  CHECK(base_role(s, ws, *w941) == "hex 943 base");
  CHECK(base_role(s, ws, *w943) == "hex 941 base");
  uint8_t zc[4], yc[4], pzc[4], pyc[4];
  wedge_corners(*w941, zc, yc);
  wedge_corners(*w943, pzc, pyc);
  const Hex8 &h941 = s.hex_nodes[w941->hex], &h943 = s.hex_nodes[w943->hex];
  CHECK(((h941.n[yc[0]] == h943.n[pyc[0]] && h941.n[yc[2]] == h943.n[pyc[2]]) ||
         (h941.n[yc[0]] == h943.n[pyc[2]] && h941.n[yc[2]] == h943.n[pyc[0]])));
  // 942 lies between them: its side pairs on a side pair of each (each collapse alone would glue
  // 942 to itself), its base on side b of 940.
  CHECK(side_role(s, ws, *w941, 0) == "hex 942 side a");
  CHECK(side_role(s, ws, *w941, 1) == "hex 942 side b");
  CHECK(side_role(s, ws, *w942, 2) == "hex 943 side b");
  CHECK(side_role(s, ws, *w942, 3) == "hex 943 side a");
  CHECK(base_role(s, ws, *w942) == "hex 940 side b");
  // 940's base chord runs into 941 through its side d: collapsing 940 would fold 941 a second
  // time (a hex crossed by two base chords), which a hex of the core cannot hold.
  CHECK(base_role(s, ws, *w940) == "hex 941 side d");
  CHECK(side_role(s, ws, *w943, 2) == "hex 940 side d");
  WedgeStep st;
  {
    WedgeOptions off = o;
    off.collapse_through_wedges = false;
    CHECK(collapse_wedge(s, *w940, off, st, d) == Status::unsupported);
    CHECK_MESSAGE(std::string(d.message()).find("whose base chord is another") != std::string::npos,
                  d.message());
  }
  // Through 941 alone: the face across it lies on the wedge 942 (so does the face that would
  // take 941's z: 941's side pair a-b lies on 942's).
  {
    WedgeOptions one = o;
    one.through_max = 1;
    CHECK(collapse_wedge(s, *w940, one, st, d) == Status::unsupported);
    CHECK_MESSAGE(std::string(d.message()).find("through the wedge hex 941: the face across (hex "
                                                "941) is on the wedge hex 942") != std::string::npos,
                  d.message());
  }
  // A chain (through_max) goes on through 942 and 943 (the folds moving out of 941 and 942 meet
  // on the face between them) to the plain hexes 937 and 939; its last merge, nodes 975 and 979,
  // folds the faces that open there but also a face of hex 933: refused, nothing changed.
  WedgeOptions chain = o;
  chain.through_max = 8;
  CHECK(collapse_wedge(s, *w940, chain, st, d) == Status::invalid_argument);
  CHECK_MESSAGE(std::string(d.message()).find("through the wedge hex 941: hex 933 also holds nodes "
                                              "975 and 979") != std::string::npos, d.message());
  for (const Wedge* w : {w941, w942, w943}) CHECK(collapse_wedge(s, *w, o, st, d) != Status::ok);
  // The three without 940: only because 942's base chord goes on into the wedge 940.
  const Wedge three[3] = {*w941, *w942, *w943};
  CHECK(collapse_wedge_knot(s, three, 3, o, st, d) == Status::unsupported);
  CHECK(snap.same_as(s));
  CHECK(v.steps == 0);
}

TEST_CASE_FIXTURE(SphereKnot, "sphere knot: a pillow separating 940 lets the other three collapse, and the same case comes back") {
  if (!ready) return;
  REQUIRE(ws.size() == 4);
  // A pillow around 941, 942 and 943 (the wedges stay inside it): none of them touches 940 now.
  const HexId set[3] = {HexId(940), HexId(941), HexId(942)};
  WedgeStep st;
  REQUIRE_OK(pillow_hexes(s, set, 3, o, st, d));
  CHECK(count_live_hexes(s) == 948);
  CHECK(count_wedge_hexes(s) == 4);
  Vec<Wedge> after;
  REQUIRE_OK(find_wedges(s, after, d));
  Vec<Wedge> three;
  for (const Wedge& w : after)
    if (w.hex.idx() + 1 != 940) REQUIRE(three.push_back(w));
  REQUIRE(three.size() == 3);
  for (const Wedge& w : three)
    for (int k = 0; k < 5; ++k) {
      const Link l = s.link[half_face(w.hex, k < 4 ? w.sides[k] : w.base_face)];
      CHECK_FALSE((l.is_half_face() && hex_of(l.half_face()).idx() + 1 == 940));
    }
  // The three collapse at once (the meeting bases go, the closed side paths go, 942's base
  // opens the next wedge in a pillow hex): two wedges are left, 940 and that one.
  WedgeOptions plain = o;
  plain.fold_knot_faces = false;
  REQUIRE_OK(collapse_wedge_knot(s, three.data(), three.size(), plain, st, d));
  CHECK(count_live_hexes(s) == 945);
  CHECK(count_wedge_hexes(s) == 2);
  CHECK_FALSE(st.resolved);
  CHECK(v.errors.empty());
  CHECK(v.steps == 2);
  // The new wedge's base lies on a side of 940: the same case, one layer out. Going on through
  // 940 is refused too: its second merge would make another hex degenerate.
  REQUIRE_OK(find_wedges(s, after, d));
  REQUIRE(after.size() == 2);
  const Wedge* nw = wedge_at(after, st.next.hex.idx() + 1);
  REQUIRE(nw);
  CHECK(base_role(s, after, *nw) == "hex 940 side b");
  REQUIRE_OK(snap.save(s, d));
  CHECK(collapse_wedge(s, *nw, o, st, d) == Status::invalid_argument);
  CHECK_MESSAGE(std::string(d.message()).find("through the wedge hex 940") != std::string::npos,
                d.message());
  CHECK(snap.same_as(s));
}

TEST_CASE_FIXTURE(SphereKnot, "sphere knot: driving 940 instead lets the other three collapse, and the same case comes back") {
  if (!ready) return;
  const Wedge* w940 = wedge_at(ws, 940);
  REQUIRE(w940);
  // 940 has one way to be driven, which forms a degree-2 2-cell.
  DriveCandidates c;
  REQUIRE_OK(drive_candidates(s, *w940, c, d));
  REQUIRE(c.count == 1);
  CHECK(c.c[0].doublet);
  WedgeStep st;
  REQUIRE_OK(drive_wedge(s, *w940, c.c[0], o, st, d));
  CHECK(st.degree2 == 1);
  // 940 is a plain hex now: 942's base chord no longer goes on into a wedge, and 941-943
  // collapse at once; 940 becomes the wedge of 942's base chord.
  Vec<Wedge> after;
  REQUIRE_OK(find_wedges(s, after, d));
  Vec<Wedge> three;
  for (const Wedge& w : after)
    if (w.hex.idx() + 1 >= 941 && w.hex.idx() + 1 <= 943) REQUIRE(three.push_back(w));
  REQUIRE(three.size() == 3);
  WedgeOptions plain = o;
  plain.fold_knot_faces = false;
  REQUIRE_OK(collapse_wedge_knot(s, three.data(), three.size(), plain, st, d));
  CHECK(count_wedge_hexes(s) == 2);
  CHECK(st.next.hex.idx() + 1 == 940);
  CHECK(v.errors.empty());
  CHECK(v.steps == 2);
  // The driven wedge's base now lies on a side of that wedge: the same case again, and going
  // on through 940 would make another hex degenerate.
  REQUIRE_OK(find_wedges(s, after, d));
  REQUIRE(after.size() == 2);
  const Wedge* driven = after[0].hex == st.next.hex ? &after[1] : &after[0];
  CHECK(base_role(s, after, *driven) == "hex 940 side b");
  REQUIRE_OK(snap.save(s, d));
  CHECK(collapse_wedge(s, *driven, o, st, d) == Status::invalid_argument);
  CHECK_MESSAGE(std::string(d.message()).find("through the wedge hex 940") != std::string::npos,
                d.message());
  CHECK(snap.same_as(s));
}

TEST_CASE_FIXTURE(SphereKnot, "sphere knot: the knot search runs out of paths, not of budget, after the knot collapses") {
  if (!ready) return;
  WedgeStep st;
  // With folds the whole knot collapses into four wedges sharing one apex (its base diagonals
  // all merge into one node); two of their base chords go on into one hex.
  REQUIRE_OK(collapse_wedge_knot(s, ws.data(), ws.size(), o, st, d));
  CHECK(v.errors.empty());
  Vec<Wedge> four;
  REQUIRE_OK(find_wedges(s, four, d));
  REQUIRE(four.size() == 4);
  for (const Wedge& w : four) CHECK(w.apex == four[0].apex);
  REQUIRE_OK(snap.save(s, d));
  // The search without the mesh-size bound: it stops before the budget (every path up to its
  // depth bound tried), with and without knot folds, and changes nothing.
  for (int folds = 0; folds < 2; ++folds) {
    CAPTURE(folds);
    ResolveOptions ro;
    ro.wedge = o;
    ro.search_trials = 2000;
    ro.search_work = 0;
    ro.knot_folds = folds != 0;
    ResolutionReport r;
    CHECK(resolve_wedges(s, ro, r, d) != Status::ok);
    CHECK(r.searched);
    CHECK(r.search_trials > 0);
    CHECK(r.search_trials < ro.search_trials);
    CHECK(snap.same_as(s));
  }
  CHECK(v.errors.empty());
}

namespace {

// Watches a resolution for collapses that went on through a second wedge (WedgeStep::through)
// and checks each state they leave.
struct ThroughWatch {
  StepValidator v;
  int through = 0;
  int chained = 0;  // through more than one wedge
  std::vector<std::string> errors;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    ThroughWatch* t = static_cast<ThroughWatch*>(u);
    StepValidator::on_step(&t->v, s, st);
    if (!st.through) return;
    ++t->through;
    if (st.through_wedges > 1) ++t->chained;
    if (st.op != WedgeOp::collapse_wedge) t->errors.push_back("a through step is no collapse");
    if (st.through_wedges < 1) t->errors.push_back("a through step went through no wedge");
    // The new wedges (none when both reached the surface) are live wedges as described, and the
    // collapsed hex is gone.
    Diag d;
    Wedge a, b;
    if ((st.next.hex.valid() && describe_wedge(s, st.next.hex, st.next.z_face, a, d) != Status::ok) ||
        (st.second.hex.valid() &&
         describe_wedge(s, st.second.hex, st.second.z_face, b, d) != Status::ok))
      t->errors.push_back(d.message());
    if (st.resolved == st.next.hex.valid()) t->errors.push_back("resolved but a wedge follows");
    if (s.hex_flags[st.hex] & kHexAlive) t->errors.push_back("the collapsed wedge hex is alive");
  }
};

}  // namespace

TEST_CASE_FIXTURE(SphereKnot, "sphere knot: the knot search goes on through wedges, every such state valid") {
  if (!ready) return;
  ThroughWatch t;
  ResolveOptions ro;
  ro.wedge.on_step = &ThroughWatch::on_step;
  ro.wedge.user = &t;
  ro.wedge.through_max = 8;
  ResolutionReport r;
  // Still no path within the default budget, with chains too; on the way, collapses through a
  // wedge, and through chains of them, are taken (each validated, and undone with the path).
  CHECK(resolve_wedges(s, ro, r, d) != Status::ok);
  CHECK(r.searched);
  CHECK(t.through > 0);
  CHECK(t.chained > 0);
  CHECK(t.v.errors.empty());
  CHECK(t.errors.empty());
  CHECK(snap.same_as(s));
}

namespace {

// What `stc weave` does with a plantri surface: closings tested with ro, the kept one (saved in
// `woven`) resolved, here again with t watching: every step valid, a mesh at the end. False
// when the shared surfaces are absent.
bool resolve_kept_closing(const char* name, const ResolveOptions& ro, Stc& s, StcSnapshot& woven,
                          ThroughWatch& t) {
  Mesh m;
  Diag d;
  const std::string path = std::string(STC_SHARED_DIR "/surfaces/plantri/") + name + ".obj";
  if (read_obj(path.c_str(), m, d) != Status::ok) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return false;
  }
  WeaveOptions wo;
  wo.resolve = &ro;
  WeaveReport wr;
  REQUIRE_OK(weave(m, wo, s, wr, d));
  CHECK(wr.closings_resolved > 0);
  REQUIRE_OK(woven.save(s, d));
  ResolveOptions ro2 = ro;
  ro2.wedge.on_step = &ThroughWatch::on_step;
  ro2.wedge.user = &t;
  ResolutionReport r;
  REQUIRE_OK(resolve_wedges(s, ro2, r, d));
  CHECK(t.v.errors.empty());
  CHECK(t.errors.empty());
  CHECK(r.collapsed + r.driven + r.met == r.wedges);
  check_resolved(s);
  return true;
}

}  // namespace

TEST_CASE("through: c3_F14_00009's kept closing resolves by collapses through wedges, every step valid") {
  ResolveOptions ro;
  Stc s;
  StcSnapshot woven;
  ThroughWatch t;
  if (!resolve_kept_closing("c3_F14_00009", ro, s, woven, t)) return;
  CHECK(t.through > 0);
  // Without the move that closing does not resolve.
  Diag d;
  REQUIRE_OK(woven.restore(s, d));
  ResolveOptions off = ro;
  off.wedge.collapse_through_wedges = false;
  ResolutionReport r2;
  CHECK(resolve_wedges(s, off, r2, d) != Status::ok);
  CHECK(woven.same_as(s));
}

TEST_CASE_FIXTURE(SphereKnot, "sphere knot: with face folds the chain takes the whole knot in one step, and four wedges come back around one apex") {
  if (!ready) return;
  const Wedge* w940 = wedge_at(ws, 940);
  REQUIRE(w940);
  ThroughWatch t;
  o.on_step = &ThroughWatch::on_step;
  o.user = &t;
  o.through_max = 8;
  o.through_fold_faces = true;
  WedgeStep st;
  REQUIRE_OK(collapse_wedge(s, *w940, o, st, d));
  CHECK(st.through);
  CHECK(st.through_wedges == 3);  // 941, 942, 943
  CHECK_FALSE(st.resolved);
  CHECK(t.v.steps == 1);
  CHECK(t.v.errors.empty());
  CHECK(t.errors.empty());
  CHECK(count_live_hexes(s) == 939);
  // The two wedges that open (937, 939) and the two of the face of 933 that the last merge folds
  // (933, 935): four around the one apex that merge kept (the folding knot collapse of the four
  // also leaves four wedges around one apex, in other hexes).
  Vec<Wedge> after;
  REQUIRE_OK(find_wedges(s, after, d));
  REQUIRE(after.size() == 4);
  for (const Wedge& w : after) CHECK(w.apex == after[0].apex);
  uint32_t hexes[4];
  for (int k = 0; k < 4; ++k) hexes[k] = after[k].hex.idx() + 1;
  CHECK(hexes[0] == 933);
  CHECK(hexes[1] == 935);
  CHECK(hexes[2] == 937);
  CHECK(hexes[3] == 939);
  // Of the four, only 933 collapses on (validated); the other three would make another hex
  // degenerate, as at the start, one layer out. Each refusal changes nothing.
  StcSnapshot four;
  REQUIRE_OK(four.save(s, d));
  for (const Wedge& w : after) {
    CAPTURE(w.hex.idx() + 1);
    const Status cs = collapse_wedge(s, w, o, st, d);
    if (w.hex.idx() + 1 == 933) {
      CHECK(cs == Status::ok);
      CHECK(t.v.errors.empty());
      REQUIRE_OK(four.restore(s, d));
    } else {
      CHECK(cs == Status::invalid_argument);
      CHECK_MESSAGE(std::string(d.message()).find("also holds nodes") != std::string::npos,
                    d.message());
      CHECK(four.same_as(s));
    }
  }
  REQUIRE_OK(snap.restore(s, d));
  CHECK(snap.same_as(s));
}

TEST_CASE("through: with chains, c3_F14_00032's kept closing resolves by a collapse through a chain of wedges, every step valid") {
  ResolveOptions ro;
  ro.wedge.through_max = 8;
  Stc s;
  StcSnapshot woven;
  ThroughWatch t;
  if (!resolve_kept_closing("c3_F14_00032", ro, s, woven, t)) return;
  CHECK(t.chained > 0);
}
