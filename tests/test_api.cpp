// The C API contract: context lifetime, error messages, struct_size checks, caller buffers,
// failing host allocators (every allocation failure is STC_ERROR_OUT_OF_MEMORY, nothing leaks,
// the context stays usable), memory limits, and loading errors that leave the mesh unchanged.
#include <doctest/doctest.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "stc/geom/surface_place.h"
#include "stc/io/surface_io.h"
#include "stc/stc.h"
#include "tests/support/box.h"
#include "tests/support/written_mesh.h"

namespace {

using stc::testmesh::BoxArrays;
BoxArrays make_box(int n, int m, int k) { return stc::testmesh::box_arrays(n, m, k); }

// A host allocator that fails from the Nth allocation on and counts live blocks.
struct FailingHeap {
  long budget = -1;  // allocations allowed before failing; -1 = never fail
  long live = 0, calls = 0;
};
void* fh_alloc(void* u, size_t n) {
  FailingHeap* h = static_cast<FailingHeap*>(u);
  ++h->calls;
  if (h->budget >= 0 && h->calls > h->budget) return nullptr;
  ++h->live;
  return std::malloc(n);
}
void* fh_realloc(void* u, void* p, size_t n) {
  FailingHeap* h = static_cast<FailingHeap*>(u);
  ++h->calls;
  if (h->budget >= 0 && h->calls > h->budget) return nullptr;
  if (!p) ++h->live;
  return std::realloc(p, n);
}
void fh_free(void* u, void* p) {
  FailingHeap* h = static_cast<FailingHeap*>(u);
  if (p) --h->live;
  std::free(p);
}

}  // namespace

TEST_CASE("version and status names") {
  CHECK(std::string(stc_version()) == STC_VERSION_STRING);
  CHECK(stc_version_number() == STC_VERSION_NUMBER);
  CHECK(std::string(stc_status_name(STC_OK)) == "STC_OK");
  CHECK(std::string(stc_status_name(STC_ERROR_ODD_QUAD_COUNT)) == "STC_ERROR_ODD_QUAD_COUNT");
  // Values are ABI: spot-check that none was renumbered.
  CHECK(STC_ERROR_OUT_OF_MEMORY == 2);
  CHECK(STC_ERROR_ODD_QUAD_COUNT == 20);
  CHECK(STC_ERROR_WEDGE_STUCK == 31);
}

TEST_CASE("context creation validates options") {
  stc_context* ctx = nullptr;
  CHECK(stc_context_create(nullptr, nullptr) == STC_ERROR_INVALID_ARGUMENT);
  stc_context_options o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o - 1;
  CHECK(stc_context_create(&o, &ctx) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(ctx == nullptr);
  stc_allocator half = {nullptr, fh_alloc, nullptr, nullptr};  // alloc without free
  o.struct_size = sizeof o;
  o.allocator = &half;
  CHECK(stc_context_create(&o, &ctx) == STC_ERROR_INVALID_ARGUMENT);
  o.allocator = nullptr;
  REQUIRE(stc_context_create(&o, &ctx) == STC_OK);
  CHECK(std::string(stc_errmsg(ctx)).empty());
  stc_context_destroy(ctx);
  stc_context_destroy(nullptr);
  CHECK(std::string(stc_errmsg(nullptr)).size() > 0);
}

TEST_CASE("queries before loading report no mesh; messages reset on success") {
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  stc_mesh_info mi;
  std::memset(&mi, 0, sizeof mi);
  mi.struct_size = sizeof mi;
  CHECK(stc_get_mesh_info(ctx, &mi) == STC_ERROR_NO_MESH);
  CHECK(std::string(stc_errmsg(ctx)).find("no mesh") != std::string::npos);
  CHECK(stc_last_status(ctx) == STC_ERROR_NO_MESH);
  mi.struct_size = 3;
  CHECK(stc_get_mesh_info(ctx, &mi) == STC_ERROR_INVALID_ARGUMENT);
  BoxArrays b = make_box(2, 2, 2);
  REQUIRE(stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 8, b.hexes.data()) == STC_OK);
  CHECK(std::string(stc_errmsg(ctx)).empty());
  mi.struct_size = sizeof mi;
  REQUIRE(stc_get_mesh_info(ctx, &mi) == STC_OK);
  CHECK(mi.nodes == 27);
  CHECK(mi.hexes == 8);
  CHECK(mi.bbox_max[0] == 2.0);
  stc_context_destroy(ctx);
}

TEST_CASE("caller buffers: size query, too small, exact") {
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  BoxArrays b = make_box(3, 2, 1);
  REQUIRE(stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 6, b.hexes.data()) == STC_OK);
  size_t count = 0;
  CHECK(stc_get_hexes(ctx, nullptr, 0, &count) == STC_ERROR_BUFFER_TOO_SMALL);
  CHECK(count == 6);
  std::vector<uint32_t> h(8 * 5);
  CHECK(stc_get_hexes(ctx, h.data(), 5, &count) == STC_ERROR_BUFFER_TOO_SMALL);
  h.resize(8 * 6);
  REQUIRE(stc_get_hexes(ctx, h.data(), 6, &count) == STC_OK);
  CHECK(h == b.hexes);
  std::vector<double> x(3 * 24);
  REQUIRE(stc_get_nodes(ctx, x.data(), 24, &count) == STC_OK);
  CHECK(x == b.xyz);
  CHECK(stc_get_nodes(ctx, x.data(), 24, nullptr) == STC_ERROR_INVALID_ARGUMENT);
  stc_context_destroy(ctx);
}

TEST_CASE("bad arrays leave the loaded mesh untouched") {
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  BoxArrays b = make_box(2, 1, 1);
  REQUIRE(stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 2, b.hexes.data()) == STC_OK);

  BoxArrays bad = make_box(1, 1, 1);
  bad.hexes[5] = 99;  // out of range
  CHECK(stc_load_hex_mesh(ctx, 8, bad.xyz.data(), 1, bad.hexes.data()) ==
        STC_ERROR_INDEX_OUT_OF_RANGE);
  CHECK(std::string(stc_errmsg(ctx)).find("hex 1") != std::string::npos);

  bad = make_box(1, 1, 1);
  bad.hexes[3] = bad.hexes[0];  // repeated node
  CHECK(stc_load_hex_mesh(ctx, 8, bad.xyz.data(), 1, bad.hexes.data()) == STC_ERROR_REPEATED_NODE);
  CHECK(std::string(stc_errmsg(ctx)).find("hex 1") != std::string::npos);

  bad = make_box(1, 1, 1);
  bad.xyz[7] = std::nan("");
  CHECK(stc_load_hex_mesh(ctx, 8, bad.xyz.data(), 1, bad.hexes.data()) ==
        STC_ERROR_NONFINITE_COORDINATE);
  CHECK(std::string(stc_errmsg(ctx)).find("node 3") != std::string::npos);

  CHECK(stc_load_hex_mesh(ctx, 8, bad.xyz.data(), 0, bad.hexes.data()) == STC_ERROR_EMPTY_MESH);
  CHECK(stc_load_hex_mesh(ctx, 8, nullptr, 1, bad.hexes.data()) == STC_ERROR_INVALID_ARGUMENT);

  // The two-hex mesh is still there.
  stc_mesh_info mi;
  std::memset(&mi, 0, sizeof mi);
  mi.struct_size = sizeof mi;
  REQUIRE(stc_get_mesh_info(ctx, &mi) == STC_OK);
  CHECK(mi.hexes == 2);
  CHECK(mi.nodes == 12);
  stc_context_destroy(ctx);
}

TEST_CASE("a failing host allocator gives OUT_OF_MEMORY at every point, without leaks") {
  BoxArrays b = make_box(3, 3, 3);
  long failures = 0;
  bool succeeded = false;
  for (long budget = 0; budget < 100000 && !succeeded; ++budget) {
    FailingHeap heap;
    stc_allocator al = {&heap, fh_alloc, fh_realloc, fh_free};
    stc_context_options o;
    std::memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.allocator = &al;
    heap.budget = budget;
    stc_context* ctx = nullptr;
    stc_status s = stc_context_create(&o, &ctx);
    if (s != STC_OK) {
      CHECK(s == STC_ERROR_OUT_OF_MEMORY);
      CHECK(heap.live == 0);
      ++failures;
      continue;
    }
    s = stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 27, b.hexes.data());
    if (s == STC_OK) {
      succeeded = true;
    } else {
      CHECK(s == STC_ERROR_OUT_OF_MEMORY);
      ++failures;
      // The context stays usable: with memory available again, the same load succeeds.
      heap.budget = -1;
      CHECK(stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 27, b.hexes.data()) == STC_OK);
    }
    stc_context_destroy(ctx);
    CHECK(heap.live == 0);
  }
  CHECK(succeeded);
  CHECK(failures > 3);
  MESSAGE("allocation failure injected at " << failures << " points");
}

TEST_CASE("memory limit gives LIMIT_EXCEEDED and frees what the call built") {
  BoxArrays b = make_box(10, 10, 10);
  stc_context_options o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.memory_limit_bytes = 20000;
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(&o, &ctx) == STC_OK);
  CHECK(stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 1000, b.hexes.data()) ==
        STC_ERROR_LIMIT_EXCEEDED);
  CHECK(std::string(stc_errmsg(ctx)).find("memory limit") != std::string::npos);
  BoxArrays small = make_box(1, 1, 1);
  CHECK(stc_load_hex_mesh(ctx, 8, small.xyz.data(), 1, small.hexes.data()) == STC_OK);
  stc_context_destroy(ctx);
}

TEST_CASE("dual queries through the C API on a 3x2x1 box") {
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  BoxArrays b = make_box(3, 2, 1);
  REQUIRE(stc_load_hex_mesh(ctx, b.xyz.size() / 3, b.xyz.data(), 6, b.hexes.data()) == STC_OK);
  REQUIRE(stc_check(ctx) == STC_OK);
  stc_dual_counts c;
  std::memset(&c, 0, sizeof c);
  c.struct_size = sizeof c;
  REQUIRE(stc_get_dual_counts(ctx, &c) == STC_OK);
  CHECK(c.centroids == 6);
  CHECK(c.sheets == 6);                  // n + m + k
  CHECK(c.chords == 3 * 2 + 2 * 1 + 1 * 3);  // nm + mk + kn, all open
  CHECK(c.open_chords == c.chords);
  CHECK(c.blind_chords == 0);
  CHECK(c.loops == 6);
  CHECK(c.boundary_quads == 2 * 11);
  size_t total_sheet_cells = 0;
  for (uint32_t sh = 0; sh < c.sheets; ++sh) {
    stc_sheet_info si;
    std::memset(&si, 0, sizeof si);
    si.struct_size = sizeof si;
    REQUIRE(stc_get_sheet_info(ctx, sh, &si) == STC_OK);
    CHECK(si.euler_characteristic == 1);  // every sheet of a box is a disk
    CHECK(si.loops == 1);
    CHECK(si.two_cells > 0);
    total_sheet_cells += si.two_cells;
  }
  CHECK(total_sheet_cells == c.two_cells);  // each 2-cell lies on exactly one sheet
  // Every chord of length L crosses L+1 faces, the first and last on the boundary.
  for (uint32_t ch = 0; ch < c.chords; ++ch) {
    stc_chord_info ci;
    std::memset(&ci, 0, sizeof ci);
    ci.struct_size = sizeof ci;
    REQUIRE(stc_get_chord_info(ctx, ch, &ci) == STC_OK);
    size_t n = 0;
    std::vector<uint32_t> hexes(ci.length), faces(2 * (ci.length + 1));
    REQUIRE(stc_get_chord_hexes(ctx, ch, hexes.data(), hexes.size(), &n) == STC_OK);
    CHECK(n == ci.length);
    REQUIRE(stc_get_chord_faces(ctx, ch, faces.data(), faces.size(), &n) == STC_OK);
    CHECK(n == 2 * (ci.length + 1));
    CHECK(ci.sheets[0] != ci.sheets[1]);
  }
  uint32_t chords[3], sheets[3];
  REQUIRE(stc_get_hex_dual(ctx, 0, chords, sheets) == STC_OK);
  CHECK(sheets[0] != sheets[1]);
  CHECK(stc_get_hex_dual(ctx, 6, chords, sheets) == STC_ERROR_NOT_FOUND);
  CHECK(std::string(stc_errmsg(ctx)).find("hex 6") != std::string::npos);
  stc_chord_info ci;
  ci.struct_size = sizeof ci;
  CHECK(stc_get_chord_info(ctx, 999, &ci) == STC_ERROR_NOT_FOUND);
  for (uint32_t l = 0; l < c.loops; ++l) {
    uint32_t sheet = 0;
    REQUIRE(stc_get_loop_sheet(ctx, l, &sheet) == STC_OK);
    size_t n = 0;
    CHECK(stc_get_loop_faces(ctx, l, nullptr, 0, &n) == STC_ERROR_BUFFER_TOO_SMALL);
    CHECK(n % 2 == 0);
    CHECK(n >= 8);
  }
  stc_context_destroy(ctx);
}

TEST_CASE("stc_smooth: report sizes, the best state kept, errors leave the mesh as it was") {
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  stc_smooth_report r;
  r.struct_size = sizeof r;
  CHECK(stc_smooth(ctx, nullptr, &r) == STC_ERROR_NO_MESH);
  CHECK(std::string(stc_errmsg(ctx)).find("no hex mesh") != std::string::npos);
  // A tangled mesh from a weave (c3_F12_00000, 31 inverted hexes: tests/test_geom_smooth.cpp).
  const std::string path =
      std::string(STC_SOURCE_DIR) + "/tests/data/woven_c3_F12_00000_tangled.exo";
  REQUIRE(stc_read_mesh(ctx, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
  stc_mesh_info info;
  info.struct_size = sizeof info;
  REQUIRE(stc_get_mesh_info(ctx, &info) == STC_OK);
  std::vector<double> xyz0(3 * info.nodes), xyz(3 * info.nodes);
  size_t count = 0;
  REQUIRE(stc_get_nodes(ctx, xyz0.data(), info.nodes, &count) == STC_OK);
  // Too small a report: refused before anything moves.
  stc_smooth_report tiny;
  tiny.struct_size = offsetof(stc_smooth_report, untangle_iterations) - 1;
  CHECK(stc_smooth(ctx, nullptr, &tiny) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(stc_errmsg(ctx)).find("struct_size") != std::string::npos);
  REQUIRE(stc_get_nodes(ctx, xyz.data(), info.nodes, &count) == STC_OK);
  CHECK(memcmp(xyz.data(), xyz0.data(), xyz.size() * sizeof(double)) == 0);
  // A report of the first layout (without untangle_iterations and kept) is filled up to its
  // size and no further.
  alignas(stc_smooth_report) unsigned char old_layout[sizeof(stc_smooth_report) + 16];
  memset(old_layout, 0xab, sizeof old_layout);
  stc_smooth_report* old = reinterpret_cast<stc_smooth_report*>(old_layout);
  const size_t old_size = offsetof(stc_smooth_report, untangle_iterations);
  old->struct_size = old_size;
  REQUIRE(stc_smooth(ctx, nullptr, old) == STC_OK);
  CHECK(old->inverted_before == 31);
  CHECK(old->inverted_after < 31);
  for (size_t i = old_size; i < sizeof old_layout; ++i) CHECK(old_layout[i] == 0xab);
  // The full report, from the same start: the same figures, and which state was kept.
  stc_context* ctx2 = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx2) == STC_OK);
  REQUIRE(stc_read_mesh(ctx2, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
  r.struct_size = sizeof r;
  REQUIRE(stc_smooth(ctx2, nullptr, &r) == STC_OK);
  MESSAGE("stc_smooth defaults on the tangled weave: inverted " << r.inverted_before << " -> "
          << r.inverted_after << ", min scaled Jacobian " << r.min_scaled_jacobian_before
          << " -> " << r.min_scaled_jacobian_after << ", " << r.untangle_iterations
          << " untangling sweeps, kept state " << r.kept);
  CHECK(r.inverted_after == old->inverted_after);
  CHECK(r.min_scaled_jacobian_after == old->min_scaled_jacobian_after);
  CHECK(r.inverted_after <= r.inverted_before);
  CHECK(r.untangle_iterations > 0);
  CHECK(r.kept >= 0);
  CHECK(r.kept <= 4);
  // Hexes below scaled Jacobian 0.1 remain, so the max-min pass ran, and its moves are counted.
  MESSAGE("max-min pass: " << r.maxmin_sweeps << " sweeps, " << r.maxmin_moves << " moves");
  CHECK(r.min_scaled_jacobian_after < 0.1);
  CHECK(r.maxmin_sweeps > 0);
  CHECK(r.maxmin_sweeps <= 200);
  // Bad options: refused, the mesh stays where the first smoothing left it.
  REQUIRE(stc_get_nodes(ctx, xyz0.data(), info.nodes, &count) == STC_OK);
  stc_smooth_options bad;
  bad.struct_size = sizeof bad - 1;
  CHECK(stc_smooth(ctx, &bad, &r) == STC_ERROR_INVALID_ARGUMENT);
  REQUIRE(stc_get_nodes(ctx, xyz.data(), info.nodes, &count) == STC_OK);
  CHECK(memcmp(xyz.data(), xyz0.data(), xyz.size() * sizeof(double)) == 0);
  stc_context_destroy(ctx2);
  stc_context_destroy(ctx);
}

TEST_CASE("stc_smooth after a weave that changed the surface slides the new boundary nodes on it") {
  // c3_F14_00018 weaves with two wedges, resolved by changing the surface: its new boundary
  // nodes slide on the input surface (input nodes stay exactly), against the same mesh read
  // back from Exodus, where no input surface is known and the whole boundary stays put.
  const char* f = STC_SHARED_DIR "/surfaces/plantri/c3_F14_00018.obj";
  FILE* probe = fopen(f, "r");
  if (!probe) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  fclose(probe);
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  REQUIRE(stc_read_mesh(ctx, f, STC_FORMAT_AUTO) == STC_OK);
  stc_weave_report wr;
  memset(&wr, 0, sizeof wr);
  wr.struct_size = sizeof wr;
  REQUIRE_MESSAGE(stc_weave(ctx, nullptr, &wr) == STC_OK, stc_errmsg(ctx));
  REQUIRE(wr.surface_changed == 1);
  const std::string exo = std::string(STC_BINARY_DIR) + "/slide_test.exo";
  remove(exo.c_str());
  REQUIRE(stc_write_exodus(ctx, exo.c_str(), nullptr) == STC_OK);
  // The boundary as stc_write_boundary_obj writes it, before and after smoothing (the same
  // node ids: all of the STC's nodes are written).
  const std::string obj = std::string(STC_BINARY_DIR) + "/slide_test_surface.obj";
  const auto boundary_now = [&](stc::Mesh& out) {
    stc::Diag dd;
    REQUIRE(stc_write_boundary_obj(ctx, obj.c_str(), 1) == STC_OK);
    REQUIRE(stc::read_obj(obj.c_str(), out, dd) == stc::Status::ok);
  };
  stc::Mesh before;
  boundary_now(before);

  stc_smooth_report slid;
  memset(&slid, 0, sizeof slid);
  slid.struct_size = sizeof slid;
  REQUIRE(stc_smooth(ctx, nullptr, &slid) == STC_OK);
  stc_context* ctx2 = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx2) == STC_OK);
  REQUIRE(stc_read_mesh(ctx2, exo.c_str(), STC_FORMAT_AUTO) == STC_OK);
  stc_smooth_report held;
  memset(&held, 0, sizeof held);
  held.struct_size = sizeof held;
  REQUIRE(stc_smooth(ctx2, nullptr, &held) == STC_OK);
  MESSAGE("boundary held: " << held.inverted_after << " inverted, min " << held.min_scaled_jacobian_after
          << "; sliding " << slid.slide_nodes << " nodes: " << slid.inverted_after
          << " inverted, min " << slid.min_scaled_jacobian_after);
  CHECK(held.slide_nodes == 0);
  CHECK(slid.slide_nodes > 0);
  CHECK(slid.inverted_after <= held.inverted_after);
  CHECK((slid.inverted_after < held.inverted_after ||
         slid.min_scaled_jacobian_after >= held.min_scaled_jacobian_after));

  // Every boundary node is on the input surface; those at input coordinates before are still.
  stc::Mesh in;
  stc::Diag d;
  REQUIRE(stc::read_obj(f, in, d) == stc::Status::ok);
  stc::geom::SurfaceProjector surf;
  REQUIRE(surf.build(in.xyz, in.quads, d) == stc::Status::ok);
  stc::Mesh after;
  boundary_now(after);
  REQUIRE(after.xyz.size() == before.xyz.size());
  std::vector<char> boundary(after.xyz.size(), 0);
  for (stc::QuadId q : after.quads.ids())
    for (int i = 0; i < 4; ++i) boundary[after.quads[q].n[i].idx()] = 1;
  size_t moved = 0, kept = 0;
  for (stc::NodeId v : after.xyz.ids()) {
    if (!boundary[v.idx()]) continue;
    const stc::Vec3 p = after.xyz[v], b0 = before.xyz[v];
    const stc::Vec3 q = surf.project(p);
    CHECK(std::sqrt((q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y) + (q.z - p.z) * (q.z - p.z)) <= 1e-9);
    bool was_input = false;
    for (stc::NodeId u : in.xyz.ids())
      was_input |= b0.x == in.xyz[u].x && b0.y == in.xyz[u].y && b0.z == in.xyz[u].z;
    const bool same = memcmp(&p, &b0, sizeof p) == 0;
    if (was_input) {
      CHECK(same);
      ++kept;
    } else {
      moved += !same;
    }
  }
  MESSAGE(kept << " input nodes kept exactly, " << moved << " new boundary nodes moved");
  CHECK(kept > 0);
  CHECK(moved > 0);
  // The smoothed mesh is still bounded by its (slid) boundary.
  const stc::testmesh::WrittenMesh w = stc::testmesh::write_and_check(ctx, "slide_test");
  CHECK_MESSAGE(w.check.valid == 1, w.check.message);
  remove(w.exo.c_str());
  remove(w.obj.c_str());
  stc_context_destroy(ctx2);
  stc_context_destroy(ctx);
}
