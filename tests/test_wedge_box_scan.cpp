// Two face collapses in small boxes: every surface face and diagonal, then every face (surface or
// interior) and diagonal of the result, with the validator and find_wedges after every accepted
// step, a refusal being invalid_argument with nothing changed. Written to reproduce a report of
// find_wedges failing ("flagged a wedge but has no open wedge face") after a second collapse_face;
// it did not reproduce (the 4x4x4 box too, outside the suite: 90 s).
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/wedge/wedge.h"
#include "support/box.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

struct Scan {
  uint32_t firsts = 0, seconds_tried = 0, seconds_ok = 0, seconds_refused = 0;
  std::vector<std::string> errors;    // accepted steps the validator or find_wedges rejects
  std::vector<std::string> refusals;  // the kinds of refusal of the second collapse (digits as #)
};

void check_state(const Stc& s, const char* what, Scan& sc) {
  Diag d;
  const Status v = count_wedge_hexes(s) ? check_wedge_state(s, d) : check_stc(s, 0, d);
  if (v != Status::ok) sc.errors.push_back(std::string(what) + ": " + d.message());
  Vec<Wedge> ws(s.alloc());
  Diag d2;
  if (find_wedges(s, ws, d2) != Status::ok) sc.errors.push_back(std::string(what) + ": " + d2.message());
}

std::vector<HalfFaceId> faces_of(const Stc& s, bool interior) {
  std::vector<HalfFaceId> v;
  for (HalfFaceId hf : s.link.ids())
    if ((s.hex_flags[hex_of(hf)] & kHexAlive) &&
        (s.link[hf].is_quad() || (interior && s.link[hf].is_half_face())))
      v.push_back(hf);
  return v;
}

Scan scan_box(uint32_t nx, uint32_t ny, uint32_t nz, bool doublets, bool interior2,
              uint32_t between = 0) {
  Scan sc;
  Mesh m;
  REQUIRE(testmesh::make_box(m, nx, ny, nz));
  Stc s;
  Diag d;
  REQUIRE_OK(build_stc_from_hexes(m, s, d));
  const std::vector<HalfFaceId> faces = faces_of(s, false);
  StcSnapshot base;
  REQUIRE_OK(base.save(s, d));
  WedgeOptions o;
  o.allow_surface_doublets = doublets;
  for (HalfFaceId f1 : faces)
    for (uint32_t d1 = 0; d1 < 2; ++d1) {
      REQUIRE_OK(base.restore(s, d));
      WedgeStep st;
      if (collapse_face(s, f1, d1, o, st, d) != Status::ok) continue;
      ++sc.firsts;
      check_state(s, "first collapse", sc);
      // Optionally the first wedge moved on along its base chord before the second collapse.
      bool moved = true;
      for (uint32_t b = 0; b < between && moved; ++b) {
        const Wedge w = st.next;
        moved = !st.resolved && collapse_wedge(s, w, o, st, d) == Status::ok;
        if (moved) check_state(s, "collapse_wedge between", sc);
      }
      if (!moved) continue;
      StcSnapshot after1;
      REQUIRE_OK(after1.save(s, d));
      // The second face: every surface (and interior2: every interior) face of that state.
      const std::vector<HalfFaceId> faces2 = faces_of(s, interior2);
      for (HalfFaceId f2 : faces2)
        for (uint32_t d2 = 0; d2 < 2; ++d2) {
          ++sc.seconds_tried;
          Diag e;
          WedgeStep st2;
          const Status r = collapse_face(s, f2, d2, o, st2, e);
          char what[160];
          snprintf(what, sizeof what, "box %ux%ux%u: hex %u face %u diag %u, then hex %u face %u diag %u",
                   nx, ny, nz, hex_of(f1).idx() + 1, local_face(f1) + 1, d1, hex_of(f2).idx() + 1,
                   local_face(f2) + 1, d2);
          if (r == Status::ok) {
            ++sc.seconds_ok;
            check_state(s, what, sc);
            REQUIRE_OK(after1.restore(s, d));
          } else {
            ++sc.seconds_refused;
            std::string pat;
            for (const char* c = e.message(); *c; ++c)
              if (*c < '0' || *c > '9') pat += *c;
              else if (pat.empty() || pat.back() != '#') pat += '#';
            bool seen = false;
            for (const std::string& x : sc.refusals) seen |= x == pat;
            if (!seen) sc.refusals.push_back(pat);
            if (!after1.same_as(s)) sc.errors.push_back(std::string(what) + ": refused but changed");
            if (r != Status::invalid_argument) sc.errors.push_back(std::string(what) + ": " + e.message());
          }
        }
    }
  return sc;
}

void report(const char* name, const Scan& sc) {
  printf("%s: first collapses %u, second tried %u: accepted %u, refused %u, errors %zu\n", name,
         sc.firsts, sc.seconds_tried, sc.seconds_ok, sc.seconds_refused, sc.errors.size());
  for (size_t i = 0; i < sc.errors.size() && i < 10; ++i) printf("  %s\n", sc.errors[i].c_str());
  for (const std::string& x : sc.refusals) printf("  refused: %s\n", x.c_str());
}

}  // namespace

// Unoptimised builds (the sanitizer run: 723 s for the whole file, ~50x Release) scan the 2x2x2
// box and the smaller thin boxes only, for memory errors; the Release suite scans them all.
#ifdef NDEBUG
constexpr uint32_t kLargestCube = 3, kThinBoxes = 8;
#else
constexpr uint32_t kLargestCube = 2, kThinBoxes = 5;
#endif

TEST_CASE("box scan: two collapses in the 2x2x2 and 3x3x3 boxes, validated after each") {
  for (uint32_t n = 2; n <= kLargestCube; ++n)
    for (int doublets = 0; doublets < 2; ++doublets)
      for (int interior2 = 0; interior2 < 2; ++interior2) {
        const Scan sc = scan_box(n, n, n, doublets, interior2);
        char name[80];
        snprintf(name, sizeof name, "box %u, doublets %d, interior second %d", n, doublets, interior2);
        report(name, sc);
        CHECK(sc.firsts > 0);
        CHECK(sc.seconds_ok > 0);
        CHECK(sc.errors.empty());
      }
}

TEST_CASE("box scan: thin boxes (hexes with two or more surface faces)") {
  const uint32_t dims[][3] = {{1, 1, 1}, {1, 1, 2}, {1, 1, 3}, {1, 2, 2},
                              {1, 2, 3}, {1, 3, 3}, {2, 2, 3}, {2, 3, 4}};
  uint32_t accepted = 0;
  for (uint32_t i = 0; i < kThinBoxes; ++i) {
    const uint32_t* b = dims[i];
    for (int doublets = 0; doublets < 2; ++doublets)
      for (int interior2 = 0; interior2 < 2; ++interior2) {
        const Scan sc = scan_box(b[0], b[1], b[2], doublets, interior2);
        char name[80];
        snprintf(name, sizeof name, "box %ux%ux%u, doublets %d, interior second %d", b[0], b[1], b[2],
                 doublets, interior2);
        report(name, sc);
        accepted += sc.seconds_ok;
        CHECK(sc.errors.empty());
      }
  }
  CHECK(accepted > 0);
}

TEST_CASE("box scan: the first wedge collapsed one or two steps on before the second collapse") {
  for (uint32_t n = 2; n <= kLargestCube; ++n)
    for (uint32_t between = 1; between <= 2; ++between)
      for (int doublets = 0; doublets < 2; ++doublets) {
        const Scan sc = scan_box(n, n, n, doublets, true, between);
        char name[80];
        snprintf(name, sizeof name, "box %u, %u collapse_wedge between, doublets %d", n, between, doublets);
        report(name, sc);
        CHECK(sc.firsts > 0);
        CHECK(sc.seconds_ok > 0);
        CHECK(sc.errors.empty());
      }
}
