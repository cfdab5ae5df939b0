// Reliability of stc_weave (issue 8): the host-set limits of stc_weave_options and of the
// context (max_hexes, max_seconds, max_steps, memory_limit_bytes, a failing host allocator, the
// progress callback) each stop the weave with the status the headers document, a message, no
// leak, and the surface still current so that a second weave without the limit succeeds; and
// determinism: the same surface woven twice (two contexts, or one context twice) gives
// byte-identical Exodus files.
//
// Box surfaces are used because the weaver reliably weaves them (an n x m x k box gives the
// structured grid of n*m*k hexes).
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "stc/stc.h"
#include "tests/support/counting_heap.h"
#include "tests/support/weave_surfaces.h"

namespace {

// A quad surface as flat arrays for stc_load_surface.
struct Soup {
  std::vector<double> xyz;
  std::vector<uint32_t> quads;
  size_t num_nodes() const { return xyz.size() / 3; }
  size_t num_quads() const { return quads.size() / 4; }
};

Soup box_soup(int n, int m, int k) {
  stc::Mesh mesh;
  weave_test::make_box_surface(n, m, k, mesh);
  Soup s;
  for (stc::NodeId v : mesh.xyz.ids()) s.xyz.insert(s.xyz.end(), {mesh.xyz[v].x, mesh.xyz[v].y, mesh.xyz[v].z});
  for (stc::QuadId q : mesh.quads.ids())
    for (int i = 0; i < 4; ++i) s.quads.push_back(mesh.quads[q].n[i].idx());
  return s;
}

// Status name and message of the last call, for failure reports (doctest prints char* as a pointer).
std::string why(stc_context* ctx, stc_status s) {
  return std::string(stc_status_name(s)) + ": " + stc_errmsg(ctx);
}

stc_status load(stc_context* ctx, const Soup& s) {
  return stc_load_surface(ctx, s.num_nodes(), s.xyz.data(), s.num_quads(), s.quads.data());
}

stc_weave_options weave_options() {
  stc_weave_options o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.allow_wedges = 1;
  return o;
}

stc_mesh_info mesh_info(stc_context* ctx) {
  stc_mesh_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  const stc_status s = stc_get_mesh_info(ctx, &info);
  CHECK_MESSAGE(s == STC_OK, why(ctx, s));
  return info;
}

// After a failed weave the surface must still be the current mesh, unchanged.
void check_surface_kept(stc_context* ctx, const Soup& s) {
  const stc_mesh_info info = mesh_info(ctx);
  CHECK(info.quads == s.num_quads());
  CHECK(info.nodes == s.num_nodes());
  CHECK(info.hexes == 0);
  std::vector<uint32_t> quads(s.quads.size());
  size_t count = 0;
  CHECK(stc_get_quads(ctx, quads.data(), s.num_quads(), &count) == STC_OK);
  CHECK(count == s.num_quads());
  CHECK(quads == s.quads);
  std::vector<double> xyz(s.xyz.size());
  CHECK(stc_get_nodes(ctx, xyz.data(), s.num_nodes(), &count) == STC_OK);
  CHECK(count == s.num_nodes());
  CHECK(xyz == s.xyz);
}

// A weave without limits on the current surface: must succeed with `hexes` hexes and a valid STC.
void check_second_weave_succeeds(stc_context* ctx, size_t hexes) {
  stc_weave_report rep;
  std::memset(&rep, 0, sizeof rep);
  rep.struct_size = sizeof rep;
  const stc_status s = stc_weave(ctx, nullptr, &rep);
  REQUIRE_MESSAGE(s == STC_OK, why(ctx, s));
  CHECK(rep.hexes == hexes);
  CHECK(mesh_info(ctx).hexes == hexes);
  CHECK_MESSAGE(stc_check(ctx) == STC_OK, std::string(stc_errmsg(ctx)));
}

using testheap::Heap;
using testheap::heap_alloc;
using testheap::heap_free;
using testheap::heap_realloc;

stc_context* make_context(Heap* heap, size_t memory_limit) {
  static stc_allocator al;  // copied by stc_context_create
  al.user = heap;
  al.alloc = heap_alloc;
  al.realloc = heap_realloc;
  al.free = heap_free;
  stc_context_options o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.allocator = heap ? &al : nullptr;
  o.memory_limit_bytes = memory_limit;
  stc_context* ctx = nullptr;
  const stc_status s = stc_context_create(&o, &ctx);
  REQUIRE(s == STC_OK);
  REQUIRE(ctx != nullptr);
  return ctx;
}

std::vector<unsigned char> file_bytes(const std::string& path) {
  std::vector<unsigned char> out;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return out;
  unsigned char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  std::fclose(f);
  return out;
}

// A fresh output directory for this test binary (in ctest's working directory).
std::string out_dir() {
  const std::string d = std::string(STC_BINARY_DIR) + "/tests/weave-reliability-out";
  mkdir((std::string(STC_BINARY_DIR) + "/tests").c_str(), 0777);
  mkdir(d.c_str(), 0777);
  return d;
}

// Writes the current hex mesh with the default options (QA timestamp off) and returns its bytes.
std::vector<unsigned char> write_and_read(stc_context* ctx, const std::string& name) {
  const std::string path = out_dir() + "/" + name;
  std::remove(path.c_str());
  const stc_status s = stc_write_exodus(ctx, path.c_str(), nullptr);
  REQUIRE_MESSAGE(s == STC_OK, why(ctx, s));
  std::vector<unsigned char> bytes = file_bytes(path);
  REQUIRE(!bytes.empty());
  std::remove(path.c_str());
  return bytes;
}

// Progress callbacks.
struct ProgressLog {
  long calls = 0;
  long cancel_at = -1;  // the call (1-based) that returns nonzero; -1: never
  double last_fraction = -1;
  size_t last_hexes = 0;
  bool fraction_in_range = true, hexes_monotone = true;
};
int progress_cb(void* u, double fraction, size_t hexes) {
  ProgressLog* p = static_cast<ProgressLog*>(u);
  ++p->calls;
  if (!(fraction >= 0.0 && fraction <= 1.0)) p->fraction_in_range = false;
  if (hexes < p->last_hexes) p->hexes_monotone = false;
  p->last_fraction = fraction;
  p->last_hexes = hexes;
  return p->calls == p->cancel_at ? 1 : 0;
}

}  // namespace

TEST_CASE("weave limits: max_hexes smaller than needed is LIMIT_EXCEEDED, the surface stays") {
  const Soup box = box_soup(4, 4, 4);
  stc_context* ctx = make_context(nullptr, 0);
  REQUIRE(load(ctx, box) == STC_OK);
  stc_weave_options o = weave_options();
  o.max_hexes = 10;
  const stc_status s = stc_weave(ctx, &o, nullptr);
  CHECK_MESSAGE(s == STC_ERROR_LIMIT_EXCEEDED, why(ctx, s));
  CHECK(stc_last_status(ctx) == s);
  CHECK(std::strlen(stc_errmsg(ctx)) > 0);
  CHECK(std::string(stc_errmsg(ctx)).find("max_hexes") != std::string::npos);
  check_surface_kept(ctx, box);
  // The limit exactly at what the box needs is not exceeded.
  o.max_hexes = 64;
  const stc_status exact = stc_weave(ctx, &o, nullptr);
  CHECK_MESSAGE(exact == STC_OK, why(ctx, exact));
  if (exact == STC_OK) REQUIRE(load(ctx, box) == STC_OK);
  check_second_weave_succeeds(ctx, 64);
  stc_context_destroy(ctx);
}

TEST_CASE("weave limits: a tiny max_seconds on a 40^3 box is LIMIT_EXCEEDED, the surface stays") {
  const Soup box = box_soup(40, 40, 40);
  stc_context* ctx = make_context(nullptr, 0);
  REQUIRE(load(ctx, box) == STC_OK);
  stc_weave_options o = weave_options();
  o.max_seconds = 1e-9;
  const stc_status s = stc_weave(ctx, &o, nullptr);
  CHECK_MESSAGE(s == STC_ERROR_LIMIT_EXCEEDED, why(ctx, s));
  CHECK(std::string(stc_errmsg(ctx)).find("time limit") != std::string::npos);
  check_surface_kept(ctx, box);
  // A negative limit is a bad option, not a limit.
  o.max_seconds = -1;
  CHECK(stc_weave(ctx, &o, nullptr) == STC_ERROR_INVALID_ARGUMENT);
  check_surface_kept(ctx, box);
  stc_context_destroy(ctx);

  // A second weave without the limit, on a box small enough for the Debug+ASan suite.
  const Soup small = box_soup(4, 4, 4);
  ctx = make_context(nullptr, 0);
  REQUIRE(load(ctx, small) == STC_OK);
  o.max_seconds = 1e-9;
  const stc_status s2 = stc_weave(ctx, &o, nullptr);
  CHECK_MESSAGE(s2 == STC_ERROR_LIMIT_EXCEEDED, why(ctx, s2));
  check_surface_kept(ctx, small);
  check_second_weave_succeeds(ctx, 64);
  stc_context_destroy(ctx);
}

TEST_CASE("weave limits: max_steps too small stops the weave; the surface stays") {
  // stc_weave.h gives max_steps no status of its own ("bound on weaving operations"); the
  // weaver documents reaching it as a weave failure (stc/weave/weave.h).
  const Soup box = box_soup(4, 4, 4);
  stc_context* ctx = make_context(nullptr, 0);
  REQUIRE(load(ctx, box) == STC_OK);
  stc_weave_options o = weave_options();
  o.max_steps = 3;
  const stc_status s = stc_weave(ctx, &o, nullptr);
  CHECK_MESSAGE(s == STC_ERROR_WEAVE_FAILED, why(ctx, s));
  CHECK(std::strlen(stc_errmsg(ctx)) > 0);
  check_surface_kept(ctx, box);
  check_second_weave_succeeds(ctx, 64);
  stc_context_destroy(ctx);
}

TEST_CASE("weave limits: the progress callback returning nonzero is CANCELLED, the surface stays") {
  const Soup box = box_soup(4, 4, 4);
  stc_context* ctx = make_context(nullptr, 0);
  REQUIRE(load(ctx, box) == STC_OK);

  // A callback that lets the weave run: called at least once, fraction in [0, 1], hexes never
  // decreasing.
  ProgressLog full;
  stc_weave_options o = weave_options();
  o.progress = progress_cb;
  o.progress_user = &full;
  REQUIRE_MESSAGE(stc_weave(ctx, &o, nullptr) == STC_OK, std::string(stc_errmsg(ctx)));
  CHECK(full.calls >= 1);
  CHECK(full.fraction_in_range);
  CHECK(full.hexes_monotone);
  CHECK(full.last_hexes <= 64);

  // Cancelling at each of the calls the full run made.
  for (long at = 1; at <= full.calls; ++at) {
    CAPTURE(at);
    REQUIRE(load(ctx, box) == STC_OK);
    ProgressLog p;
    p.cancel_at = at;
    o.progress_user = &p;
    const stc_status s = stc_weave(ctx, &o, nullptr);
    CHECK_MESSAGE(s == STC_ERROR_CANCELLED, why(ctx, s));
    CHECK(p.calls == at);  // never called again after it asked to stop
    CHECK(std::strlen(stc_errmsg(ctx)) > 0);
    check_surface_kept(ctx, box);
  }
  check_second_weave_succeeds(ctx, 64);
  stc_context_destroy(ctx);
}

TEST_CASE("weave limits: a context memory limit below what the weave needs is LIMIT_EXCEEDED") {
  const Soup box = box_soup(4, 4, 4);
  // Measure, with a counting host allocator: bytes the context holds after loading the surface
  // and its peak during a weave with room to spare (the context object itself is the first
  // block). The room is a limit too: a byte limit turns off the front's reservations from the
  // volume's estimate (Front::reserve_hint), as in the limited runs below; without one the
  // weave's peak, at its end with the front at its largest, holds the estimate's spare room
  // (about 900 bytes here), and limits within it would let the weave succeed.
  Heap probe;
  stc_context* ctx = make_context(&probe, size_t(1) << 30);
  const size_t context_bytes = probe.live;
  REQUIRE(load(ctx, box) == STC_OK);
  const size_t loaded = probe.live - context_bytes;
  probe.peak = probe.live;
  REQUIRE_MESSAGE(stc_weave(ctx, nullptr, nullptr) == STC_OK, std::string(stc_errmsg(ctx)));
  const size_t weave_peak = probe.peak - context_bytes;
  stc_context_destroy(ctx);
  CHECK(probe.live == 0);
  CHECK(probe.blocks == 0);
  REQUIRE(weave_peak > loaded);
  MESSAGE("4x4x4 box: " << loaded << " bytes after loading, peak " << weave_peak
                        << " bytes weaving");

  // Limits from just above the loaded surface to just below the weave's peak: the weave must
  // fail with LIMIT_EXCEEDED (stc_common.h), keep the surface, hold no more memory than before
  // the call and free everything when destroyed. (The limit belongs to the context and cannot be
  // lifted: the weave without it is the roomy context below.)
  const int kSteps = 400;
  int exceeded = 0;
  for (int i = 0; i <= kSteps; ++i) {
    const size_t limit = loaded + 1 + (weave_peak - loaded - 2) * size_t(i) / kSteps;
    CAPTURE(limit);
    Heap heap;
    ctx = make_context(&heap, limit);
    const stc_status ls = load(ctx, box);
    if (ls != STC_OK) {  // loading may itself need temporary memory above what it keeps
      CHECK_MESSAGE(ls == STC_ERROR_LIMIT_EXCEEDED, why(ctx, ls));
      stc_context_destroy(ctx);
      CHECK(heap.live == 0);
      continue;
    }
    const size_t before = heap.live;
    const long blocks_before = heap.blocks;
    const stc_status s = stc_weave(ctx, nullptr, nullptr);
    CHECK_MESSAGE(s == STC_ERROR_LIMIT_EXCEEDED, why(ctx, s));
    if (s == STC_ERROR_LIMIT_EXCEEDED) {
      ++exceeded;
      CHECK(std::string(stc_errmsg(ctx)).find("memory limit") != std::string::npos);
    }
    CHECK(heap.live == before);  // nothing of the failed weave is kept
    CHECK(heap.blocks == blocks_before);
    if (s != STC_OK) check_surface_kept(ctx, box);
    stc_context_destroy(ctx);
    CHECK(heap.live == 0);
    CHECK(heap.blocks == 0);
  }
  CHECK(exceeded > 0);

  // A limit with room to spare weaves.
  Heap roomy;
  ctx = make_context(&roomy, 2 * (weave_peak + context_bytes));
  REQUIRE(load(ctx, box) == STC_OK);
  check_second_weave_succeeds(ctx, 64);
  stc_context_destroy(ctx);
  CHECK(roomy.live == 0);
}

TEST_CASE("weave determinism: a box woven twice gives byte-identical Exodus files") {
  const Soup box = box_soup(5, 4, 3);
  // Two contexts.
  stc_context* a = make_context(nullptr, 0);
  stc_context* b = make_context(nullptr, 0);
  REQUIRE(load(a, box) == STC_OK);
  REQUIRE(load(b, box) == STC_OK);
  REQUIRE_MESSAGE(stc_weave(a, nullptr, nullptr) == STC_OK, std::string(stc_errmsg(a)));
  REQUIRE_MESSAGE(stc_weave(b, nullptr, nullptr) == STC_OK, std::string(stc_errmsg(b)));
  CHECK(mesh_info(a).hexes == 60);
  const std::vector<unsigned char> fa = write_and_read(a, "box_a.exo");
  const std::vector<unsigned char> fb = write_and_read(b, "box_b.exo");
  CHECK(fa.size() == fb.size());
  CHECK(fa == fb);
  // The same context twice (the surface loaded again: after a weave the hex mesh is current).
  REQUIRE(load(a, box) == STC_OK);
  REQUIRE_MESSAGE(stc_weave(a, nullptr, nullptr) == STC_OK, std::string(stc_errmsg(a)));
  const std::vector<unsigned char> fa2 = write_and_read(a, "box_a2.exo");
  CHECK(fa2 == fa);
  // The hex connectivity agrees too (not only the bytes of one writer).
  size_t na = 0, nb = 0;
  std::vector<uint32_t> ha(8 * 60), hb(8 * 60);
  CHECK(stc_get_hexes(a, ha.data(), 60, &na) == STC_OK);
  CHECK(stc_get_hexes(b, hb.data(), 60, &nb) == STC_OK);
  CHECK(na == 60);
  CHECK(ha == hb);
  stc_context_destroy(a);
  stc_context_destroy(b);
}

TEST_CASE("weave determinism: the plantri cube surface (1 hex) woven twice gives identical files") {
  const std::string path = std::string(STC_SHARED_DIR) + "/surfaces/plantri/c3_F06_00000.obj";
  if (access(path.c_str(), R_OK) != 0) {
    MESSAGE("skipped: " << path << " is not there");
    return;
  }
  stc_context* a = make_context(nullptr, 0);
  stc_context* b = make_context(nullptr, 0);
  REQUIRE_MESSAGE(stc_read_mesh(a, path.c_str(), STC_FORMAT_AUTO) == STC_OK, std::string(stc_errmsg(a)));
  REQUIRE_MESSAGE(stc_read_mesh(b, path.c_str(), STC_FORMAT_AUTO) == STC_OK, std::string(stc_errmsg(b)));
  stc_weave_options o = weave_options();
  o.max_seconds = 60;  // a guard: non-box surfaces may take long while the weaver is reworked
  const stc_status sa = stc_weave(a, &o, nullptr);
  REQUIRE_MESSAGE(sa == STC_OK, why(a, sa));
  const stc_status sb = stc_weave(b, &o, nullptr);
  REQUIRE_MESSAGE(sb == STC_OK, why(b, sb));
  CHECK(mesh_info(a).hexes == 1);
  CHECK_MESSAGE(stc_check(a) == STC_OK, std::string(stc_errmsg(a)));
  const std::vector<unsigned char> fa = write_and_read(a, "cube_a.exo");
  const std::vector<unsigned char> fb = write_and_read(b, "cube_b.exo");
  CHECK(fa == fb);
  REQUIRE(stc_read_mesh(a, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
  const stc_status sa2 = stc_weave(a, &o, nullptr);
  REQUIRE_MESSAGE(sa2 == STC_OK, why(a, sa2));
  CHECK(write_and_read(a, "cube_a2.exo") == fa);
  stc_context_destroy(a);
  stc_context_destroy(b);
}

// Last in the file (doctest runs cases in file order): a crash here must not hide the others.
TEST_CASE("weave limits: a host allocator failing during the weave is OUT_OF_MEMORY, no leak") {
  // stc_common.h: a host function returning NULL makes the call fail with OUT_OF_MEMORY and
  // leaves the context usable. Fail at every allocation of the weave in turn.
  const Soup box = box_soup(3, 3, 3);
  Heap probe;
  stc_context* ctx = make_context(&probe, 0);
  REQUIRE(load(ctx, box) == STC_OK);
  const long calls_before = probe.calls;
  REQUIRE_MESSAGE(stc_weave(ctx, nullptr, nullptr) == STC_OK, std::string(stc_errmsg(ctx)));
  const long weave_calls = probe.calls - calls_before;
  stc_context_destroy(ctx);
  REQUIRE(weave_calls > 0);

  for (long k = 0; k < weave_calls; ++k) {  // k: allocations of the weave that succeed
    CAPTURE(k);
    Heap heap;
    ctx = make_context(&heap, 0);
    REQUIRE(load(ctx, box) == STC_OK);
    const size_t before = heap.live;
    heap.fail_after = heap.calls + k;
    const stc_status s = stc_weave(ctx, nullptr, nullptr);
    heap.fail_after = -1;
    CHECK_MESSAGE(s == STC_ERROR_OUT_OF_MEMORY, why(ctx, s));
    CHECK(std::strlen(stc_errmsg(ctx)) > 0);
    CHECK(heap.live == before);
    if (s != STC_OK) check_surface_kept(ctx, box);
    if (s != STC_OK && k % 8 == 0) check_second_weave_succeeds(ctx, 27);  // still usable
    stc_context_destroy(ctx);
    CHECK(heap.live == 0);
    CHECK(heap.blocks == 0);
  }
}
