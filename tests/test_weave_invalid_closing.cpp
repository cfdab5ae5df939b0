// A closing whose STC breaks an invariant is refused by the weave, which goes on past it: the
// shared cube_coarse with its quads reordered once gave a face on three hex sides, and the weave
// ended in invalid_stc on a valid surface.
#include <doctest/doctest.h>

#include <string>

#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/io/surface_io.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"

namespace {

// The order of cube_coarse's 144 quads given by Python 3.11's random.Random(9).shuffle of its
// "f" lines (vertices unchanged): the k-th quad of the reordered surface is quad kOrder[k].
const uint32_t kOrder[144] = {
    133, 58,  65,  71,  139, 100, 122, 134, 77,  56,  126, 41,  83,  105, 4,   136, 61,  27,
    106, 120, 73,  89,  19,  107, 82,  31,  18,  29,  12,  124, 84,  45,  114, 22,  60,  33,
    23,  59,  32,  39,  70,  81,  67,  91,  66,  36,  51,  57,  55,  131, 102, 80,  87,  72,
    46,  38,  103, 9,   110, 44,  96,  94,  127, 24,  116, 117, 104, 78,  141, 63,  119, 121,
    2,   69,  129, 132, 138, 42,  79,  112, 74,  15,  93,  76,  123, 54,  125, 3,   17,  62,
    48,  7,   52,  0,   90,  25,  5,   130, 140, 50,  109, 34,  98,  11,  53,  113, 92,  28,
    137, 26,  37,  13,  142, 101, 49,  88,  99,  8,   75,  135, 111, 64,  16,  14,  6,   30,
    21,  40,  108, 115, 43,  97,  10,  85,  20,  143, 128, 86,  1,   47,  35,  68,  95,  118};

}  // namespace

// Release only: the weave of this order spends about 50 s in searches that find no closing (the
// ASan Debug suite is about 50x slower).
#ifdef NDEBUG
TEST_CASE("cube_coarse reordered: the invalid closings are refused and the weave goes on") {
  using namespace stc;
  Mesh in;
  Diag d;
  const std::string path = STC_SHARED_DIR "/surfaces/gmsh/cube_coarse.obj";
  if (read_obj(path.c_str(), in, d) != Status::ok) {
    MESSAGE("skipped: ../shared/surfaces/gmsh/cube_coarse.obj is not readable: " << d.message());
    return;
  }
  REQUIRE(in.quads.size() == 144);
  Mesh m;
  REQUIRE(m.xyz.copy_from(in.xyz));
  bool pushed = true;
  for (uint32_t k = 0; k < 144; ++k) pushed = pushed && m.quads.push_back(in.quads[QuadId(kOrder[k])]);
  REQUIRE(pushed);

  // Without resolution the weave's closing is only checked, not tried: the case is about the
  // check. Before the check refused them, this weave returned invalid_stc ("invariant
  // 'face-in-two-hexes' broken: the face 98 105 205 239 is on 4 hex sides").
  WeaveOptions o;
  Stc s;
  WeaveReport wr;
  const Status st = weave(m, o, s, wr, d);
  INFO(std::string(d.message()));
  REQUIRE(st == Status::ok);
  CHECK(wr.closings_invalid > 0);
  CHECK(wr.wedges > 0);
  // The result is the weave's valid state with its wedges, and every hex is on the surface's
  // volume: the validator of the wedge state accepts it.
  Diag dc;
  CHECK(check_wedge_state(s, dc) == Status::ok);
  MESSAGE("hexes " << wr.hexes << ", wedges " << wr.wedges << ", invalid closings refused "
                   << wr.closings_invalid << ", searches " << wr.searches);

}
#endif
