// build_dual's chords (found by a union-find over slots, walked 16 at a time) against the plain
// walk in hex order written here: the same chord ids, steps, ends and flags, on meshes with
// blind chords, a self-intersecting chord, more chords than walks in flight, and a woven box.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/weave/weave.h"
#include "support/box.h"
#include "support/weave_surfaces.h"

using namespace stc;
using namespace stc::testmesh;

namespace {

// The chords as the walks in hex order give them: a slot not on a chord yet starts one, walked
// back to its end (or once around), then forward.
struct RefChords {
  std::vector<uint32_t> hex_chord;  // per slot, ~0u for removed hexes
  std::vector<std::vector<ChordStep>> steps;
  std::vector<uint8_t> blind, incomplete;
  std::vector<uint32_t> end_a, end_b;  // quad ids or ~0u
};

RefChords reference_chords(const Stc& s) {
  RefChords r;
  const uint32_t nh = uint32_t(s.hex_nodes.size());
  r.hex_chord.assign(size_t(nh) * 3, ~0u);
  for (uint32_t h = 0; h < nh; ++h) {
    if (!(s.hex_flags[HexId(h)] & kHexAlive)) continue;
    for (uint32_t a = 0; a < 3; ++a) {
      if (r.hex_chord[h * 3 + a] != ~0u) continue;
      uint32_t sh = h, se = 2 * a;
      Link end_a = Link::open();
      bool blind = false;
      for (;;) {
        const Link l = s.link[HalfFaceId(sh * 6 + se)];
        if (!l.is_half_face()) {
          end_a = l;
          break;
        }
        sh = l.half_face().idx() / 6;
        se = (l.half_face().idx() % 6) ^ 1u;
        if (sh == h && se == 2 * a) {
          blind = true;
          break;
        }
      }
      const uint32_t c = uint32_t(r.steps.size());
      r.steps.emplace_back();
      Link end_b = Link::open();
      uint32_t ch = sh, e = se;
      for (;;) {
        r.hex_chord[ch * 3 + (e >> 1)] = c;
        r.steps[c].push_back(ChordStep{HexId(ch), uint8_t(e)});
        const Link l = s.link[HalfFaceId(ch * 6 + (e ^ 1u))];
        if (!l.is_half_face()) {
          end_b = l;
          break;
        }
        ch = l.half_face().idx() / 6;
        e = l.half_face().idx() % 6;
        if (ch == sh && e == se) break;
      }
      r.blind.push_back(blind);
      r.incomplete.push_back(!blind && (end_a.is_open() || end_b.is_open()));
      r.end_a.push_back(end_a.is_quad() ? end_a.quad().idx() : ~0u);
      r.end_b.push_back(end_b.is_quad() ? end_b.quad().idx() : ~0u);
    }
  }
  return r;
}

// Compares s.dual's chords with the reference; checks that the sheets of each chord are the
// sheets of its slots' two sides and that sheets are numbered in the order of their first slot.
void check_chords(const Stc& s) {
  REQUIRE(s.dual_valid);
  const DualIndex& D = s.dual;
  const RefChords r = reference_chords(s);
  REQUIRE(D.num_chords() == r.steps.size());
  const uint32_t nh = uint32_t(s.hex_nodes.size());
  size_t slot_mismatch = 0, step_mismatch = 0, flag_mismatch = 0, end_mismatch = 0;
  for (uint32_t x = 0; x < nh * 3; ++x)
    slot_mismatch += (r.hex_chord[x] == ~0u ? ~0u : r.hex_chord[x]) != D.hex_chord[x].idx();
  for (uint32_t c = 0; c < r.steps.size(); ++c) {
    const ChordId id(c);
    const uint32_t n = D.chord_steps.row_size(id);
    if (n != r.steps[c].size()) {
      ++step_mismatch;
      continue;
    }
    for (uint32_t i = 0; i < n; ++i)
      step_mismatch += D.chord_steps.row(id)[i].hex != r.steps[c][i].hex ||
                       D.chord_steps.row(id)[i].enter_face != r.steps[c][i].enter_face;
    flag_mismatch += bool(D.chord_flags[id] & kChordBlind) != bool(r.blind[c]) ||
                     bool(D.chord_flags[id] & kChordIncomplete) != bool(r.incomplete[c]);
    end_mismatch += D.chord_end_a[id].idx() != r.end_a[c] || D.chord_end_b[id].idx() != r.end_b[c];
    if (r.end_a[c] != ~0u) end_mismatch += D.quad_chord[QuadId(r.end_a[c])] != id;
    if (r.end_b[c] != ~0u) end_mismatch += D.quad_chord[QuadId(r.end_b[c])] != id;
  }
  CHECK(slot_mismatch == 0);
  CHECK(step_mismatch == 0);
  CHECK(flag_mismatch == 0);
  CHECK(end_mismatch == 0);
  size_t sheet_mismatch = 0;
  uint32_t next_sheet = 0;
  for (uint32_t h = 0; h < nh; ++h) {
    if (!(s.hex_flags[HexId(h)] & kHexAlive)) continue;
    for (uint32_t a = 0; a < 3; ++a) {
      const ChordId c = D.hex_chord[h * 3 + a];
      const SheetId x = D.hex_sheet[h * 3 + (a + 1) % 3], y = D.hex_sheet[h * 3 + (a + 2) % 3];
      const SheetId sa = D.chord_sheet_a[c], sb = D.chord_sheet_b[c];
      sheet_mismatch += !((x == sa && y == sb) || (x == sb && y == sa));
      const uint32_t sh = D.hex_sheet[h * 3 + a].idx();
      sheet_mismatch += sh > next_sheet;
      if (sh == next_sheet) ++next_sheet;
    }
  }
  CHECK(sheet_mismatch == 0);
  CHECK(next_sheet == D.num_sheets());
}

void build(const Mesh& m, Stc& s) {
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
  Diag dc;
  const Status cs = check_stc(s, dc);
  INFO(std::string(dc.message()));
  REQUIRE(cs == Status::ok);
}

}  // namespace

TEST_CASE("chords of a pillowed box, a ring and a figure-eight match the walks in hex order") {
  SUBCASE("pillowed box: 30 chords, 3 blind") {
    Mesh m;
    pillowed_box(m, 3);
    Stc s;
    build(m, s);
    CHECK(s.dual.num_chords() == 30);
    CHECK(s.dual.num_blind_chords() == 3);
    check_chords(s);
  }
  SUBCASE("annulus ring: blind chords around the ring") {
    Mesh m;
    extrude(annulus(2, 8), 3, m);
    Stc s;
    build(m, s);
    CHECK(s.dual.num_chords() == 2 * 8 + 3 * (2 + 8));
    CHECK(s.dual.num_blind_chords() == 3 * 2);
    check_chords(s);
  }
  SUBCASE("figure-eight: a chord through hexes along two axes") {
    Mesh m;
    extrude(grid_with_chord(6, figure_eight()), 2, m);
    Stc s;
    build(m, s);
    size_t self = 0;
    for (ChordId c : s.dual.chord_flags.ids())
      self += (s.dual.chord_flags[c] & kChordSelfIntersecting) != 0;
    CHECK(self == 2);
    check_chords(s);
  }
  SUBCASE("structured box 9 x 7 x 5: 173 chords, far more than the walks in flight") {
    Mesh m;
    REQUIRE(make_box(m, 9, 7, 5));
    Stc s;
    build(m, s);
    CHECK(s.dual.num_chords() == 9 * 7 + 7 * 5 + 5 * 9);
    check_chords(s);
  }
}

TEST_CASE("chords of a woven box match the walks in hex order (the weave's hex order)") {
  Mesh surf;
  weave_test::make_box_surface(7, 6, 5, surf);
  WeaveOptions opt;
  opt.validate_each_step = true;  // Front::validate after every operation
  Stc out;
  WeaveReport rep;
  Diag d;
  const Status st = weave(surf, opt, out, rep, d);  // check_result: the strict check_stc
  INFO(std::string(d.message()));
  REQUIRE(st == Status::ok);
  CHECK(out.num_hexes() == 7 * 6 * 5);
  CHECK(out.dual.num_chords() == 7 * 6 + 6 * 5 + 5 * 7);
  CHECK(out.dual.num_blind_chords() == 0);
  check_chords(out);
}
