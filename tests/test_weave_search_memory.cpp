// Allocation failures inside the weave's searches (the canonical hash of a front state, its
// table of states seen, fold checks, the knot search's states seen): stc_weave must fail with
// OUT_OF_MEMORY (a failing host allocator) or LIMIT_EXCEEDED (a context byte limit), or weave
// exactly the STC it weaves without them, never another one.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cstring>
#include <string>
#include <vector>

#include "stc/core/alloc.h"
#include "stc/stc.h"
#include "stc/weave/front.h"
#include "stc/weave/surface_check.h"
#include "tests/support/c_api.h"
#include "tests/support/counting_heap.h"

namespace {

using testheap::Heap;

stc_context* heap_context(Heap* heap, size_t memory_limit) {
  const stc_allocator al = testheap::allocator_of(heap);
  stc_context_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.allocator = &al;  // copied
  o.memory_limit_bytes = memory_limit;
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(&o, &ctx) == STC_OK);
  return ctx;
}

// What a weave made: its hexes' nodes and the node coordinates, bit for bit.
struct Woven {
  std::vector<uint32_t> hexes;
  std::vector<double> xyz;
  bool operator==(const Woven& o) const { return hexes == o.hexes && xyz == o.xyz; }
};

Woven woven(stc_context* ctx) {
  Woven w;
  size_t nh = 0, nn = 0;
  CHECK(stc_get_hexes(ctx, nullptr, 0, &nh) == STC_ERROR_BUFFER_TOO_SMALL);
  CHECK(stc_get_nodes(ctx, nullptr, 0, &nn) == STC_ERROR_BUFFER_TOO_SMALL);
  w.hexes.resize(8 * nh);
  w.xyz.resize(3 * nn);
  CHECK(stc_get_hexes(ctx, w.hexes.data(), nh, &nh) == STC_OK);
  CHECK(stc_get_nodes(ctx, w.xyz.data(), nn, &nn) == STC_OK);
  return w;
}

// c3_F14_00023, whose weave runs the search; empty (and a message) when the shared surfaces
// are not there.
std::string searched_surface() {
  const std::string path = std::string(STC_SHARED_DIR) + "/surfaces/plantri/c3_F14_00023.obj";
  if (access(path.c_str(), R_OK) == 0) return path;
  MESSAGE("skipped: " << path << " is not there");
  return std::string();
}

// The weave's options here: every step validated, the pillow off (the cases are about the
// weave's searches, and the pillow trials would multiply the cost of each run).
stc_weave_options options() {
  stc_weave_options o = capi_test::weave_options();
  o.validate_each_step = 1;
  o.boundary_pillow = STC_PILLOW_OFF;
  return o;
}

}  // namespace

TEST_CASE("weave search memory: a host allocator failing at any allocation of a searched weave is OUT_OF_MEMORY or the same STC") {
  // c3_F14_00023: 14 quads closed by the search from the surface into 3 hexes, no wedge.
  const std::string path = searched_surface();
  if (path.empty()) return;
  const stc_weave_options o = options();
  Heap probe;
  stc_context* ctx = heap_context(&probe, 0);
  REQUIRE(stc_read_mesh(ctx, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
  const long calls_before = probe.calls;
  stc_weave_report r = capi_test::dirty_report();
  REQUIRE_MESSAGE(stc_weave(ctx, &o, &r) == STC_OK, std::string(stc_errmsg(ctx)));
  const long weave_calls = probe.calls - calls_before;
  CHECK(r.hexes == 3);
  CHECK(r.wedges_formed == 0);
  CHECK(r.searches >= 1);
  REQUIRE(stc_check(ctx) == STC_OK);
  const Woven want = woven(ctx);
  stc_context_destroy(ctx);
  CHECK(probe.live == 0);
  REQUIRE(weave_calls > 100);
  MESSAGE("c3_F14_00023: " << weave_calls << " allocations in the weave");

  // Allocation k of the weave and every later one fail: all k up to 400, then every 7th.
  size_t failed = 0, same = 0;
  for (long k = 0; k < weave_calls; k += k < 400 ? 1 : 7) {
    CAPTURE(k);
    Heap heap;
    ctx = heap_context(&heap, 0);
    REQUIRE(stc_read_mesh(ctx, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
    const size_t before = heap.live;
    heap.fail_after = heap.calls + k;
    const stc_status s = stc_weave(ctx, &o, nullptr);
    heap.fail_after = -1;
    CHECK_MESSAGE((s == STC_ERROR_OUT_OF_MEMORY || s == STC_OK), stc_status_name(s) << ": " << stc_errmsg(ctx));
    if (s == STC_OK) {
      ++same;
      CHECK(stc_check(ctx) == STC_OK);
      CHECK(woven(ctx) == want);
    } else {
      ++failed;
      CHECK(heap.live == before);  // nothing of the failed weave is kept
    }
    stc_context_destroy(ctx);
    CHECK(heap.live == 0);
    CHECK(heap.blocks == 0);
  }
  CHECK(failed > 0);
  MESSAGE(failed << " runs out of memory, " << same << " wove the same STC");
}

TEST_CASE("weave search memory: a context byte limit anywhere below the searched weave's peak is LIMIT_EXCEEDED or the same STC") {
  const std::string path = searched_surface();
  if (path.empty()) return;
  const stc_weave_options o = options();
  // The peak under a limit with room to spare (a byte limit turns off the front's reservations
  // from the volume's estimate, as in the limited runs below).
  Heap probe;
  stc_context* ctx = heap_context(&probe, size_t(1) << 30);
  const size_t context_bytes = probe.live;
  REQUIRE(stc_read_mesh(ctx, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
  const size_t loaded = probe.live - context_bytes;
  probe.peak = probe.live;
  REQUIRE_MESSAGE(stc_weave(ctx, &o, nullptr) == STC_OK, std::string(stc_errmsg(ctx)));
  const size_t peak = probe.peak - context_bytes;
  const Woven want = woven(ctx);
  stc_context_destroy(ctx);
  REQUIRE(peak > loaded);

  // 300 limits from the loaded surface to the peak, denser near the peak, where the search's
  // table of states and scratch were grown last.
  const int kSteps = 300;
  size_t exceeded = 0, same = 0;
  for (int i = 0; i <= kSteps; ++i) {
    const double f = double(i) / kSteps;
    const size_t limit = loaded + size_t(double(peak - loaded) * (1 - (1 - f) * (1 - f)));
    CAPTURE(limit);
    Heap heap;
    ctx = heap_context(&heap, limit);
    if (stc_read_mesh(ctx, path.c_str(), STC_FORMAT_AUTO) != STC_OK) {
      stc_context_destroy(ctx);
      continue;
    }
    const stc_status s = stc_weave(ctx, &o, nullptr);
    CHECK_MESSAGE((s == STC_ERROR_LIMIT_EXCEEDED || s == STC_OK), stc_status_name(s) << ": " << stc_errmsg(ctx));
    if (s == STC_OK) {
      ++same;
      CHECK(woven(ctx) == want);
    } else if (s == STC_ERROR_LIMIT_EXCEEDED) {
      ++exceeded;
      CHECK(std::string(stc_errmsg(ctx)).find("memory limit reached") == 0);
    }
    stc_context_destroy(ctx);
    CHECK(heap.live == 0);
  }
  CHECK(exceeded > 0);
  CHECK(same > 0);  // the peak itself
  MESSAGE(exceeded << " limits exceeded, " << same << " wove the same STC");
}

TEST_CASE("weave search memory: Front::canonical_hash is out_of_memory when its scratch cannot grow, the hash itself once it can") {
  using namespace stc;
  Mesh m;
  weave_test::make_box_surface(3, 2, 2, m);
  SurfaceInfo info;
  Diag d;
  REQUIRE(check_surface(m, info, d) == Status::ok);
  Front f;
  REQUIRE(f.init(m, info.adj.data(), info.comp_quads.data(), info.comp_quads.size(),
                 uint32_t(m.xyz.size()), 0, BlockId(0), d) == Status::ok);
  CanonScratch roomy;
  uint64_t want = 0;
  REQUIRE(f.canonical_hash(roomy, &want) == Status::ok);
  CHECK(want != 0);
  uint64_t again = 0;
  REQUIRE(f.canonical_hash(roomy, &again) == Status::ok);  // the scratch is left clean
  CHECK(again == want);
  // Byte limits on the scratch's allocator from 1 to past what it needs: each call either
  // fails out_of_memory (leaving *out as it was) or gives the hash; a scratch whose call
  // failed gives the hash once its limit is lifted (the labels it set were cleared).
  size_t failed = 0, hashed = 0;
  for (size_t limit = 1; limit <= 4096; limit += 4) {
    CAPTURE(limit);
    Alloc a;
    a.set_limit(limit);
    CanonScratch cs(a);
    uint64_t h = 12345;
    const Status st = f.canonical_hash(cs, &h);
    if (st == Status::ok) {
      ++hashed;
      CHECK(h == want);
    } else {
      ++failed;
      CHECK(st == Status::out_of_memory);
      CHECK(h == 12345);
      a.set_limit(0);
      REQUIRE(f.canonical_hash(cs, &h) == Status::ok);
      CHECK(h == want);
    }
  }
  CHECK(failed > 10);
  CHECK(hashed > 0);
  MESSAGE(failed << " limits failed, " << hashed << " hashed");
}
