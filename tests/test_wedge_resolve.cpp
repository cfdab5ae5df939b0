// The resolution pass after weaving (resolve_wedges, paper Section 5): wedges made in a 4x4x4 box
// resolved by collapsing, by driving and by the default; the surface-preserving mode; woven
// plantri surfaces through the C API. The validator runs after every single step.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/geom/mesh_check.h"
#include "stc/geom/surface_place.h"
#include "stc/io/surface_io.h"
#include "stc/stc.h"
#include "stc/wedge/wedge.h"
#include "support/box.h"
#include "support/wedge_fixtures.h"
#include "support/written_mesh.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

using Validator = wedgetest::StepValidator;

ResolutionReport run(Stc& s, ResolveStrategy strategy, Validator& v, Status want = Status::ok) {
  ResolveOptions o;
  o.strategy = strategy;
  o.wedge.on_step = &Validator::on_step;
  o.wedge.user = &v;
  ResolutionReport r;
  Diag d;
  const Status st = resolve_wedges(s, o, r, d);
  if (st != want) FAIL_CHECK(std::string(d.message()));
  CHECK(st == want);
  printf("%-20s wedges %u collapsed %u driven %u met %u undone %u steps %u cases %u/%u/%u "
         "degree-2 %u removed %u collapsed/opened quads %u/%u boundary -%u +%u hexes %+d "
         "(%d validated steps)\n",
         resolve_strategy_name(strategy), r.wedges, r.collapsed, r.driven, r.met, r.drives_undone,
         r.steps, r.cases[1], r.cases[2], r.cases[3], r.degree2_found, r.degree2_removed,
         r.quads_collapsed, r.quads_opened, r.quads_removed, r.quads_added, r.hexes_delta, v.steps);
  return r;
}

}  // namespace

TEST_CASE("resolve: two wedges of an interior face, collapsed to the surface") {
  Stc s;
  box_two_wedges(s);
  Validator v;
  const ResolutionReport r = run(s, ResolveStrategy::collapse_only, v);
  CHECK(v.errors.empty());
  CHECK(r.wedges == 2);
  CHECK(r.collapsed + r.met == 2);
  CHECK(r.driven == 0);
  CHECK(v.steps >= 2);
  CHECK(count_live_hexes(s) == 60);  // the chord (1,1,*) of four hexes went
  CHECK(r.quads_collapsed == 2);     // its two end quads
  CHECK(r.quads_opened == 0);
  CHECK(r.quads_removed >= 2);       // and the quads around them lost a merged node
  CHECK(r.quads_removed == r.quads_added + 2);
  CHECK(r.changes.size() == r.quads_removed + r.quads_added);
  CHECK(r.degree2_found - r.degree2_removed == 0);
  check_resolved(s);
}

TEST_CASE("resolve: the wedge of a collapsed surface face, driven to the surface") {
  Stc s;
  box_one_wedge(s);
  Validator v;
  const ResolutionReport r = run(s, ResolveStrategy::drive_only, v);
  CHECK(v.errors.empty());
  CHECK(r.wedges == 1);
  CHECK(r.driven == 1);
  CHECK(r.collapsed == 0);
  CHECK(r.hexes_delta >= 0);               // driving adds hexes (none when opened at once)
  CHECK(r.quads_opened == 1);              // the wedge opens a surface quad
  CHECK(r.quads_added == r.quads_removed + 1);
  CHECK(r.cases[1] + r.cases[2] + r.cases[3] >= 1);
  CHECK(count_live_hexes(s) == 63 + uint32_t(r.hexes_delta) + 1);
  check_resolved(s);
}

TEST_CASE("resolve: drive-only on the two wedges of an interior face succeeds or changes nothing") {
  Stc s;
  box_two_wedges(s);
  StcSnapshot snap;
  Diag d;
  REQUIRE_OK(snap.save(s, d));
  ResolveOptions o;
  o.strategy = ResolveStrategy::drive_only;
  ResolutionReport r;
  const Status st = resolve_wedges(s, o, r, d);
  printf("drive-only, two wedges sharing an apex: %s %s\n", status_name(st), st == Status::ok ? "" : d.message());
  if (st == Status::ok) {
    check_resolved(s);
  } else {
    CHECK(std::string(d.message()).find("resolving the wedge at hex") != std::string::npos);
    CHECK(snap.same_as(s));
  }
}

TEST_CASE("resolve: the default drives, and collapses only when stuck") {
  Stc s;
  box_one_wedge(s);
  Validator v;
  const ResolutionReport r = run(s, ResolveStrategy::drive_then_collapse, v);
  CHECK(v.errors.empty());
  CHECK(r.wedges == 1);
  CHECK(r.driven + r.collapsed == 1);
  CHECK(r.collapsed == r.drives_undone);
  check_resolved(s);
}

TEST_CASE("resolve: surface-preserving mode refuses a resolution that changes the surface") {
  Stc s;
  box_one_wedge(s);
  StcSnapshot snap;
  Diag d;
  REQUIRE_OK(snap.save(s, d));
  ResolveOptions o;
  o.preserve_surface = true;
  ResolutionReport r;
  const Status st = resolve_wedges(s, o, r, d);
  CHECK(st == Status::unsupported);
  const std::string msg = d.message();
  CHECK_MESSAGE(msg.find("surface must be preserved") != std::string::npos, msg);
  CHECK_MESSAGE(msg.find("hex ") != std::string::npos, msg);  // the wedge is named
  CHECK(snap.same_as(s));                                     // nothing changed
  CHECK(count_wedge_hexes(s) == 1);
}

TEST_CASE("resolve: drive-only fails naming the wedge when every drive is stuck, and changes nothing") {
  // A wedge on a column of one hex at a box corner cannot be driven: its blade wraps the
  // corner (Figure 13). Look for a surface face whose wedge no drive gets through.
  bool found = false;
  for (uint32_t h = 0; h < 64 && !found; ++h)
    for (uint32_t f = 0; f < 6 && !found; ++f) {
      Stc s;
      build_box(s);
      if (!s.link[half_face(HexId(h), f)].is_quad()) continue;
      Diag d;
      WedgeOptions wo;
      WedgeStep st;
      if (collapse_face(s, half_face(HexId(h), f), 0, wo, st, d) != Status::ok) continue;
      StcSnapshot snap;
      REQUIRE_OK(snap.save(s, d));
      ResolveOptions o;
      o.strategy = ResolveStrategy::drive_only;
      ResolutionReport r;
      const Status rs = resolve_wedges(s, o, r, d);
      if (rs == Status::ok) continue;
      found = true;
      printf("drive-only on the wedge of hex %u face %u: %s %s\n", h + 1, f + 1, status_name(rs),
             d.message());
      CHECK(rs == Status::wedge_stuck);
      CHECK(std::string(d.message()).find("resolving the wedge at hex") != std::string::npos);
      CHECK(snap.same_as(s));
    }
  if (!found) MESSAGE("every surface-face wedge of the 4x4x4 box could be driven");
}

TEST_CASE("resolve: the C API weaves plantri surfaces and resolves their wedges") {
  // Two wedge-free weaves and three with two wedges each (driven out, opening surface quads).
  const char* files[] = {STC_SHARED_DIR "/surfaces/plantri/c3_F10_00002.obj",
                         STC_SHARED_DIR "/surfaces/plantri/c3_F14_00057.obj",
                         STC_SHARED_DIR "/surfaces/plantri/c3_F10_00001.obj",
                         STC_SHARED_DIR "/surfaces/plantri/c3_F12_00002.obj",
                         STC_SHARED_DIR "/surfaces/plantri/c3_F14_00010.obj"};
  FILE* probe = fopen(files[0], "r");
  if (!probe) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  fclose(probe);
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  size_t resolved = 0, woven = 0;
  for (const char* f : files) {
    REQUIRE(stc_read_mesh(ctx, f, STC_FORMAT_AUTO) == STC_OK);
    stc_weave_options o;
    memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.allow_wedges = 1;
    o.max_seconds = 600;  // a guard only: the ASan build on a loaded machine took over 30 s
    stc_weave_report rep;
    memset(&rep, 0, sizeof rep);
    rep.struct_size = sizeof rep;
    const stc_status st = stc_weave(ctx, &o, &rep);
    printf("%s: %s hexes %zu wedges %zu collapsed %zu driven %zu degree-2 %zu/%zu surface "
           "-%zu +%zu%s%s\n",
           f, stc_status_name(st), rep.hexes, rep.wedges_formed, rep.wedges_collapsed,
           rep.wedges_driven, rep.degree2_removed, rep.degree2_formed, rep.surface_quads_removed,
           rep.surface_quads_added, st ? ": " : "", st ? stc_errmsg(ctx) : "");
    CHECK_MESSAGE(st == STC_OK, (std::string(f) + ": " + stc_errmsg(ctx)));
    if (st != STC_OK) continue;
    ++woven;
    resolved += rep.wedges_formed == rep.wedges_collapsed + rep.wedges_driven + rep.wedges_met;
    CHECK(rep.surface_changed == (rep.surface_quads_removed + rep.surface_quads_added > 0));
    // The written mesh is valid, bounded by the input surface exactly when it did not change,
    // and by the boundary stc_write_boundary_obj writes in any case.
    const testmesh::WrittenMesh w = testmesh::write_and_check(ctx, "resolve_test");
    stc_mesh_check mc = w.check;
    CHECK_MESSAGE(mc.valid == 1, mc.message);
    if (!rep.surface_changed) {
      REQUIRE(stc_check_mesh_file(ctx, w.exo.c_str(), f, &mc) == STC_OK);
      CHECK_MESSAGE(mc.valid == 1, mc.message);
    } else {
      // Issue 6: the nodes of a modified surface are on the input surface, and all but the
      // new ones are input nodes at their input coordinates exactly.
      Mesh in, out;
      Diag d;
      REQUIRE(read_obj(f, in, d) == Status::ok);
      REQUIRE(read_obj(w.obj.c_str(), out, d) == Status::ok);
      geom::SurfaceProjector surf;
      REQUIRE(surf.build(in.xyz, in.quads, d) == Status::ok);
      size_t exact = 0, on_surface = 0, boundary_nodes = 0;
      std::vector<char> seen(out.xyz.size(), 0);
      for (QuadId q : out.quads.ids())
        for (int i = 0; i < 4; ++i) seen[out.quads[q].n[i].idx()] = 1;
      for (NodeId v : out.xyz.ids()) {
        if (!seen[v.idx()]) continue;
        ++boundary_nodes;
        const Vec3 p = out.xyz[v];
        for (NodeId u : in.xyz.ids())
          if (p.x == in.xyz[u].x && p.y == in.xyz[u].y && p.z == in.xyz[u].z) {
            ++exact;
            break;
          }
        const Vec3 y = surf.project(p);
        on_surface += std::sqrt((y.x - p.x) * (y.x - p.x) + (y.y - p.y) * (y.y - p.y) +
                                (y.z - p.z) * (y.z - p.z)) <= 1e-9;
      }
      MESSAGE(std::string(f) << ": modified surface of " << boundary_nodes << " nodes, " << exact
                << " at input node coordinates exactly, " << on_surface << " on the input surface");
      CHECK(on_surface == boundary_nodes);
      CHECK(exact + rep.surface_quads_added >= boundary_nodes);  // new nodes are few
      CHECK(exact > 0);
    }
    remove(w.exo.c_str());
    remove(w.obj.c_str());
  }
  CHECK(resolved == woven);
  stc_context_destroy(ctx);
}
