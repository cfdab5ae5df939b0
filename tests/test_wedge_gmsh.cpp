// Wedges of the gmsh surfaces (issues 5 and 6): the first closings of cube_coarse and
// sphere_coarse hold one knot of four wedges each, which no single step moves; the collapse of
// the sphere's knot at once (bases lying on sides of the knot, faces folded by its merges), every
// state validated, and what still stops both from resolving.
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

const std::string kGmsh = STC_SHARED_DIR "/surfaces/gmsh/";

// The weave's first closing (no closing tests, as `stc weave` keeps it when none resolves).
bool weave_first(const char* name, Stc& s, WeaveReport& wr) {
  Mesh m;
  Diag d;
  if (read_obj((kGmsh + name).c_str(), m, d) != Status::ok) return false;
  WeaveOptions plain;
  REQUIRE_OK(weave(m, plain, s, wr, d));
  return true;
}

bool same_core(const Stc& a, const Stc& b) {
  if (a.hex_nodes.size() != b.hex_nodes.size() || a.node_xyz.size() != b.node_xyz.size() ||
      a.quad_nodes.size() != b.quad_nodes.size())
    return false;
  return memcmp(a.hex_nodes.data(), b.hex_nodes.data(), a.hex_nodes.size() * sizeof(Hex8)) == 0 &&
         memcmp(a.hex_flags.data(), b.hex_flags.data(), a.hex_flags.size()) == 0 &&
         memcmp(a.node_xyz.data(), b.node_xyz.data(), a.node_xyz.size() * sizeof(Vec3)) == 0 &&
         memcmp(a.quad_nodes.data(), b.quad_nodes.data(), a.quad_nodes.size() * sizeof(Quad4)) == 0;
}

// Every wedge lies across a side or the base of another (one knot), and no single collapse,
// drive or opening of any of them is possible; nothing changes.
void check_stuck_knot(Stc& s, const Vec<Wedge>& ws) {
  Diag d;
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  WedgeOptions o;
  for (const Wedge& w : ws) {
    CAPTURE(w.hex.idx() + 1);
    bool glued = false;
    for (int k = 0; k < 5; ++k) {
      const Link l = s.link[half_face(w.hex, k < 4 ? w.sides[k] : w.base_face)];
      if (l.is_half_face() && (s.hex_flags[hex_of(l.half_face())] & kHexWedge)) glued = true;
    }
    CHECK(glued);
    WedgeStep st;
    CHECK(collapse_wedge(s, w, o, st, d) != Status::ok);
    DriveCandidates c;
    REQUIRE_OK(drive_candidates(s, w, c, d));
    CHECK_FALSE(c.can_open);
    for (uint32_t k = 0; k < c.count; ++k) CHECK(c.c[k].doublet);  // at most a doublet way
  }
  CHECK(snap.same_as(s));
}

// Weaves the named gmsh surface (false when ../shared is absent), checks that it closes with
// `hexes` hexes and a knot of four wedges that no single move resolves, and lists them in ws.
bool weave_stuck_knot(const char* name, uint32_t hexes, Stc& s, Vec<Wedge>& ws) {
  WeaveReport wr;
  if (!weave_first(name, s, wr)) return false;
  CHECK(wr.wedges == 4);
  REQUIRE(count_live_hexes(s) == hexes);
  Diag d;
  REQUIRE_OK(find_wedges(s, ws, d));
  REQUIRE(ws.size() == 4);
  check_stuck_knot(s, ws);
  return true;
}

}  // namespace

TEST_CASE("gmsh: sphere_coarse's knot of four wedges collapses at once into four one layer out") {
  Stc s;
  Vec<Wedge> ws;
  if (!weave_stuck_knot("sphere_coarse.obj", 943, s, ws)) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent");
    return;
  }
  Diag d;
  // Two bases lie on sides of the knot (940's on 941's side d, 942's on 940's side b), two face
  // each other (941, 943): collapsing all four folds the two faces at the ends of the base paths
  // and a face of a third hex whose nodes the merges join; the knot is gone, four wedges remain
  // around it, the surface is as it was.
  const size_t quads = s.quad_nodes.size();
  Stc s2;
  WeaveReport wr2;
  REQUIRE(weave_first("sphere_coarse.obj", s2, wr2));
  WedgeOptions o;
  WedgeStep st;
  // Without folds (what the knot search does by default) the knot is refused, nothing changed.
  {
    WedgeOptions plain = o;
    plain.fold_knot_faces = false;
    StcSnapshot snap;
    REQUIRE_OK(snap.save(s, d));
    CHECK(collapse_wedge_knot(s, ws.data(), ws.size(), plain, st, d) == Status::unsupported);
    CHECK(snap.same_as(s));
  }
  REQUIRE_OK(collapse_wedge_knot(s, ws.data(), ws.size(), o, st, d));
  std::vector<std::string> errors;
  validate_step(s, st, errors);
  CHECK(errors.empty());
  CHECK(count_live_hexes(s) == 939);
  CHECK(count_wedge_hexes(s) == 4);
  CHECK(s.quad_nodes.size() == quads);
  CHECK_FALSE(st.resolved);
  for (const Wedge& w : ws) CHECK((s.hex_flags[w.hex] & kHexAlive) == 0);
  Vec<Wedge> after;
  REQUIRE_OK(find_wedges(s, after, d));
  REQUIRE(after.size() == 4);
  bool listed = false;
  for (const Wedge& w : after) listed |= w.hex == st.next.hex;
  CHECK(listed);
  // Deterministic: the same again from a second weave.
  Vec<Wedge> ws2;
  REQUIRE_OK(find_wedges(s2, ws2, d));
  REQUIRE_OK(collapse_wedge_knot(s2, ws2.data(), ws2.size(), o, st, d));
  CHECK(same_core(s, s2));
}

TEST_CASE("gmsh: cube_coarse's knot does not collapse (a hex would be folded twice) and does not resolve") {
  Stc s;
  Vec<Wedge> ws;
  if (!weave_stuck_knot("cube_coarse.obj", 217, s, ws)) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent");
    return;
  }
  Diag d;
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  // Hex 213 is across the base of the wedge at hex 215 and at the end of the path from the base
  // of the wedge at hex 216 (on a side of the wedge at hex 214): it would get two wedge faces.
  WedgeOptions o;
  WedgeStep st;
  CHECK(collapse_wedge_knot(s, ws.data(), ws.size(), o, st, d) != Status::ok);
  CHECK_MESSAGE(std::string(d.message()).find("hex 213") != std::string::npos, d.message());
  CHECK(snap.same_as(s));
  // The resolution (one at a time, then the knot search within its budget) fails and changes
  // nothing.
  ResolveOptions ro;
  ResolutionReport r;
  CHECK(resolve_wedges(s, ro, r, d) != Status::ok);
  CHECK(r.searched);
  CHECK(r.search_trials > 0);
  CHECK(snap.same_as(s));
}
