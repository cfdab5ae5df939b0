// Tests of the boundary pillow: a box's STC pillowed keeps its boundary and validates, the
// default leaves a woven box an exact grid, and a plantri mesh with inverted hexes gets fewer,
// its pillowed mesh checked against the boundary of the unpillowed one.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "stc/check/check.h"
#include "stc/geom/mesh_check.h"
#include "stc/geom/pillow.h"
#include "stc/io/surface_io.h"
#include "stc/stc.h"
#include "support/box.h"

using namespace stc;

namespace {

bool have(const char* path) {
  FILE* f = fopen(path, "r");
  if (!f) return false;
  fclose(f);
  return true;
}

stc_weave_report weave(stc_context* ctx, const char* surface, int pillow, int layers = 0) {
  REQUIRE(stc_read_mesh(ctx, surface, STC_FORMAT_AUTO) == STC_OK);
  stc_weave_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.allow_wedges = 1;
  o.boundary_pillow = pillow;
  o.pillow_layers = layers;
  stc_weave_report r;
  memset(&r, 0, sizeof r);
  r.struct_size = sizeof r;
  REQUIRE_MESSAGE(stc_weave(ctx, &o, &r) == STC_OK, stc_errmsg(ctx));
  REQUIRE(stc_check(ctx) == STC_OK);
  return r;
}

stc_smooth_report smooth(stc_context* ctx) {
  stc_smooth_report r;
  memset(&r, 0, sizeof r);
  r.struct_size = sizeof r;
  REQUIRE(stc_smooth(ctx, nullptr, &r) == STC_OK);
  REQUIRE(stc_check(ctx) == STC_OK);
  return r;
}

stc_mesh_check check_file(stc_context* ctx, const std::string& exo, const std::string& surface) {
  stc_write_options w;
  memset(&w, 0, sizeof w);
  w.struct_size = sizeof w;
  w.overwrite = 1;
  REQUIRE(stc_write_exodus(ctx, exo.c_str(), &w) == STC_OK);
  stc_mesh_check mc;
  memset(&mc, 0, sizeof mc);
  mc.struct_size = sizeof mc;
  REQUIRE(stc_check_mesh_file(ctx, exo.c_str(), surface.c_str(), &mc) == STC_OK);
  return mc;
}

}  // namespace

TEST_CASE("pillow_boundary: a box's STC gets one hex per boundary quad, the same quads, valid") {
  Mesh m;
  REQUIRE(testmesh::make_box(m, 3, 3, 3));
  Stc s;
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
  geom::BoundaryShape shape;
  REQUIRE(geom::boundary_shape(s, 0.2, shape, d) == Status::ok);
  CHECK(shape.hexes == 27);
  CHECK(shape.two_boundary_faces == 20);  // 8 corner hexes (3 faces), 12 edge hexes (2)
  CHECK(shape.fixed_bad == 0);            // right angles
  CHECK(shape.min_fixed_corner == doctest::Approx(1.0));
  const IdVec<QuadId, Quad4> quads0 = [&] {
    IdVec<QuadId, Quad4> q;
    REQUIRE(q.copy_from(s.quad_nodes));
    return q;
  }();
  const size_t nodes0 = s.node_xyz.size();
  WedgeOptions wo;
  geom::BoundaryPillowOptions po;
  geom::BoundaryPillowReport r;
  REQUIRE_MESSAGE(geom::pillow_boundary(s, po, wo, r, d) == Status::ok, d.message());
  CHECK(r.hexes_before == 27);
  CHECK(r.hexes_after == 27 + 54);
  CHECK(r.layers == 1);
  CHECK(r.nodes_added == 56);  // the 4^3 - 2^3 boundary nodes
  CHECK(check_stc(s, d) == Status::ok);
  REQUIRE(s.quad_nodes.size() == quads0.size());
  for (QuadId q : s.quad_nodes.ids())
    for (int k = 0; k < 4; ++k) CHECK(s.quad_nodes[q].n[k] == quads0[q].n[k]);
  for (uint32_t v = 0; v < nodes0; ++v) {  // no node that was there moved
    CHECK(s.node_xyz[NodeId(v)].x == m.xyz[NodeId(v)].x);
    CHECK(s.node_xyz[NodeId(v)].y == m.xyz[NodeId(v)].y);
    CHECK(s.node_xyz[NodeId(v)].z == m.xyz[NodeId(v)].z);
  }
  // The inner copy of corner (0,0,0) goes 0.3 of its mean edge (1) along the diagonal.
  const double t = 0.3 / std::sqrt(3.0);
  bool found = false;
  for (uint32_t v = uint32_t(nodes0); v < s.node_xyz.size(); ++v) {
    const Vec3 p = s.node_xyz[NodeId(v)];
    found |= std::fabs(p.x - t) < 1e-12 && std::fabs(p.y - t) < 1e-12 && std::fabs(p.z - t) < 1e-12;
  }
  CHECK(found);
  // A second layer under the first: 54 more hexes, still valid.
  geom::BoundaryPillowReport r2;
  REQUIRE(geom::pillow_boundary(s, po, wo, r2, d) == Status::ok);
  CHECK(r2.hexes_after == 27 + 2 * 54);
  CHECK(check_stc(s, d) == Status::ok);
}

TEST_CASE("boundary pillow: the default leaves a woven box an exact grid") {
  const std::string box = std::string(STC_SOURCE_DIR) + "/examples/data/box_3x3x3.obj";
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  const stc_weave_report r = weave(ctx, box.c_str(), STC_PILLOW_WHEN_NEEDED);
  CHECK(r.pillow_layers == 0);
  CHECK(r.hexes == 27);
  CHECK(r.hexes_before_pillow == 27);
  CHECK(r.boundary_bad_hexes == 0);
  CHECK(r.trial_seconds == 0);  // no trial: nothing inverted, no bad fixed corner
  const stc_smooth_report sr = smooth(ctx);
  CHECK(sr.min_scaled_jacobian_after == 1.0);
  const stc_mesh_check mc = check_file(ctx, std::string(STC_BINARY_DIR) + "/pillow_box.exo", box);
  CHECK(mc.valid == 1);
  CHECK(mc.min_scaled_jacobian == 1.0);
  CHECK(mc.max_scaled_jacobian == 1.0);
  // Always: pillowed, valid, the same boundary.
  const stc_weave_report a = weave(ctx, box.c_str(), STC_PILLOW_ALWAYS);
  CHECK(a.pillow_layers == 2);  // pillow_layers 0: two
  CHECK(a.hexes == 27 + 2 * 54);
  smooth(ctx);
  const stc_mesh_check ma = check_file(ctx, std::string(STC_BINARY_DIR) + "/pillow_box2.exo", box);
  CHECK(ma.valid == 1);
  CHECK(ma.inverted_hexes == 0);
  // Bad option values are refused.
  REQUIRE(stc_read_mesh(ctx, box.c_str(), STC_FORMAT_AUTO) == STC_OK);
  stc_weave_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.boundary_pillow = 3;
  CHECK(stc_weave(ctx, &o, nullptr) == STC_ERROR_INVALID_ARGUMENT);
  o.boundary_pillow = 0;
  o.pillow_layers = 5;
  CHECK(stc_weave(ctx, &o, nullptr) == STC_ERROR_INVALID_ARGUMENT);
  stc_context_destroy(ctx);
}

TEST_CASE("boundary pillow: a plantri mesh with inverted hexes gets fewer, same boundary") {
  const char* f = STC_SHARED_DIR "/surfaces/plantri/c3_F12_00002.obj";
  if (!have(f)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  const std::string dir = STC_BINARY_DIR;
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  // Without the pillow: 4 hexes, inverted after smoothing. The boundary as resolution left it.
  const stc_weave_report off = weave(ctx, f, STC_PILLOW_OFF);
  CHECK(off.pillow_layers == 0);
  const std::string surf = dir + "/pillow_plantri_surface.obj";
  REQUIRE(stc_write_boundary_obj(ctx, surf.c_str(), 1) == STC_OK);
  const stc_smooth_report s_off = smooth(ctx);
  REQUIRE(s_off.inverted_after > 0);
  const stc_mesh_check m_off = check_file(ctx, dir + "/pillow_plantri_off.exo", surf);
  // (its inverted count only: smoothing slid the new boundary nodes off surf's positions)

  for (int mode : {STC_PILLOW_WHEN_NEEDED, STC_PILLOW_ALWAYS}) {
    CAPTURE(mode);
    const stc_weave_report on = weave(ctx, f, mode);
    // When needed: one layer leaves no inverted hex, so no second is tried. Always: two.
    const size_t layers = mode == STC_PILLOW_ALWAYS ? 2 : 1;
    CHECK(on.pillow_layers == layers);
    CHECK(on.hexes_before_pillow == off.hexes);
    // Before smoothing, the pillowed mesh is bounded by exactly the unpillowed boundary.
    const stc_mesh_check b = check_file(ctx, dir + "/pillow_plantri_raw.exo", surf);
    CHECK_MESSAGE(b.valid == 1, b.message);
    CHECK(b.input_quads_missing == 0);
    CHECK(b.extra_boundary_quads == 0);
    CHECK(on.hexes == off.hexes + layers * b.boundary_quads);  // a hex per boundary quad and layer
    const stc_smooth_report s_on = smooth(ctx);
    CHECK(s_on.inverted_after < s_off.inverted_after);
    const std::string surf_on = dir + "/pillow_plantri_surface_on.obj";
    REQUIRE(stc_write_boundary_obj(ctx, surf_on.c_str(), 1) == STC_OK);
    const stc_mesh_check c = check_file(ctx, dir + "/pillow_plantri_on.exo", surf_on);
    CHECK_MESSAGE(c.valid == 1, c.message);
    CHECK(c.inverted_hexes == s_on.inverted_after);
    CHECK(c.inverted_hexes < m_off.inverted_hexes);
    if (mode == STC_PILLOW_WHEN_NEEDED) {
      CHECK(on.boundary_bad_hexes > 0);
      CHECK(on.trial_inverted == s_off.inverted_after);
      CHECK(on.trial_inverted_pillowed[0] == s_on.inverted_after);
    }
  }
  stc_context_destroy(ctx);
}
