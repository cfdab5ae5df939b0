// stc_weave's report on failure, through the C API: filled as far as the call got (its stage),
// the woven STC's figures and the resolution's counts so far, the wedges its message names; and
// written only up to the caller's struct_size.
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>

#include "stc/stc.h"
#include "tests/support/c_api.h"

namespace {

using capi_test::dirty_report;
using capi_test::load;
using capi_test::weave_options;


// The context still holds the quad surface (no hex mesh): nodes and quads as loaded.
void check_surface_kept(stc_context* ctx, size_t nodes, size_t quads) {
  stc_mesh_info info;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  REQUIRE(stc_get_mesh_info(ctx, &info) == STC_OK);
  CHECK(info.hexes == 0);
  CHECK(info.nodes == nodes);
  CHECK(info.quads == quads);
}

// Each listed wedge is named in the message as "hex H (apex node A" (1-based), or, for a stuck
// wedge, "at hex H (apex node A".
void check_named(stc_context* ctx, const stc_weave_report& r, size_t listed) {
  const std::string msg = stc_errmsg(ctx);
  for (size_t k = 0; k < listed; ++k) {
    const std::string name = "hex " + std::to_string(r.wedge_hex[k] + 1) + " (apex node " +
                             std::to_string(r.wedge_apex[k] + 1);
    CAPTURE(name);
    CHECK(msg.find(name) != std::string::npos);
  }
}

// The woven STC's figures a report must give (the weave's, before any resolution).
struct Woven {
  size_t hexes, nodes, chords, blind_chords, sheets, seams, merges, wedges, blind_created, steps;
};

void check_woven(const stc_weave_report& r, const Woven& w) {
  CHECK(r.stage == STC_STAGE_WOVEN);
  CHECK(r.volumes == 1);
  CHECK(r.hexes == w.hexes);
  CHECK(r.nodes == w.nodes);
  CHECK(r.chords == w.chords);
  CHECK(r.blind_chords == w.blind_chords);
  CHECK(r.open_chords == w.chords - w.blind_chords);
  CHECK(r.sheets == w.sheets);
  CHECK(r.seams == w.seams);
  CHECK(r.merges == w.merges);
  CHECK(r.wedges_formed == w.wedges);
  CHECK(r.blind_created == w.blind_created);
  CHECK(r.steps == w.steps);
  CHECK(r.seconds > 0);
}

}  // namespace

TEST_CASE("weave report: a failure before the weave or in it is STC_STAGE_NOT_WOVEN, with only searches and seconds") {
  stc_context* ctx = load(STC_SOURCE_DIR "/examples/data/box_3x3x3.obj");
  if (!ctx) return;
  // Bad options: refused after the report's struct_size is checked, so the report is zeroed.
  stc_weave_options bad = weave_options();
  bad.resolve = 9;
  stc_weave_report r = dirty_report();
  CHECK(stc_weave(ctx, &bad, &r) == STC_ERROR_INVALID_ARGUMENT);
  stc_weave_report zero;
  memset(&zero, 0, sizeof zero);
  zero.struct_size = sizeof zero;
  CHECK(memcmp(&r, &zero, sizeof r) == 0);
  CHECK(r.stage == STC_STAGE_NOT_WOVEN);
  // A report too small for any version is refused untouched.
  stc_weave_report tiny = dirty_report(offsetof(stc_weave_report, wedges_collapsed) - 1);
  const stc_weave_report tiny0 = tiny;
  CHECK(stc_weave(ctx, nullptr, &tiny) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(memcmp(&tiny, &tiny0, sizeof tiny) == 0);
  // The weave stopped at 5 operations (the 3x3x3 box takes 28).
  stc_weave_options few = weave_options();
  few.max_steps = 5;
  r = dirty_report();
  const stc_status s = stc_weave(ctx, &few, &r);
  MESSAGE(std::string(stc_status_name(s)) << ": " << std::string(stc_errmsg(ctx)));
  CHECK(s == STC_ERROR_WEAVE_FAILED);
  CHECK(r.stage == STC_STAGE_NOT_WOVEN);
  CHECK(r.seconds >= 0);
  CHECK(r.seconds < 60);
  CHECK(r.hexes == 0);
  CHECK(r.chords == 0);
  CHECK(r.wedges_formed == 0);
  CHECK(r.wedges_left == 0);
  CHECK(r.knot_searched == 0);
  check_surface_kept(ctx, 56, 54);
  // The same context then weaves the box (28 operations, 27 hexes): stage done.
  r = dirty_report();
  REQUIRE(stc_weave(ctx, nullptr, &r) == STC_OK);
  CHECK(r.stage == STC_STAGE_DONE);
  CHECK(r.hexes == 27);
  CHECK(r.steps == 28);
  CHECK(r.wedges_left == 0);
  CHECK(r.wedge_hex[0] == 0);  // zeroed, not left as the caller's bytes
  stc_context_destroy(ctx);
}

TEST_CASE("weave report: STC_RESOLVE_NONE is STC_STAGE_WOVEN, with the woven figures and every wedge listed") {
  stc_context* ctx = load(STC_SHARED_DIR "/surfaces/plantri/c3_F10_00001.obj");
  if (!ctx) return;
  stc_weave_options o = weave_options();
  o.resolve = STC_RESOLVE_NONE;
  stc_weave_report r = dirty_report();
  CHECK(stc_weave(ctx, &o, &r) == STC_ERROR_UNSUPPORTED);
  CHECK(std::string(stc_errmsg(ctx)).find("weaving formed 2 wedges") != std::string::npos);
  // The woven STC: 3 hexes (two of them wedges), 12 nodes, 6 chords on 2 sheets.
  check_woven(r, Woven{3, 12, 6, 0, 2, 3, 0, 2, 0, 6});
  // Nothing resolved; both wedges left: hexes 2 and 3, apexes 10 and 2 (1-based).
  CHECK(r.wedges_collapsed + r.wedges_driven + r.wedges_met == 0);
  CHECK(r.resolve_steps == 0);
  CHECK(r.knot_searched == 0);
  CHECK(r.wedges_left == 2);
  CHECK(r.wedge_hex[0] == 1);
  CHECK(r.wedge_apex[0] == 9);
  CHECK(r.wedge_hex[1] == 2);
  CHECK(r.wedge_apex[1] == 1);
  CHECK(r.wedge_hex[2] == 0);
  // Past the resolution: zero.
  CHECK(r.hexes_before_pillow == 0);
  CHECK(r.pillow_layers == 0);
  CHECK(r.surface_changed == 0);
  check_surface_kept(ctx, 12, 10);
  // A caller built before the failure fields (struct_size ends at stage) gets the rest up to
  // there, and its bytes beyond are not written.
  stc_weave_report old = dirty_report(offsetof(stc_weave_report, stage));
  CHECK(stc_weave(ctx, &o, &old) == STC_ERROR_UNSUPPORTED);
  CHECK(old.hexes == 3);
  CHECK(old.wedges_formed == 2);
  const unsigned char* tail = reinterpret_cast<const unsigned char*>(&old) + offsetof(stc_weave_report, stage);
  size_t untouched = 0;
  for (size_t k = 0; k < sizeof old - offsetof(stc_weave_report, stage); ++k) untouched += tail[k] == 0xab;
  CHECK(untouched == sizeof old - offsetof(stc_weave_report, stage));
  stc_context_destroy(ctx);
}

#ifdef NDEBUG
// Release only: the weave and its knot search take 3 s of CPU here, minutes under ASan. (A
// preserved surface refused, the pass's counts then nonzero, is cli_weave_preserve_surface's.)
// The user's case: `stc weave cube_coarse.obj` ends STC_ERROR_WEDGE_STUCK (its knot of four
// wedges, test_wedge_cube_knot.cpp).
TEST_CASE("weave report: cube_coarse's stuck knot is STC_STAGE_WOVEN, with the weave's figures, the knot search and the four wedges") {
  stc_context* ctx = load(STC_SHARED_DIR "/surfaces/gmsh/cube_coarse.obj");
  if (!ctx) return;
  stc_weave_report r = dirty_report();
  CHECK(stc_weave(ctx, nullptr, &r) == STC_ERROR_WEDGE_STUCK);
  const std::string msg = stc_errmsg(ctx);
  CHECK(msg.find("(no knot search path resolves in 921 trials)") != std::string::npos);
  // 217 hexes, 202 nodes, 77 chords (3 blind) on one sheet, 4 wedges, 300 operations.
  check_woven(r, Woven{217, 202, 77, 3, 1, 37, 46, 4, 35, 300});
  // None resolved one at a time (4 stuck drives undone, each collapse refused), then the knot
  // search's 921 trials (search_work / hexes).
  CHECK(r.wedges_collapsed + r.wedges_driven + r.wedges_met == 0);
  CHECK(r.drives_undone == 4);
  CHECK(r.knot_searched == 1);
  CHECK(r.knot_search_trials == 921);
  // The weave tried the resolution of 9 closings on copies, none resolving; none was invalid.
  CHECK(r.closings_tested == 9);
  CHECK(r.closings_resolved == 0);
  CHECK(r.closings_invalid == 0);
  // Hexes 214-217 with apexes 194, 139, 189, 194; the first is the one the message names.
  CHECK(r.wedges_left == 4);
  const uint32_t hex[4] = {213, 214, 215, 216}, apex[4] = {193, 138, 188, 193};
  for (int k = 0; k < 4; ++k) {
    CAPTURE(k);
    CHECK(r.wedge_hex[k] == hex[k]);
    CHECK(r.wedge_apex[k] == apex[k]);
  }
  check_named(ctx, r, 1);
  check_surface_kept(ctx, 146, 144);
  stc_context_destroy(ctx);
}
#endif

#ifdef NDEBUG
// Release only: the preserving weave of c3_F14_00010 takes about 6 s of CPU here (its closings
// tested in preserving mode, then the knot search and the restore), minutes under ASan.
// Steps the validator refused are undone and are no failure: the report counts them.
TEST_CASE("weave report: the validator's refusals of resolution steps are counted, those of the surface restore included") {
  // c3_F14_00010 with preserve_surface: its one-at-a-time pass resolves both wedges changing
  // the surface; restore_input_surface finds no way back from there, 7 of its steps refused by
  // the validator and undone (before they were counted nowhere: the report said 0); then a
  // knot search path (572 trials) whose surface the restore puts back is kept.
  stc_context* ctx = load(STC_SHARED_DIR "/surfaces/plantri/c3_F14_00010.obj");
  if (!ctx) return;
  stc_weave_options o = weave_options();
  o.preserve_surface = 1;
  stc_weave_report r = dirty_report();
  REQUIRE_MESSAGE(stc_weave(ctx, &o, &r) == STC_OK, std::string(stc_errmsg(ctx)));
  CHECK(r.stage == STC_STAGE_DONE);
  CHECK(r.surface_changed == 0);
  CHECK(r.wedges_formed == 2);
  CHECK(r.knot_searched == 1);
  CHECK(r.knot_search_trials == 572);
  CHECK(r.invalid_steps_undone == 7);
  CHECK(r.invalid_finishes == 0);
  // A caller whose report ends before the new fields gets the rest, and its bytes beyond are
  // not written.
  REQUIRE(stc_read_mesh(ctx, STC_SHARED_DIR "/surfaces/plantri/c3_F14_00010.obj", STC_FORMAT_AUTO) == STC_OK);
  stc_weave_report old = dirty_report(offsetof(stc_weave_report, invalid_steps_undone));
  REQUIRE(stc_weave(ctx, &o, &old) == STC_OK);
  CHECK(old.knot_search_trials == 572);
  const unsigned char* tail = reinterpret_cast<const unsigned char*>(&old) + offsetof(stc_weave_report, invalid_steps_undone);
  size_t untouched = 0;
  for (size_t k = 0; k < sizeof old - offsetof(stc_weave_report, invalid_steps_undone); ++k) untouched += tail[k] == 0xab;
  CHECK(untouched == sizeof old - offsetof(stc_weave_report, invalid_steps_undone));
  stc_context_destroy(ctx);

  // c3_F14_00008 (default options): the one-at-a-time pass resolves both wedges, but the
  // strict check refuses its end state (invariant 'face-digon': two faces of hex 1 and hex 5
  // share two edges); a knot search path (4 trials) is kept.
  ctx = load(STC_SHARED_DIR "/surfaces/plantri/c3_F14_00008.obj");
  if (!ctx) return;
  r = dirty_report();
  REQUIRE_MESSAGE(stc_weave(ctx, nullptr, &r) == STC_OK, std::string(stc_errmsg(ctx)));
  CHECK(r.stage == STC_STAGE_DONE);
  CHECK(r.knot_searched == 1);
  CHECK(r.knot_search_trials == 4);
  CHECK(r.invalid_steps_undone == 0);
  CHECK(r.invalid_finishes == 1);
  stc_context_destroy(ctx);
}
#endif
