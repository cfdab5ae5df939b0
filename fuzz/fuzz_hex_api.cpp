// libFuzzer target: stc_load_hex_mesh + stc_check + stc_smooth (a few sweeps of every phase) on
// arbitrary small hex soups, and stc_load_surface on quad soups. Bytes choose the node count,
// the connectivity and whether the nodes are jittered (tangled meshes for the untangler).
#include <cstdint>
#include <cstring>

#include "fuzz/fuzz_smooth.h"
#include "stc/stc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const uint32_t num_nodes = 1 + data[0] % 64;
  const bool surface = data[1] & 1;
  const size_t per = surface ? 4 : 8;
  const size_t n = (size - 2) / per;
  if (n == 0 || n > 256) return 0;
  uint32_t conn[256 * 8];
  for (size_t i = 0; i < n * per; ++i) conn[i] = data[2 + i] % (num_nodes + 1);  // allow one out of range
  double xyz[64 * 3];
  for (uint32_t i = 0; i < num_nodes; ++i) {
    xyz[3 * i] = i % 4;
    xyz[3 * i + 1] = (i / 4) % 4;
    xyz[3 * i + 2] = i / 16;
  }
  if (data[1] & 2)  // jitter: the grid tangles, smoothing's untangling phases get work
    for (uint32_t i = 0; i < num_nodes && 2 + i < size; ++i) xyz[3 * i + (i % 3)] += (data[2 + i] % 7) * 0.3 - 0.9;
  stc_context* ctx = nullptr;
  if (stc_context_create(nullptr, &ctx) != STC_OK) return 0;
  if (surface) {
    (void)stc_load_surface(ctx, num_nodes, xyz, n, conn);
  } else if (stc_load_hex_mesh(ctx, num_nodes, xyz, n, conn) == STC_OK) {
    (void)stc_check(ctx);
    stc_dual_counts c;
    memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    (void)stc_get_dual_counts(ctx, &c);
    fuzz_smooth_briefly(ctx, 3);
    (void)stc_check(ctx);
  }
  stc_context_destroy(ctx);
  return 0;
}
