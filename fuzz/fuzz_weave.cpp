// libFuzzer target: stc_load_surface + stc_weave (bounded by max_seconds and max_hexes) +
// stc_check + stc_smooth (a few sweeps; new boundary nodes of a changed surface slide on the
// input surface) on small quad soups decoded from the input. Any status is fine; a crash, a
// sanitizer report, a leak or a hang is not.
//
// Input layout (missing bytes end the soup early):
//   byte 0       nodes = 1 + b % 32
//   byte 1       quads = 1 + b % 48
//   3 per node   coordinates: 0xff NaN, 0xfe +infinity, 0xfd -infinity, else (b - 128) / 8
//   4 per quad   node indices: 0xff is UINT32_MAX, else b % (nodes + 2) (the last two are out
//                of range); counterclockwise seen from outside for a valid surface
// fuzz/corpus/weave/ holds a cube, a 2x1x1 box and a broken cube in this layout.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "fuzz/fuzz_smooth.h"
#include "stc/stc.h"

namespace {

constexpr uint32_t kMaxNodes = 32;
constexpr uint32_t kMaxQuads = 48;

double coordinate(uint8_t b) {
  if (b == 0xff) return std::numeric_limits<double>::quiet_NaN();
  if (b == 0xfe) return std::numeric_limits<double>::infinity();
  if (b == 0xfd) return -std::numeric_limits<double>::infinity();
  return (double(b) - 128.0) / 8.0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const uint32_t num_nodes = 1 + data[0] % kMaxNodes;
  uint32_t num_quads = 1 + data[1] % kMaxQuads;
  size_t at = 2;
  if (size < at + 3 * size_t(num_nodes)) return 0;
  double xyz[kMaxNodes * 3];
  for (uint32_t i = 0; i < 3 * num_nodes; ++i) xyz[i] = coordinate(data[at++]);
  const size_t available = (size - at) / 4;
  if (available < num_quads) num_quads = uint32_t(available);
  if (num_quads == 0) return 0;
  uint32_t quads[kMaxQuads * 4];
  for (uint32_t i = 0; i < 4 * num_quads; ++i) {
    const uint8_t b = data[at++];
    quads[i] = b == 0xff ? UINT32_MAX : uint32_t(b) % (num_nodes + 2);
  }

  stc_context* ctx = nullptr;
  if (stc_context_create(nullptr, &ctx) != STC_OK) return 0;
  if (stc_load_surface(ctx, num_nodes, xyz, num_quads, quads) == STC_OK) {
    stc_weave_options o;
    memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.allow_wedges = 1;
    o.max_seconds = 1.0;
    o.max_hexes = 2000;
    stc_weave_report r;
    memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    const stc_status s = stc_weave(ctx, &o, &r);
    if (s == STC_OK) {
      (void)stc_check(ctx);
      fuzz_smooth_briefly(ctx, 4);
      stc_mesh_info info;
      memset(&info, 0, sizeof info);
      info.struct_size = sizeof info;
      (void)stc_get_mesh_info(ctx, &info);
    } else {
      // On failure the surface stays current and the context usable.
      (void)stc_errmsg(ctx);
      stc_mesh_info info;
      memset(&info, 0, sizeof info);
      info.struct_size = sizeof info;
      (void)stc_get_mesh_info(ctx, &info);
    }
  }
  stc_context_destroy(ctx);
  return 0;
}
