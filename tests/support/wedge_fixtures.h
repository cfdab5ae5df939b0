// Shared pieces of the wedge tests (tests/test_wedge_*.cpp): REQUIRE_OK, the 4x4x4 box STC and
// its hex and node numbering, the woven gmsh sphere_coarse and cube_coarse (woven once per process)
// and the fixtures of their knots, the per-step validation, and the checks of a resolved state.
// Header-only: only tests/test_*.cpp are compiled. Tests may use the standard library.
#pragma once
#include <doctest/doctest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/geom/mesh_check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "box.h"

// REQUIRE that a Status is ok, printing the Diag `d` in scope when it is not.
#define REQUIRE_OK(expr)                                         \
  do {                                                           \
    const ::stc::Status st_ = (expr);                            \
    if (st_ != ::stc::Status::ok) FAIL_CHECK(std::string(d.message())); \
    REQUIRE(st_ == ::stc::Status::ok);                           \
  } while (0)

namespace stc {
namespace wedgetest {

// Hex (i,j,k) and node (i,j,k) of the 4x4x4 box of build_box.
inline uint32_t box_hex(uint32_t i, uint32_t j, uint32_t k) { return i + 4 * (j + 4 * k); }
inline NodeId box_node(uint32_t i, uint32_t j, uint32_t k) { return NodeId(i + 5 * (j + 5 * k)); }

inline void build_box(Stc& s) {
  Mesh m;
  REQUIRE(testmesh::make_box(m, 4, 4, 4));
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
}

// Two wedges from collapsing the interior face between hexes (1,1,1) and (1,1,2) of the box.
inline void box_two_wedges(Stc& s) {
  build_box(s);
  Diag d;
  WedgeOptions o;
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 1)), 5), 0, o, st, d));
  REQUIRE(count_wedge_hexes(s) == 2);
}

// One wedge from collapsing the top surface quad of hex (1,1,3) of the box.
inline void box_one_wedge(Stc& s) {
  build_box(s);
  Diag d;
  WedgeOptions o;
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 3)), 5), 0, o, st, d));
  REQUIRE(count_wedge_hexes(s) == 1);
}

// A gmsh surface (name without .obj) woven by the weave's first closing, once per process: the
// woven core is kept in a snapshot and each case restores it into its own Stc (restore rebuilds
// the dual by build_wedge_dual, the weave's own last step, so the state is the woven one bit for
// bit). A knot test weaves the same surface in most of its cases (1-3 s each in Release, some
// 50x that under ASan). Null, with a message, when the shared surfaces are absent.
inline const StcSnapshot* woven_gmsh(const char* name) {
  static std::map<std::string, std::unique_ptr<StcSnapshot>> woven;
  const auto it = woven.find(name);
  if (it != woven.end()) return it->second.get();
  Mesh m;
  Diag d;
  const std::string path = std::string(STC_SHARED_DIR "/surfaces/gmsh/") + name + ".obj";
  std::unique_ptr<StcSnapshot> snap;
  if (read_obj(path.c_str(), m, d) == Status::ok) {
    Stc s;
    WeaveOptions plain;
    WeaveReport wr;
    REQUIRE_OK(weave(m, plain, s, wr, d));
    snap.reset(new StcSnapshot);
    REQUIRE_OK(snap->save(s, d));
  }
  return (woven[name] = std::move(snap)).get();
}

// The woven gmsh surface (woven_gmsh) in s; false (the case is skipped) without the surfaces.
inline bool weave_gmsh(const char* name, Stc& s) {
  const StcSnapshot* w = woven_gmsh(name);
  if (!w) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent");
    return false;
  }
  Diag d;
  REQUIRE_OK(w->restore(s, d));
  return true;
}

// sphere_coarse and cube_coarse (144 quads) as `stc weave` keeps them: none of their tested
// closings resolves, so the first is kept.
inline bool weave_sphere_coarse(Stc& s) { return weave_gmsh("sphere_coarse", s); }
inline bool weave_cube_coarse(Stc& s) { return weave_gmsh("cube_coarse", s); }

// What face of which wedge of ws a link reaches: "hex N side a".."side d", "hex N base", "hex N
// z"; "hex N" for a hex that is no wedge of ws; "quad" or "open". (Hex numbers 1-based.)
inline std::string wedge_role(const Stc& s, const Vec<Wedge>& ws, Link l) {
  if (l.is_open()) return "open";
  if (l.is_quad()) return "quad";
  const HexId h = hex_of(l.half_face());
  const uint32_t f = local_face(l.half_face());
  const std::string r = "hex " + std::to_string(h.idx() + 1);
  for (const Wedge& w : ws) {
    if (w.hex != h) continue;
    if (f == w.base_face) return r + " base";
    if (f == w.z_face) return r + " z";
    for (int k = 0; k < 4; ++k)
      if (f == w.sides[k]) return r + " side " + char('a' + k);
  }
  return r;
}

// The validator of one step, from the test itself: check_wedge_state while wedges are left,
// check_stc once none is. A failure is appended to errors, named by the step's operation.
inline void validate_step(const Stc& s, const WedgeStep& st, std::vector<std::string>& errors) {
  Diag d;
  const Status v = count_wedge_hexes(s) ? check_wedge_state(s, d) : check_stc(s, 0, d);
  if (v != Status::ok) errors.push_back(std::string(wedge_op_name(st.op)) + ": " + d.message());
}

// WedgeOptions::on_step target counting the steps and validating each (validate_step).
struct StepValidator {
  int steps = 0;
  std::vector<std::string> errors;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    StepValidator* v = static_cast<StepValidator*>(u);
    validate_step(s, st, v->errors);
    ++v->steps;
  }
};

// The finished state: no wedge, the strict validator, and a valid hex mesh (the checks of
// hexcheck.py: combinatorics, edge rings, vertex links, no two hexes sharing two faces) that is
// a ball.
inline geom::MeshCheckReport check_resolved(const Stc& s) {
  CHECK(count_wedge_hexes(s) == 0);
  Mesh m;
  Diag d;
  REQUIRE_OK(check_stc(s, kCheckStrict, d));
  REQUIRE_OK(stc_to_mesh(s, nullptr, m, d));
  geom::MeshCheckReport r;
  REQUIRE_OK(geom::check_hex_mesh(m, nullptr, r, d));
  CHECK_MESSAGE(r.valid, r.message);
  CHECK(r.degenerate_hexes == 0);
  CHECK(r.bad_edges == 0);
  CHECK(r.bad_vertex_links == 0);
  CHECK(r.hex_pairs_sharing_2plus_faces == 0);
  CHECK(r.euler == 1);
  return r;
}

// The wedge of ws at hex `hex1` (1-based), or null.
inline const Wedge* wedge_at(const Vec<Wedge>& ws, uint32_t hex1) {
  for (const Wedge& w : ws)
    if (w.hex.idx() + 1 == hex1) return &w;
  return nullptr;
}

// The start of a case on a woven gmsh knot (a doctest fixture): the woven STC s, its wedges ws
// in hex order, the Diag d, snap saved from the woven state (for "nothing changed" and for
// going back), and options o validating every step with v. ready is false without the shared
// surfaces (the case then returns at once).
struct WovenKnot {
  Stc s;
  Vec<Wedge> ws;
  Diag d;
  StcSnapshot snap;
  StepValidator v;
  WedgeOptions o;
  bool ready = false;

  explicit WovenKnot(const char* name) {
    o.on_step = &StepValidator::on_step;
    o.user = &v;
    if (!weave_gmsh(name, s)) return;
    REQUIRE_OK(find_wedges(s, ws, d));
    REQUIRE_OK(snap.save(s, d));
    ready = true;
  }
};

// sphere_coarse's knot: 943 hexes, wedges 940-943 (test_wedge_sphere_*.cpp).
struct SphereKnot : WovenKnot {
  SphereKnot() : WovenKnot("sphere_coarse") {}
};

// cube_coarse's knot: 217 hexes, the four wedges 214-217 in that order (test_wedge_cube_knot.cpp).
struct CubeKnot : WovenKnot {
  CubeKnot() : WovenKnot("cube_coarse") {
    if (!ready) return;
    REQUIRE(count_live_hexes(s) == 217);
    REQUIRE(ws.size() == 4);
    for (uint32_t k = 0; k < 4; ++k) REQUIRE(ws[k].hex.idx() + 1 == 214 + k);
  }
};

}  // namespace wedgetest
}  // namespace stc
