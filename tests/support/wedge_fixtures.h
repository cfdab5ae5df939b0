// Shared pieces of the wedge tests (tests/test_wedge_*.cpp): REQUIRE_OK, the 4x4x4 box STC and
// its hex and node numbering, the woven gmsh sphere_coarse and cube_coarse, the per-step validation, and the checks of a resolved state.
// Header-only: only tests/test_*.cpp are compiled. Tests may use the standard library.
#pragma once
#include <doctest/doctest.h>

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

// A gmsh surface (name without .obj) woven by the weave's first closing; false, with a message,
// when the shared surfaces are absent.
inline bool weave_gmsh(const char* name, Stc& s) {
  Mesh m;
  Diag d;
  const std::string path = std::string(STC_SHARED_DIR "/surfaces/gmsh/") + name + ".obj";
  if (read_obj(path.c_str(), m, d) != Status::ok) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent");
    return false;
  }
  WeaveOptions plain;
  WeaveReport wr;
  REQUIRE_OK(weave(m, plain, s, wr, d));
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

}  // namespace wedgetest
}  // namespace stc
