// Whisker Weaving on every shared surface (plantri c3_*, odd_*, gmsh): per surface the status,
// hexes, sheets, chords, wedges and time, validated; the success rate is printed and each
// surface is its own CHECK, so the failures are listed by name.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "stc/geom/mesh_check.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "tests/support/weave_surfaces.h"

namespace {

struct Outcome {
  std::string name;
  stc::Status status = stc::Status::ok;
  std::string message;
  stc::WeaveReport rep;
  double seconds = 0;
  // Wedge resolution (issue 5) after a successful weave, default strategy.
  stc::Status resolve_status = stc::Status::ok;
  std::string resolve_message;
  stc::ResolutionReport res;
  stc::geom::MeshCheckReport mesh;
  bool mesh_checked = false;
};

Outcome weave_file(const std::string& path, double max_seconds) {
  Outcome o;
  o.name = weave_test::base_name(path);
  stc::Mesh m;
  stc::Diag d;
  o.status = stc::read_obj(path.c_str(), m, d);
  if (o.status != stc::Status::ok) {
    o.message = d.message();
    return o;
  }
  stc::WeaveOptions opt;
  opt.max_seconds = max_seconds;
  opt.check_result = true;
  opt.validate_each_step = getenv("STC_SURVEY_VALIDATE") != nullptr;
  stc::Stc s;
  const auto t0 = std::chrono::steady_clock::now();
  o.status = stc::weave(m, opt, s, o.rep, d);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.status != stc::Status::ok) {
    o.message = d.message();
    return o;
  }
  stc::ResolveOptions ro;
  ro.wedge.validate = true;
  o.resolve_status = stc::resolve_wedges(s, ro, o.res, d);
  if (o.resolve_status != stc::Status::ok) {
    o.resolve_message = d.message();
    return o;
  }
  stc::Mesh hm;
  if (stc::stc_to_mesh(s, nullptr, hm, d) == stc::Status::ok &&
      stc::geom::check_hex_mesh(hm, nullptr, o.mesh, d) == stc::Status::ok)
    o.mesh_checked = true;
  return o;
}

// The weave's own budgets count operations and search states, so the limit only guards against
// a runaway; it is generous because a loaded machine (ctest -j2 beside the hexcheck survey)
// once took c3_F12_00000 (4.6 s CPU) past 20 s of wall time.
double survey_seconds() {
  const char* e = getenv("STC_SURVEY_SECONDS");
#ifdef NDEBUG
  return e ? atof(e) : 60.0;
#else
  return e ? atof(e) : 5.0;
#endif
}

void print(const Outcome& o) {
  printf("%-22s %-26s hexes %6zu sheets %4zu chords %5zu blind %4zu wedges %3zu searches %zu "
         "%.3f s%s%s\n",
         o.name.c_str(), stc::status_name(o.status), o.rep.hexes, o.rep.sheets, o.rep.chords,
         o.rep.blind_chords, o.rep.wedges, o.rep.searches, o.seconds,
         o.message.empty() ? "" : "  ", o.message.substr(0, 160).c_str());
  if (o.status == stc::Status::ok)
    printf("    resolve %-22s collapsed %u driven %u met %u undone %u cases %u/%u/%u degree2 %u->%u "
           "quads -%u +%u hexes %+d%s%s%s\n",
           stc::status_name(o.resolve_status), o.res.collapsed, o.res.driven, o.res.met,
           o.res.drives_undone, o.res.cases[1], o.res.cases[2], o.res.cases[3], o.res.degree2_found,
           o.res.degree2_found - o.res.degree2_removed, o.res.quads_removed, o.res.quads_added,
           o.res.hexes_delta, o.mesh_checked ? (o.mesh.valid ? "  mesh valid" : "  mesh INVALID: ") : "",
           o.mesh_checked && !o.mesh.valid ? o.mesh.message : "",
           o.resolve_message.substr(0, 200).c_str());
  fflush(stdout);
}

void survey(const std::vector<std::string>& files, const char* what, double seconds) {
  size_t ok = 0, largest = 0;
  std::string largest_name;
  for (const std::string& f : files) {
    const Outcome o = weave_file(f, seconds);
    print(o);
#ifdef NDEBUG
    CHECK_MESSAGE(o.status == stc::Status::ok, o.name << ": " << stc::status_name(o.status) << " "
                                                      << o.message);
#else
    // Unoptimised builds (the sanitizer run) exercise the weave, search and resolution code for
    // memory errors; the searches are too slow there to finish in the time limit, so success
    // is the Release suite's to check.
    CHECK((o.status == stc::Status::ok || o.status == stc::Status::limit_exceeded ||
           o.status == stc::Status::weave_failed || o.status == stc::Status::invalid_stc));
#endif
    if (o.status == stc::Status::ok) {
      ++ok;
      if (o.rep.hexes > largest) {
        largest = o.rep.hexes;
        largest_name = o.name;
      }
    }
  }
  printf("%s: %zu of %zu woven into a validated STC (largest: %s, %zu hexes)\n", what, ok,
         files.size(), largest_name.c_str(), largest);
}

}  // namespace

TEST_CASE("every plantri c3 surface weaves into a validated STC") {
  auto files = weave_test::list_files(STC_SHARED_DIR "/surfaces/plantri", "c3_", ".obj");
  if (files.empty()) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  CHECK(files.size() == 74);
#ifndef NDEBUG
  // Unoptimised (the sanitizer build): the searches are ~20x slower, so only the surfaces of
  // up to 12 quads (16 of them); the Release suite surveys all 74.
  std::vector<std::string> small;
  for (const std::string& f : files)
    if (f.find("c3_F14_") == std::string::npos) small.push_back(f);
  files.swap(small);
  MESSAGE("debug build: surveying the " << files.size() << " surfaces of up to 12 quads");
#endif
  survey(files, "plantri c3", survey_seconds());
}

// The greedy and the bounded search do not close these fronts yet (see the issue): the test
// lists each failure and its status but does not fail the suite.
TEST_CASE("every gmsh surface weaves into a validated STC" * doctest::may_fail()) {
  const auto files = weave_test::list_files(STC_SHARED_DIR "/surfaces/gmsh", "", ".obj");
  if (files.empty()) {
    MESSAGE("skipped: ../shared/surfaces/gmsh is absent");
    return;
  }
#ifndef NDEBUG
  MESSAGE("debug build: the gmsh surfaces are surveyed by the Release suite only");
  return;
#endif
  // 20 s each (wall): the four that do not close end at the weave's bound on hexes per way or at
  // this limit (the limit is the survey's cost).
  survey(files, "gmsh", 20.0);
}

// Reads ../shared/surfaces/gmsh/NAME.obj into m; false (with the reason) when it is absent or
// the build is a debug one (the gmsh surfaces are woven by the Release suite only).
// Operations of the whole bentrod_fine weave (its three ways and the fill way) when the fill way
// reaches its fill (WeaveReport::fill_step, measured).
constexpr uint64_t kBentrodFineFillStep = 109025;
// The same with WeaveOptions::inside_checks instead of flat_checks (measured).
constexpr uint64_t kBentrodFineInsideFillStep = 105473;

static bool read_gmsh(const char* name, stc::Mesh& m) {
  const std::string path = STC_SHARED_DIR "/surfaces/gmsh/" + std::string(name) + ".obj";
  stc::Diag d;
  if (stc::read_obj(path.c_str(), m, d) != stc::Status::ok) {
    MESSAGE("skipped: " << path << " is absent");
    return false;
  }
#ifndef NDEBUG
  MESSAGE("debug build: the gmsh surfaces are woven by the Release suite only");
  return false;
#else
  return true;
#endif
}

// A gmsh surface woven with the case's options (max_seconds a guard only: the weave's bounds end
// it first): its status, message and report, and the STC left, printed as a MESSAGE.
struct GmshWeave {
  stc::Stc s;
  stc::WeaveReport rep;
  stc::Status st = stc::Status::ok;
  std::string msg;

  // False (the case returns) when the surface is absent or the build is a debug one.
  bool run(const char* name, const stc::WeaveOptions& opt) {
    stc::Mesh m;
    if (!read_gmsh(name, m)) return false;
    stc::Diag d;
    st = stc::weave(m, opt, s, rep, d);
    msg = d.message();
    MESSAGE(std::string(stc::status_name(st)) << ": " << msg << "; fill at step " << rep.fill_step
                                              << " with " << rep.fill_front << " front quads");
    return true;
  }
};

// bentrod_coarse: the three usual ways do not close it (their fronts leave the volume: at 800
// hexes half of the front's corners lie outside the surface's bounding box). Each ends at its
// bound on hexes, four times the volume's estimate and surface quads (3372), within seconds of
// CPU instead of running into the caller's time limit (before: the last way went on towards
// 137000 operations); the fill way then closes it (issue 4), still within the guard.
TEST_CASE_FIXTURE(GmshWeave, "bentrod_coarse: the ways end at their bounds, not at the time limit, and the fill way closes it") {
  stc::WeaveOptions opt;
  opt.max_seconds = 300;  // the bounds on hexes end the three ways long before
  if (!run("bentrod_coarse", opt)) return;
  CHECK(st == stc::Status::ok);  // not limit_exceeded
  CHECK(rep.fill_volumes == 1);
  CHECK(s.hex_nodes.size() == rep.hexes);
}

// bentrod_fine (issue 4) does not close yet. The three usual ways fail by their bounds as
// before; the fill way, with flat placements kept out of its ideal queue once it placed one
// (WeaveOptions::flat_checks), reaches the fill with a front of 1004 quads (without: about
// 2772, above kFillMaxFront, and no search ran). Its searches then shrink the front (to 490 quads
// in 14 searches, 410 s on a loaded machine) but have not closed it. Here the weave runs without
// searches (none runs before the fill on this surface; each after it costs 10-50 s) and is
// bounded by its operations just past the fill: it must end weave_failed by that bound, not the
// time guard, having reached the fill below kFillMaxFront, with `out` left empty.
TEST_CASE_FIXTURE(GmshWeave, "bentrod_fine: the fill way reaches its fill below the front bound, and the weave ends by its bounds") {
  stc::WeaveOptions opt;
  opt.max_seconds = 600;
  opt.search_states = 0;
  opt.max_steps = kBentrodFineFillStep + 64;
  opt.flat_checks = true;
  if (!run("bentrod_fine", opt)) return;
  CHECK(rep.fill_step == kBentrodFineFillStep);
  CHECK(rep.fill_front > 0);
  CHECK(rep.fill_front <= 1024);  // kFillMaxFront
  CHECK(st == stc::Status::weave_failed);  // the step bound, not the time guard
  CHECK(msg.find("step bound") != std::string::npos);
  CHECK(s.hex_nodes.size() == 0);  // a failed weave leaves `out` empty
}

// With WeaveOptions::inside_checks the fill way prices placements whose new corners lie
// outside the input surface from its first placement: its front shrinks instead of leaving the
// volume (the three ways': 2216 interior front corners outside the surface at 8893 hexes of
// way 0), and it reaches the fill with a front below kFillMaxFront and no front node outside.
// It still does not close (its searches stop near 550 quads, WeaveOptions::inside_checks);
// here, as above, without searches and bounded just past the fill.
TEST_CASE_FIXTURE(GmshWeave, "bentrod_fine: with inside checks the fill way's front stays inside the surface and shrinks below the front bound") {
  stc::WeaveOptions opt;
  opt.max_seconds = 600;
  opt.search_states = 0;
  opt.max_steps = kBentrodFineInsideFillStep + 64;
  opt.inside_checks = true;
  if (!run("bentrod_fine", opt)) return;
  MESSAGE("fill: " << rep.fill_hexes << " hexes, " << rep.fill_outside << " front nodes outside");
  CHECK(rep.fill_step == kBentrodFineInsideFillStep);
  CHECK(rep.fill_front == 1022);
  CHECK(rep.fill_front <= 1024);  // kFillMaxFront
  CHECK(rep.fill_hexes == 3810);
  CHECK(rep.fill_outside == 0);
  CHECK(st == stc::Status::weave_failed);  // the step bound, not the time guard
  CHECK(msg.find("step bound") != std::string::npos);
  CHECK(s.hex_nodes.size() == 0);
}

// Without the flat checks (the default) the fill way's front stays above kFillMaxFront, so the
// weave fails within seconds, before any fill search.
TEST_CASE_FIXTURE(GmshWeave, "bentrod_fine: by default the weave fails at the fill way's front bound, without a fill search") {
  stc::WeaveOptions opt;
  opt.max_seconds = 600;
  if (!run("bentrod_fine", opt)) return;
  CHECK(st == stc::Status::weave_failed);
  CHECK(rep.fill_front == 0);  // the fill was not reached
  CHECK(s.hex_nodes.size() == 0);
}

TEST_CASE("every odd plantri surface is refused with the parity error") {
  const auto files = weave_test::list_files(STC_SHARED_DIR "/surfaces/plantri", "odd_", ".obj");
  if (files.empty()) {
    MESSAGE("skipped: ../shared/surfaces/plantri is absent");
    return;
  }
  for (const std::string& f : files) {
    const Outcome o = weave_file(f, 5);
    print(o);
    CHECK_MESSAGE(o.status == stc::Status::odd_quad_count, o.name << ": " << o.message);
    CHECK_MESSAGE(o.message.find("quads") != std::string::npos, o.message);
  }
}
