// stc_weave (and stc_smooth) stopped by a limit or a cancel: the message's hex count is the report's (the hexes
// made until then), and the CPU-time limit (stc_weave_options.max_cpu_seconds) beside the
// wall-clock one, each named by its message. No case asserts a timing: the limits are far below
// any real run's need, or the progress callback passes them on purpose before the next check.
#include <doctest/doctest.h>

#include <time.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "stc/stc.h"
#include "tests/support/c_api.h"

namespace {

using capi_test::box_context;
using capi_test::dirty_report;
using capi_test::weave_options;


// The number after `before` in the message, or -1 when `before` is not in it.
long number_after(const std::string& msg, const std::string& before) {
  const size_t at = msg.find(before);
  if (at == std::string::npos) return -1;
  return strtol(msg.c_str() + at + before.size(), nullptr, 10);
}

double clock_seconds(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// A progress callback that, at its first call with hexes, cancels (cancel) or spends `spin`
// seconds of the clock `id` (so that a limit below that has passed when the weave goes on).
struct Stop {
  bool cancel = false;
  clockid_t id = CLOCK_MONOTONIC;
  double spin = 0;
  size_t first_hexes = 0;  // the hexes of that call (0: none came)
};
int stop_cb(void* u, double, size_t hexes) {
  Stop* s = static_cast<Stop*>(u);
  if (hexes == 0 || s->first_hexes) return 0;
  s->first_hexes = hexes;
  if (s->cancel) return 1;
  const double t0 = clock_seconds(s->id);
  volatile double x = 0;
  while (clock_seconds(s->id) - t0 < s->spin) x = x + 1;
  return 0;
}

}  // namespace

TEST_CASE("weave stops: a cancel at the first progress call with hexes gives those hexes in the message and the report") {
  stc_context* ctx = box_context(10);
  Stop stop;
  stop.cancel = true;
  stc_weave_options o = weave_options();
  o.progress = stop_cb;
  o.progress_user = &stop;
  stc_weave_report r = dirty_report();
  REQUIRE(stc_weave(ctx, &o, &r) == STC_ERROR_CANCELLED);
  const std::string msg = stc_errmsg(ctx);
  CAPTURE(msg);
  REQUIRE(stop.first_hexes > 0);
  CHECK(number_after(msg, "cancelled by the progress callback at ") == (long)stop.first_hexes);
  CHECK(r.stage == STC_STAGE_NOT_WOVEN);
  CHECK(r.hexes == stop.first_hexes);
  CHECK(r.chords == 0);  // nothing else of a woven STC
  CHECK(r.invalid_steps_undone == 0);
  stc_context_destroy(ctx);
}

// A 20^3 box woven under a limit (`max_seconds` or `max_cpu_seconds`) that the progress
// callback spends, spinning `spin` s of clock `id` at its first call with hexes: the message
// (starting `prefix`) names at least the hexes the callback saw, as the report does. Skipped
// when the limit passed before that call (a machine so loaded that the surface checks took it).
static void check_limit_spent_by_callback(clockid_t id, double spin, double max_seconds,
                                          double max_cpu_seconds, const std::string& prefix) {
  stc_context* ctx = box_context(20);
  Stop stop;
  stop.id = id;
  stop.spin = spin;
  stc_weave_options o = weave_options();
  o.max_seconds = max_seconds;
  o.max_cpu_seconds = max_cpu_seconds;
  o.progress = stop_cb;
  o.progress_user = &stop;
  stc_weave_report r = dirty_report();
  const stc_status s = stc_weave(ctx, &o, &r);
  const std::string msg = stc_errmsg(ctx);
  CAPTURE(msg);
  if (s != STC_ERROR_LIMIT_EXCEEDED || stop.first_hexes == 0) {
    MESSAGE("skipped: the limit did not hit after progress was reported: " << msg);
    stc_context_destroy(ctx);
    return;
  }
  const long n = number_after(msg, prefix);
  CHECK(msg.find(prefix) == 0);  // the wall-clock message does not say "CPU"
  CHECK(n >= (long)stop.first_hexes);
  CHECK(n > 0);
  CHECK(r.stage == STC_STAGE_NOT_WOVEN);
  CHECK((long)r.hexes == n);
  stc_context_destroy(ctx);
}

TEST_CASE("weave stops: a wall-clock limit passed after progress was reported names the hexes made, as the report does") {
  check_limit_spent_by_callback(CLOCK_MONOTONIC, 0.6, 0.5, 0, "time limit of 0.5 s reached after ");
}

TEST_CASE("weave stops: max_cpu_seconds far below the need is LIMIT_EXCEEDED, the message naming the CPU limit and the hexes") {
  // A 60^3 box needs about 0.6 s of CPU in Release; 5 ms stops it in the weave.
  stc_context* ctx = box_context(60);
  stc_weave_options o = weave_options();
  o.max_cpu_seconds = 0.005;
  stc_weave_report r = dirty_report();
  CHECK(stc_weave(ctx, &o, &r) == STC_ERROR_LIMIT_EXCEEDED);
  std::string msg = stc_errmsg(ctx);
  CAPTURE(msg);
  const long n = number_after(msg, "CPU time limit of 0.005 s reached after ");
  CHECK(n >= 0);
  CHECK(r.stage == STC_STAGE_NOT_WOVEN);
  CHECK((long)r.hexes == n);
  // With a wall-clock limit far beyond: the CPU limit is still the one reached.
  o.max_seconds = 1000;
  r = dirty_report();
  CHECK(stc_weave(ctx, &o, &r) == STC_ERROR_LIMIT_EXCEEDED);
  msg = stc_errmsg(ctx);
  CHECK(number_after(msg, "CPU time limit of 0.005 s reached after ") == (long)r.hexes);
  // The other way round: the wall-clock limit, named without "CPU".
  o.max_seconds = 0.005;
  o.max_cpu_seconds = 1000;
  r = dirty_report();
  CHECK(stc_weave(ctx, &o, &r) == STC_ERROR_LIMIT_EXCEEDED);
  msg = stc_errmsg(ctx);
  CHECK(msg.find("CPU") == std::string::npos);
  CHECK(number_after(msg, "time limit of 0.005 s reached after ") == (long)r.hexes);
  // A negative limit is a bad option.
  o.max_seconds = 0;
  o.max_cpu_seconds = -1;
  CHECK(stc_weave(ctx, &o, &r) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(stc_errmsg(ctx)).find("max_cpu_seconds") != std::string::npos);
  stc_context_destroy(ctx);
}

TEST_CASE("weave stops: a CPU limit spent by the progress callback ends the weave after the hexes it saw") {
  // The callback runs on the weaving thread: its CPU counts.
  check_limit_spent_by_callback(CLOCK_THREAD_CPUTIME_ID, 0.3, 0, 0.25,
                                "CPU time limit of 0.25 s reached after ");
}

TEST_CASE("weave stops: a caller whose options end before max_cpu_seconds gets no CPU limit") {
  stc_context* ctx = box_context(4);
  stc_weave_options o;
  memset(&o, 0xff, sizeof o);  // max_cpu_seconds would be NaN, refused if it were read
  o.struct_size = offsetof(stc_weave_options, max_cpu_seconds);
  o.progress = nullptr;
  o.progress_user = nullptr;
  o.max_steps = 0;
  o.max_hexes = 0;
  o.max_seconds = 0;
  o.allow_wedges = 1;
  o.validate_each_step = 1;
  o.resolve = 0;
  o.preserve_surface = 0;
  o.boundary_pillow = 0;
  o.pillow_layers = 0;
  o.reweave_cavity = 0;
  stc_weave_report r = dirty_report();
  CHECK_MESSAGE(stc_weave(ctx, &o, &r) == STC_OK, std::string(stc_errmsg(ctx)));
  CHECK(r.hexes == 64);
  CHECK(r.invalid_steps_undone == 0);
  CHECK(r.invalid_finishes == 0);
  stc_context_destroy(ctx);
}

// stc_smooth's limits (stc_smooth_options.max_seconds, max_cpu_seconds): what `stc weave` gives
// the smoothing after stc_weave, what is left of its own limits.
namespace {

std::vector<double> node_xyz(stc_context* ctx) {
  size_t n = 0;
  CHECK(stc_get_nodes(ctx, nullptr, 0, &n) == STC_ERROR_BUFFER_TOO_SMALL);
  std::vector<double> xyz(3 * n);
  CHECK(stc_get_nodes(ctx, xyz.data(), n, &n) == STC_OK);
  return xyz;
}

stc_smooth_options smooth_options() {
  stc_smooth_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.laplacian_iterations = 20;  // the defaults of options NULL
  o.max_iterations = 200;
  return o;
}

}  // namespace

TEST_CASE("smooth limits: a CPU or wall-clock limit far below the need is LIMIT_EXCEEDED naming it, the mesh as before the call") {
  // The 3 x 3 x 3 grid of unit hexes with its interior node (1, 1, 1) moved by (0.3, 0.2, 0.1):
  // the smoothing moves its 8 interior nodes, none of them inverted.
  std::vector<double> grid;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) grid.insert(grid.end(), {double(i), double(j), double(k)});
  const auto id = [](int i, int j, int k) { return uint32_t(i + 4 * j + 16 * k); };
  grid[3 * id(1, 1, 1)] += 0.3;
  grid[3 * id(1, 1, 1) + 1] += 0.2;
  grid[3 * id(1, 1, 1) + 2] += 0.1;
  std::vector<uint32_t> hexes;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        hexes.insert(hexes.end(), {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                                   id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                                   id(i, j + 1, k + 1)});
  const auto load_grid = [&](stc_context** c) {
    REQUIRE(stc_context_create(nullptr, c) == STC_OK);
    REQUIRE(stc_load_hex_mesh(*c, 64, grid.data(), 27, hexes.data()) == STC_OK);
    REQUIRE(stc_check(*c) == STC_OK);
  };
  stc_context* ctx = nullptr;
  load_grid(&ctx);
  const std::vector<double> woven = node_xyz(ctx);
  CHECK(woven == grid);

  stc_smooth_options so = smooth_options();
  so.max_cpu_seconds = 1e-9;
  stc_smooth_report r;
  memset(&r, 0xab, sizeof r);
  r.struct_size = sizeof r;
  CHECK(stc_smooth(ctx, &so, &r) == STC_ERROR_LIMIT_EXCEEDED);
  CHECK(std::string(stc_errmsg(ctx)) == "smoothing stopped at its CPU time limit of 1e-09 s");
  CHECK(node_xyz(ctx) == woven);  // nothing of the partial smoothing is kept
  CHECK(r.inverted_before == size_t(0xabababababababab));  // the report untouched
  CHECK(stc_check(ctx) == STC_OK);

  so.max_cpu_seconds = 0;
  so.max_seconds = 1e-9;
  CHECK(stc_smooth(ctx, &so, nullptr) == STC_ERROR_LIMIT_EXCEEDED);
  CHECK(std::string(stc_errmsg(ctx)) == "smoothing stopped at its time limit of 1e-09 s");
  CHECK(node_xyz(ctx) == woven);

  so.max_seconds = -1;
  CHECK(stc_smooth(ctx, &so, nullptr) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(stc_errmsg(ctx)).find("max_seconds -1") != std::string::npos);
  so.max_seconds = 0;
  so.max_cpu_seconds = std::nan("");
  CHECK(stc_smooth(ctx, &so, nullptr) == STC_ERROR_INVALID_ARGUMENT);

  // Limits far beyond the need: the same result as without them, and as a caller whose
  // options end before the limits (struct_size of the older struct) gets.
  stc_context* b = nullptr;
  load_grid(&b);
  so.max_seconds = 1000;
  so.max_cpu_seconds = 1000;
  memset(&r, 0, sizeof r);
  r.struct_size = sizeof r;
  REQUIRE_MESSAGE(stc_smooth(ctx, &so, &r) == STC_OK, std::string(stc_errmsg(ctx)));
  CHECK(r.free_nodes == 8);
  CHECK(r.inverted_before == 0);
  CHECK(r.inverted_after == 0);
  CHECK(r.min_scaled_jacobian_after > r.min_scaled_jacobian_before);
  MESSAGE("min scaled Jacobian " << r.min_scaled_jacobian_before << " -> " << r.min_scaled_jacobian_after);
  CHECK(node_xyz(ctx) != woven);
  CHECK(stc_check(ctx) == STC_OK);
  stc_smooth_options old;
  memset(&old, 0xff, sizeof old);  // the limits would be NaN, refused if they were read
  old.struct_size = offsetof(stc_smooth_options, max_seconds);
  old.laplacian_iterations = 20;
  old.max_iterations = 200;
  old.tolerance = 0;
  REQUIRE_MESSAGE(stc_smooth(b, &old, nullptr) == STC_OK, std::string(stc_errmsg(b)));
  CHECK(node_xyz(b) == node_xyz(ctx));
  // Sizes of no struct the header had: refused, naming the size.
  for (size_t size : {offsetof(stc_smooth_options, max_seconds) - 1,
                      offsetof(stc_smooth_options, max_cpu_seconds), sizeof(stc_smooth_options) - 1}) {
    CAPTURE(size);
    old.struct_size = size;
    CHECK(stc_smooth(b, &old, nullptr) == STC_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(stc_errmsg(b)).find("struct_size " + std::to_string(size)) != std::string::npos);
  }
  stc_context_destroy(b);
  stc_context_destroy(ctx);
}
