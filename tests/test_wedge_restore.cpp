// Restoring the input surface after a resolution that changed it (restore_input_surface, and
// resolve_wedges' surface-preserving mode): a refined box and a woven plantri surface restored
// (every step validated, the boundary compared with the input quads, the mesh checked), and a
// wedge the restore cannot place, refused with the STC unchanged and the wedge named.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/geom/mesh_check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

using Validator = wedgetest::StepValidator;

using QuadSet = std::vector<std::array<uint32_t, 4>>;

QuadSet quad_set(const IdVec<QuadId, Quad4>& quads) {
  QuadSet out;
  for (QuadId q : quads.ids()) {
    std::array<uint32_t, 4> k;
    for (int i = 0; i < 4; ++i) k[i] = quads[q].n[i].idx();
    std::sort(k.begin(), k.end());
    out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The mesh of s checked against the surface (coordinates and quads as node sets).
void check_against(const Stc& s, const Mesh& surface) {
  Mesh m;
  Diag d;
  REQUIRE_OK(stc_to_mesh(s, nullptr, m, d));
  geom::MeshCheckReport r;
  REQUIRE_OK(geom::check_hex_mesh(m, &surface, r, d));
  CHECK_MESSAGE(r.valid, r.message);
  CHECK(r.input_quads_missing == 0);
  CHECK(r.extra_boundary_quads == 0);
  CHECK(r.boundary_nodes_not_on_input == 0);
  printf("  mesh: %zu hexes, boundary %zu quads (input %zu), inverted %zu, min sj %.3f\n", r.hexes,
         r.boundary_quads, r.input_quads, r.quality.inverted, r.quality.min);
}

}  // namespace

TEST_CASE("restore: a refined box gets its surface back (the chord removed again)") {
  Stc s;
  build_box(s);
  Diag d;
  StcSnapshot input;
  REQUIRE_OK(input.save(s, d));
  const QuadSet before = quad_set(s.quad_nodes);
  Mesh surface;
  REQUIRE(surface.xyz.copy_from(s.node_xyz));
  REQUIRE(surface.quads.copy_from(s.quad_nodes));
  // A new chord from the top face: opened at node (2,2,4) and driven to the surface.
  EditOptions eo;
  eo.compact = false;
  eo.place_nodes = false;
  eo.remove_degree2 = false;
  EditReport er;
  REQUIRE_OK(refine(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(3, 2, 4), eo, er, d));
  REQUIRE(quad_set(s.quad_nodes) != before);
  const uint32_t input_nodes = static_cast<uint32_t>(input.node_xyz().size());

  Validator v;
  WedgeOptions wo;
  wo.on_step = &Validator::on_step;
  wo.user = &v;
  RestoreOptions ro;
  RestoreReport rr;
  REQUIRE_OK(restore_input_surface(s, input.quad_nodes(), input_nodes, input.node_xyz(), wo, ro,
                                   rr, d));
  printf("box refine: %u changed quads restored in %u moves (%u trials, longest path %u, %u "
         "relabels, %d validated steps)\n",
         rr.changes_start, rr.moves, rr.trials, rr.longest_path, rr.relabels, v.steps);
  CHECK(v.errors.empty());
  for (const std::string& e : v.errors) MESSAGE(e);
  CHECK(rr.changes_start > 0);
  CHECK(rr.changes_left == 0);
  CHECK(rr.moves >= 1);
  // The boundary is the input's, node for node.
  CHECK(quad_set(s.quad_nodes) == before);
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i) {
      const NodeId n = s.quad_nodes[q].n[i];
      CHECK(s.node_xyz[n].x == input.node_xyz()[n].x);
      CHECK(s.node_xyz[n].y == input.node_xyz()[n].y);
      CHECK(s.node_xyz[n].z == input.node_xyz()[n].z);
    }
  uint32_t found = 0, pillows = 0;
  REQUIRE_OK(remove_degree2(s, wo, &found, &pillows, d));
  REQUIRE_OK(compact_stc(s, d));
  CHECK(v.errors.empty());
  check_resolved(s);
  check_against(s, surface);
}

TEST_CASE("restore: a wedge whose resolution changes the surface and cannot be restored is "
          "refused, nothing changed, the wedge named") {
  // One wedge from collapsing the top surface quad of hex (1,1,3) of the 4x4x4 box: the
  // restore finds no pair of sites to undo (the message says how far it got).
  Stc s;
  build_box(s);
  Diag d;
  WedgeOptions wo;
  WedgeStep st;
  REQUIRE_OK(collapse_face(s, half_face(HexId(box_hex(1, 1, 3)), 5), 0, wo, st, d));
  REQUIRE(count_wedge_hexes(s) == 1);
  StcSnapshot snap;
  REQUIRE_OK(snap.save(s, d));
  Validator v;
  ResolveOptions o;
  o.preserve_surface = true;
  o.wedge.on_step = &Validator::on_step;
  o.wedge.user = &v;
  ResolutionReport r;
  const Status rs = resolve_wedges(s, o, r, d);
  const std::string msg = d.message();
  printf("refused: %s\n", msg.c_str());
  CHECK(rs == Status::unsupported);
  CHECK_MESSAGE(msg.find("surface must be preserved") != std::string::npos, msg);
  CHECK_MESSAGE(msg.find("restoring the input surface") != std::string::npos, msg);
  CHECK_MESSAGE(msg.find("hex 54 (apex node") != std::string::npos, msg);  // hex (1,1,3), 1-based
  CHECK(v.errors.empty());
  CHECK(snap.same_as(s));
  CHECK(count_wedge_hexes(s) == 1);
}

TEST_CASE("restore: a woven plantri surface whose wedges resolve only with a surface change is "
          "bounded by its input quads in surface-preserving mode") {
  const char* path = STC_SHARED_DIR "/surfaces/plantri/c3_F14_00010.obj";
  Mesh surface;
  Diag d;
  if (read_obj(path, surface, d) != Status::ok) {
    MESSAGE("skipped: " << path << " is absent");
    return;
  }
  // The weave rates its closings with the same options (preserving), then the resolution of
  // the closing it kept runs with the validator after every step.
  ResolveOptions o;
  o.preserve_surface = true;
  WeaveOptions wopt;
  wopt.resolve = &o;
  Stc s;
  WeaveReport wr;
  REQUIRE_OK(weave(surface, wopt, s, wr, d));
  REQUIRE(wr.wedges > 0);
  Validator v;
  o.wedge.on_step = &Validator::on_step;
  o.wedge.user = &v;
  ResolutionReport r;
  const Status rs = resolve_wedges(s, o, r, d);
  if (rs != Status::ok) FAIL_CHECK(std::string(d.message()));
  REQUIRE(rs == Status::ok);
  printf("c3_F14_00010: %zu wedges, %u hexes after, %u validated steps, surface events: %u "
         "quads collapsed, %u opened; boundary -%u +%u\n",
         wr.wedges, count_live_hexes(s), v.steps, r.quads_collapsed, r.quads_opened,
         r.quads_removed, r.quads_added);
  CHECK(v.errors.empty());
  for (const std::string& e : v.errors) MESSAGE(e);
  CHECK(r.changes.empty());
  // The restore's moves reached the surface (a resolution by meeting inside would not).
  CHECK(r.quads_collapsed + r.quads_opened > 0);
  check_resolved(s);
  check_against(s, surface);
}
