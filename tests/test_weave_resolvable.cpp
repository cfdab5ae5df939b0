// Weave closings whose wedges resolve (WeaveOptions::resolve): plantri surfaces whose first
// closing does not resolve now weave into one that does (from the surface, or from a layer on
// it), validated; the test is deterministic;
// a surface with no resolvable closing in budget gets the first one, as without the option;
// boxes are untouched.
#include <doctest/doctest.h>

#include <cstring>
#include <string>

#include "stc/check/check.h"
#include "stc/geom/mesh_check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "tests/support/weave_surfaces.h"

namespace {

const std::string kPlantri = STC_SHARED_DIR "/surfaces/plantri/";

bool read_surface(const std::string& name, stc::Mesh& m) {
  stc::Diag d;
  return stc::read_obj((kPlantri + name).c_str(), m, d) == stc::Status::ok;
}

// The default strategy, each step validated (as stc_weave runs it), without the knot search:
// these surfaces were chosen for closings the one-at-a-time pass does not resolve (the search
// resolves some of them: tests/test_wedge_knots.cpp).
stc::ResolveOptions host_resolve() {
  stc::ResolveOptions ro;
  ro.wedge.validate = true;
  ro.search_trials = 0;
  return ro;
}

bool same_hexes(const stc::Stc& a, const stc::Stc& b) {
  if (a.hex_nodes.size() != b.hex_nodes.size() || a.node_xyz.size() != b.node_xyz.size())
    return false;
  for (stc::HexId h : a.hex_nodes.ids())
    if (memcmp(&a.hex_nodes[h], &b.hex_nodes[h], sizeof(stc::Hex8)) != 0 ||
        a.hex_flags[h] != b.hex_flags[h])
      return false;
  for (stc::NodeId v : a.node_xyz.ids())
    if (memcmp(&a.node_xyz[v], &b.node_xyz[v], sizeof(stc::Vec3)) != 0) return false;
  return true;
}

// The weave without closing tests (its first closing), whose wedges do not resolve.
void weave_unresolvable_first(const stc::Mesh& m, const stc::ResolveOptions& ro, stc::Stc& s0,
                              stc::WeaveReport& r0) {
  stc::Diag d;
  stc::WeaveOptions plain;
  REQUIRE(stc::weave(m, plain, s0, r0, d) == stc::Status::ok);
  stc::ResolutionReport rr0;
  CHECK(stc::resolve_wedges(s0, ro, rr0, d) != stc::Status::ok);  // s0 is left as it was
}

// The weave with its closings tested by resolve_wedges with ro (WeaveOptions::resolve).
void weave_testing_closings(const stc::Mesh& m, const stc::ResolveOptions& ro, stc::Stc& s,
                            stc::WeaveReport& r) {
  stc::Diag d;
  stc::WeaveOptions opt;
  opt.resolve = &ro;
  REQUIRE_MESSAGE(stc::weave(m, opt, s, r, d) == stc::Status::ok, d.message());
}

// Resolves the wedges of s: the result must be a valid hex mesh.
void resolve_to_valid_mesh(stc::Stc& s, const stc::ResolveOptions& ro, stc::ResolutionReport& rr) {
  stc::Diag d;
  REQUIRE_MESSAGE(stc::resolve_wedges(s, ro, rr, d) == stc::Status::ok, d.message());
  stc::Mesh hm;
  REQUIRE(stc::stc_to_mesh(s, nullptr, hm, d) == stc::Status::ok);
  stc::geom::MeshCheckReport mc;
  REQUIRE(stc::geom::check_hex_mesh(hm, nullptr, mc, d) == stc::Status::ok);
  CHECK_MESSAGE(mc.valid, mc.message);
}

}  // namespace

TEST_CASE("a plantri surface whose first closing does not resolve weaves into one that does") {
  stc::Mesh m;
  if (!read_surface("c3_F12_00008.obj", m)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  const stc::ResolveOptions ro = host_resolve();
  stc::Diag d;

  // Without the option: the first closing (2 wedges), whose resolution fails.
  stc::Stc s0;
  stc::WeaveReport r0;
  weave_unresolvable_first(m, ro, s0, r0);
  CHECK(r0.wedges == 2);
  CHECK(r0.closings_tested == 0);

  // With it: another closing with 2 wedges, which resolve (the surface changes).
  stc::Stc s;
  stc::WeaveReport r;
  weave_testing_closings(m, ro, s, r);
  CHECK(r.wedges == 2);
  CHECK(r.closings_tested > 1);
  CHECK(r.closings_resolved >= 1);
  CHECK(r.closing_kinds[2] == 1);
  CHECK(r.closing_kinds[0] + r.closing_kinds[1] + r.closing_kinds[3] == 0);
  CHECK_FALSE(same_hexes(s0, s));
  stc::ResolutionReport rr;
  resolve_to_valid_mesh(s, ro, rr);
  CHECK(rr.wedges == 2);
  CHECK(rr.collapsed + rr.driven + rr.met == 2);
  CHECK_FALSE(rr.changes.empty());
  CHECK(stc::count_live_hexes(s) == 4);
  CHECK(stc::check_stc(s, stc::kCheckStrict, d) == stc::Status::ok);

  // Deterministic: the same closing again, bit for bit, with the same trials.
  stc::Stc s2;
  stc::WeaveReport r2;
  weave_testing_closings(m, ro, s2, r2);
  stc::Stc s3;
  stc::WeaveReport r3;
  weave_testing_closings(m, ro, s3, r3);
  CHECK(same_hexes(s2, s3));
  CHECK(r2.closings_tested == r3.closings_tested);
  CHECK(r2.closings_tested == r.closings_tested);
  CHECK(r2.steps == r3.steps);
  CHECK(r2.search_states == r3.search_states);
}

TEST_CASE("a surface whose closings at the usual wedge price do not resolve: searched again") {
  // c3_F12_00001: every closing the first search tests fails (glue to itself); the search with
  // wedges priced higher finds one with 4 wedges that resolve (the surface changes).
  stc::Mesh m;
  if (!read_surface("c3_F12_00001.obj", m)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  const stc::ResolveOptions ro = host_resolve();
  stc::Diag d;
  stc::Stc s0;
  stc::WeaveReport r0;
  weave_unresolvable_first(m, ro, s0, r0);
  stc::Stc s;
  stc::WeaveReport r;
  weave_testing_closings(m, ro, s, r);
  CHECK(r.wedges == 4);
  CHECK(r.closing_kinds[2] == 1);
  CHECK(r.closings_tested > r.closings_resolved);
  stc::ResolutionReport rr;
  resolve_to_valid_mesh(s, ro, rr);
  CHECK(rr.collapsed + rr.driven + rr.met == 4);
  CHECK(stc::count_live_hexes(s) == 5);
}

TEST_CASE("with no resolvable closing in budget the weave keeps its first closing") {
  stc::Mesh m;
  if (!read_surface("c3_F08_00000.obj", m)) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  const stc::ResolveOptions ro = host_resolve();
  stc::Diag d;
  stc::WeaveOptions plain;
  stc::Stc s0;
  stc::WeaveReport r0;
  REQUIRE(stc::weave(m, plain, s0, r0, d) == stc::Status::ok);
  stc::Stc s;
  stc::WeaveReport r;
  weave_testing_closings(m, ro, s, r);
  CHECK(r.closings_tested > 1);
  CHECK(r.closings_resolved == 0);
  CHECK(r.closing_kinds[3] == 1);
  CHECK(r.wedges == r0.wedges);
  CHECK(same_hexes(s0, s));
}

TEST_CASE("testing closings leaves the weave of boxes as it is") {
  const stc::ResolveOptions ro = host_resolve();
  const int dims[][3] = {{1, 1, 1}, {2, 3, 4}, {5, 5, 5}};
  for (const auto& n : dims) {
    stc::Mesh m;
    weave_test::make_box_surface(n[0], n[1], n[2], m);
    stc::Diag d;
    stc::WeaveOptions plain;
    stc::Stc s0, s;
    stc::WeaveReport r0, r;
    REQUIRE(stc::weave(m, plain, s0, r0, d) == stc::Status::ok);
    weave_testing_closings(m, ro, s, r);
    CHECK(r.hexes == size_t(n[0] * n[1] * n[2]));
    CHECK(r.wedges == 0);
    CHECK(r.closings_tested == 0);
    CHECK(r.closing_kinds[0] == 1);
    CHECK(r.steps == r0.steps);
    CHECK(same_hexes(s0, s));
  }
}

TEST_CASE("surfaces whose closings from the surface do not resolve: closed from a layer") {
  // c3_F12_00010, c3_F10_00000, c3_F14_00042: no closing the searches from the surface test
  // resolves (their wedges are knotted within a few hexes); the search from a layer on the
  // surface finds one whose wedges resolve (changing the surface). c3_F10_00000 has spent its
  // 64 trials before that search and gets it from the layer search's own reserve; c3_F14_00042
  // meets it only past the first tenth of the state budget after the first closing from the
  // layer.
  struct Case {
    const char* name;
    size_t hexes, wedges, tested, live, collapsed, driven, changes;
  };
  const Case cases[] = {{"c3_F12_00010.obj", 14, 4, 23, 18, 1, 3, 20},
                        {"c3_F10_00000.obj", 12, 2, 68, 54, 0, 2, 6},
                        {"c3_F14_00042.obj", 17, 2, 13, 20, 0, 2, 12}};
  for (const Case& c : cases) {
    CAPTURE(c.name);
    stc::Mesh m;
    if (!read_surface(c.name, m)) {
      MESSAGE("skipped: ../shared/surfaces/plantri is absent");
      return;
    }
    const stc::ResolveOptions ro = host_resolve();
    stc::Diag d;
    stc::Stc s0;
    stc::WeaveReport r0;
    weave_unresolvable_first(m, ro, s0, r0);
    CHECK(r0.by_kind[int(stc::OpKind::layer)] == 0);

    stc::Stc s;
    stc::WeaveReport r;
    weave_testing_closings(m, ro, s, r);
    CHECK(r.hexes == c.hexes);
    CHECK(r.wedges == c.wedges);
    CHECK(r.by_kind[int(stc::OpKind::layer)] == 1);  // the closing starts with the layer
    CHECK(r.closings_tested == c.tested);
    CHECK(r.closings_resolved == 1);                 // the layer search ends at the first
    CHECK(r.closing_kinds[2] == 1);
    CHECK(r.closing_kinds[0] + r.closing_kinds[1] + r.closing_kinds[3] == 0);
    CHECK_FALSE(same_hexes(s0, s));
    stc::ResolutionReport rr;
    resolve_to_valid_mesh(s, ro, rr);
    CHECK(rr.wedges == c.wedges);
    CHECK(rr.collapsed == c.collapsed);
    CHECK(rr.driven == c.driven);
    CHECK(rr.changes.size() == c.changes);
    CHECK(stc::count_live_hexes(s) == c.live);
    CHECK(stc::check_stc(s, stc::kCheckStrict, d) == stc::Status::ok);

    // Deterministic: the same closing again, bit for bit, after the same searches and trials,
    // and the same resolved mesh.
    stc::Stc s2;
    stc::WeaveReport r2;
    weave_testing_closings(m, ro, s2, r2);
    CHECK(r2.closings_tested == r.closings_tested);
    CHECK(r2.search_states == r.search_states);
    CHECK(r2.steps == r.steps);
    stc::ResolutionReport rr2;
    resolve_to_valid_mesh(s2, ro, rr2);
    CHECK(same_hexes(s, s2));
  }
}
