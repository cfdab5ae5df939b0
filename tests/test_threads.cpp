// Contexts are independent: threads building STCs and writing/reading Exodus files in their
// own contexts at the same time get the same results as one thread alone. CI runs this under
// ThreadSanitizer (.ci/run, build-tsan).
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "stc/stc.h"
#include "tests/support/box.h"

namespace {

struct Result {
  stc_status load = STC_ERROR_INVALID_ARGUMENT, check = STC_ERROR_INVALID_ARGUMENT;
  stc_status write = STC_ERROR_INVALID_ARGUMENT, read = STC_ERROR_INVALID_ARGUMENT;
  size_t sheets = 0, chords = 0, hexes_read = 0;
};

void work(int n, const std::string& path, Result* r) {
  const stc::testmesh::BoxArrays box = stc::testmesh::box_arrays(n, n + 1, n + 2);
  stc_context* ctx = nullptr;
  if (stc_context_create(nullptr, &ctx) != STC_OK) return;
  for (int rep = 0; rep < 3; ++rep) {
    r->load = stc_load_hex_mesh(ctx, box.xyz.size() / 3, box.xyz.data(), box.hexes.size() / 8,
                                box.hexes.data());
    r->check = stc_check(ctx);
    stc_dual_counts c;
    std::memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    stc_get_dual_counts(ctx, &c);
    r->sheets = c.sheets;
    r->chords = c.chords;
    stc_write_options o;
    std::memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.overwrite = 1;
    o.dual_variables = 1;
    r->write = stc_write_exodus(ctx, path.c_str(), &o);
    r->read = stc_read_mesh(ctx, path.c_str(), STC_FORMAT_EXODUS);
    stc_mesh_info mi;
    std::memset(&mi, 0, sizeof mi);
    mi.struct_size = sizeof mi;
    stc_get_mesh_info(ctx, &mi);
    r->hexes_read = mi.hexes;
  }
  stc_context_destroy(ctx);
}

}  // namespace

TEST_CASE("four threads in four contexts") {
  const int kThreads = 4;
  std::vector<Result> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    const std::string path = "threads_" + std::to_string(t) + ".exo";
    std::remove(path.c_str());
    threads.emplace_back(work, 3 + t, path, &results[t]);
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    const int n = 3 + t, m = n + 1, k = n + 2;
    CAPTURE(t);
    CHECK(results[t].load == STC_OK);
    CHECK(results[t].check == STC_OK);
    CHECK(results[t].write == STC_OK);
    CHECK(results[t].read == STC_OK);
    CHECK(results[t].sheets == (size_t)(n + m + k));
    CHECK(results[t].chords == (size_t)(n * m + m * k + k * n));
    CHECK(results[t].hexes_read == (size_t)(n * m * k));
  }
}

namespace {

// Weaves an n x (n+1) x (n+2) box surface and a plantri surface whose weave forms and resolves
// wedges, writing each mesh; returns the files' bytes.
struct WeaveResult {
  stc_status box = STC_ERROR_INVALID_ARGUMENT, plantri = STC_ERROR_INVALID_ARGUMENT;
  size_t box_hexes = 0, plantri_hexes = 0, plantri_wedges = 0;
  std::string box_bytes, plantri_bytes;
};

std::string slurp(const std::string& path) {
  std::string out;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return out;
  char buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  std::fclose(f);
  return out;
}

void weave_work(int n, const std::string& tag, WeaveResult* r) {
  stc_context* ctx = nullptr;
  if (stc_context_create(nullptr, &ctx) != STC_OK) return;
  // The box surface from the hex box's boundary: load the hexes, then keep their boundary.
  const stc::testmesh::BoxArrays box = stc::testmesh::box_arrays(n, n + 1, n + 2);
  stc_write_options wo;
  std::memset(&wo, 0, sizeof wo);
  wo.struct_size = sizeof wo;
  wo.overwrite = 1;
  const std::string surf = "threads_weave_surface_" + tag + ".obj";
  if (stc_load_hex_mesh(ctx, box.xyz.size() / 3, box.xyz.data(), box.hexes.size() / 8,
                        box.hexes.data()) == STC_OK &&
      stc_write_boundary_obj(ctx, surf.c_str(), 1) == STC_OK &&
      stc_read_mesh(ctx, surf.c_str(), STC_FORMAT_OBJ) == STC_OK) {
    stc_weave_report rep;
    std::memset(&rep, 0, sizeof rep);
    rep.struct_size = sizeof rep;
    r->box = stc_weave(ctx, nullptr, &rep);
    r->box_hexes = rep.hexes;
    const std::string out = "threads_weave_box_" + tag + ".exo";
    if (r->box == STC_OK && stc_write_exodus(ctx, out.c_str(), &wo) == STC_OK)
      r->box_bytes = slurp(out);
  }
  if (stc_read_mesh(ctx, STC_SHARED_DIR "/surfaces/plantri/c3_F10_00001.obj", STC_FORMAT_OBJ) ==
      STC_OK) {
    stc_weave_report rep;
    std::memset(&rep, 0, sizeof rep);
    rep.struct_size = sizeof rep;
    r->plantri = stc_weave(ctx, nullptr, &rep);
    r->plantri_hexes = rep.hexes;
    r->plantri_wedges = rep.wedges_formed;
    const std::string out = "threads_weave_plantri_" + tag + ".exo";
    if (r->plantri == STC_OK && stc_write_exodus(ctx, out.c_str(), &wo) == STC_OK)
      r->plantri_bytes = slurp(out);
  }
  stc_context_destroy(ctx);
}

}  // namespace

TEST_CASE("two threads weaving in two contexts get what one thread alone gets") {
  FILE* probe = std::fopen(STC_SHARED_DIR "/surfaces/plantri/c3_F10_00001.obj", "r");
  if (!probe) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  std::fclose(probe);
  WeaveResult alone[2], together[2];
  weave_work(3, "alone0", &alone[0]);
  weave_work(4, "alone1", &alone[1]);
  std::thread a(weave_work, 3, "t0", &together[0]);
  std::thread b(weave_work, 4, "t1", &together[1]);
  a.join();
  b.join();
  for (int t = 0; t < 2; ++t) {
    CAPTURE(t);
    CHECK(together[t].box == STC_OK);
    CHECK(together[t].plantri == STC_OK);
    CHECK(together[t].box_hexes == size_t((3 + t) * (4 + t) * (5 + t)));
    CHECK(together[t].plantri_wedges > 0);
    CHECK(together[t].box_hexes == alone[t].box_hexes);
    CHECK(together[t].plantri_hexes == alone[t].plantri_hexes);
    CHECK(!together[t].box_bytes.empty());
    CHECK(together[t].box_bytes == alone[t].box_bytes);
    CHECK(together[t].plantri_bytes == alone[t].plantri_bytes);
  }
}
