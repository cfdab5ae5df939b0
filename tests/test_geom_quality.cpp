// Tests of the hex quality metrics: scaled Jacobian (hexcheck.py's definition), mean ratio,
// condition number, histogram bins and statistics, on hexes whose values are known in closed form.
#include <doctest/doctest.h>

#include <cmath>
#include <utility>

#include "stc/geom/quality.h"

using namespace stc;
using namespace stc::geom;

namespace {

// Unit cube in Exodus order, scaled by (sx, sy, sz), top face shifted by (tx, 0).
void cube(Vec3 p[8], double sx = 1, double sy = 1, double sz = 1, double tx = 0) {
  const double b[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (int i = 0; i < 8; ++i)
    p[i] = Vec3{b[i][0] * sx + (i >= 4 ? tx : 0.0), b[i][1] * sy, b[i][2] * sz};
}

}  // namespace

TEST_CASE("a cube has scaled Jacobian, mean ratio and condition number 1 at every corner") {
  Vec3 p[8];
  cube(p, 2.0, 2.0, 2.0);
  for (int c = 0; c < 8; ++c) {
    CHECK(corner_scaled_jacobian(p, c) == 1.0);
    CHECK(corner_mean_ratio(p, c) == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(corner_condition_number(p, c) == doctest::Approx(1.0).epsilon(1e-15));
  }
  CHECK(hex_scaled_jacobian(p) == 1.0);
}

TEST_CASE("a box keeps scaled Jacobian 1; its mean ratio sees the aspect ratio") {
  Vec3 p[8];
  cube(p, 1.0, 2.0, 4.0);
  CHECK(hex_scaled_jacobian(p) == 1.0);
  // A = diag(1, 2, 4): 3 det^(2/3) / |A|^2 = 3 * 4 / 21; condition sqrt(21 * (1 + 1/4 + 1/16)) / 3.
  CHECK(corner_mean_ratio(p, 0) == doctest::Approx(12.0 / 21.0).epsilon(1e-14));
  CHECK(corner_condition_number(p, 0) ==
        doctest::Approx(std::sqrt(21.0 * (1.0 + 0.25 + 0.0625)) / 3.0).epsilon(1e-14));
}

TEST_CASE("a sheared hex has scaled Jacobian 1/sqrt(1+s^2)") {
  Vec3 p[8];
  const double s = 0.75;
  cube(p, 1, 1, 1, s);
  // Every corner frame has det 1 and one edge of length sqrt(1 + s^2) (the slanted one); the
  // corners of the top face see the slanted edge downward.
  CHECK(hex_scaled_jacobian(p) == doctest::Approx(1.0 / std::sqrt(1.0 + s * s)).epsilon(1e-15));
  CHECK(corner_scaled_jacobian(p, 0) == doctest::Approx(0.8).epsilon(1e-15));
}

TEST_CASE("a mirrored hex is inverted; a collapsed edge counts as -1") {
  Vec3 p[8];
  cube(p);
  // Swapping bottom and top mirrors the hex: every corner frame is left-handed.
  Vec3 q[8];
  for (int i = 0; i < 4; ++i) {
    q[i] = p[i + 4];
    q[i + 4] = p[i];
  }
  CHECK(hex_scaled_jacobian(q) == -1.0);
  CHECK(corner_mean_ratio(q, 0) == 0.0);
  CHECK(std::isinf(corner_condition_number(q, 0)));
  // Node 5 onto node 1: corner 1's frame has a zero edge, which hexcheck.py scores -1.
  p[5] = p[1];
  CHECK(corner_scaled_jacobian(p, 1) == -1.0);
  CHECK(hex_scaled_jacobian(p) == -1.0);
}

TEST_CASE("a flat hex has scaled Jacobian 0, which is inverted") {
  // The top face slid into the bottom plane: every edge has length, every corner is flat.
  Vec3 p[8];
  cube(p, 1, 1, 0, 0.5);
  CHECK(hex_scaled_jacobian(p) == 0.0);
  const double v[3] = {1.0, 0.5, 0.0};
  QualityStats s;
  quality_stats(v, 3, s);
  CHECK(s.inverted == 1);
}

TEST_CASE("histogram bins cover [-1, 1] in steps of 0.2") {
  CHECK(histogram_bin(-1.0) == 0);
  CHECK(histogram_bin(-0.85) == 0);
  CHECK(histogram_bin(-0.79) == 1);
  CHECK(histogram_bin(0.0) == 5);
  CHECK(histogram_bin(0.19) == 5);
  CHECK(histogram_bin(0.5) == 7);
  CHECK(histogram_bin(0.99) == 9);
  CHECK(histogram_bin(1.0) == 9);
  CHECK(histogram_bin(3.0) == 9);
  CHECK(histogram_bin(-7.0) == 0);
  CHECK(histogram_bin(NAN) == 0);
  CHECK(histogram_bin_lo(5) == doctest::Approx(0.0));
}

TEST_CASE("quality statistics: min, max, mean, worst hex, counts, histogram") {
  const double v[6] = {0.9, -0.3, 0.15, 1.0, 0.0, 0.45};
  QualityStats s;
  quality_stats(v, 6, s);
  CHECK(s.count == 6);
  CHECK(s.min == -0.3);
  CHECK(s.worst_hex == 1);
  CHECK(s.max == 1.0);
  CHECK(s.mean == doctest::Approx((0.9 - 0.3 + 0.15 + 1.0 + 0.0 + 0.45) / 6));
  CHECK(s.inverted == 2);
  CHECK(s.below_0_2 == 3);
  size_t total = 0;
  for (size_t h : s.histogram) total += h;
  CHECK(total == 6);
  CHECK(s.histogram[3] == 1);  // -0.3
  CHECK(s.histogram[5] == 2);  // 0.15, 0.0
  CHECK(s.histogram[7] == 1);  // 0.45
  CHECK(s.histogram[9] == 2);  // 0.9, 1.0

  QualityStats e;
  quality_stats(v, 0, e);
  CHECK(e.count == 0);
  CHECK(e.min == 0.0);
  CHECK(e.worst_hex == HexId::kInvalid);
}

TEST_CASE("mesh_quality and hex_scaled_jacobians agree on a two-hex mesh") {
  Mesh m;
  Vec3 p[8];
  cube(p, 1, 1, 1, 0.75);
  for (int i = 0; i < 8; ++i) REQUIRE(m.xyz.push_back(p[i]));
  // A second hex on top, unsheared relative to its own bottom: nodes 4..7 and 4 new ones.
  for (int i = 4; i < 8; ++i) REQUIRE(m.xyz.push_back(Vec3{p[i].x, p[i].y, p[i].z + 1.0}));
  Hex8 a, b;
  for (int i = 0; i < 8; ++i) a.n[i] = NodeId(i);
  for (int i = 0; i < 4; ++i) {
    b.n[i] = NodeId(4 + i);
    b.n[i + 4] = NodeId(8 + i);
  }
  REQUIRE(m.hexes.push_back(a));
  REQUIRE(m.hexes.push_back(b));
  Vec<double> sj;
  Diag d;
  REQUIRE(hex_scaled_jacobians(m, sj, d) == Status::ok);
  REQUIRE(sj.size() == 2);
  CHECK(sj[0] == doctest::Approx(0.8).epsilon(1e-15));
  CHECK(sj[1] == 1.0);
  QualityStats s1, s2;
  quality_stats(sj.data(), sj.size(), s1);
  mesh_quality(m, s2);
  CHECK(s1.min == s2.min);
  CHECK(s1.mean == s2.mean);
  CHECK(s2.worst_hex == 0);
  CHECK(s2.inverted == 0);
}

TEST_CASE("has_inverted_hex says whether mesh_quality counts an inverted hex, at every scale") {
  // One hex per mesh, of the shapes above and the unit cube scaled so that the frames leave
  // has_inverted_hex's fast range (tiny triple products, huge or tiny edges) on both sides.
  struct Shape {
    double scale;
    int kind;  // 0 sheared cube, 1 mirrored, 2 collapsed edge, 3 flat, 4 one NaN corner
  };
  const Shape shapes[] = {{1, 0},     {1e-20, 0}, {1e-95, 0},  {1e95, 0}, {1e200, 0},
                          {1, 1},     {1e-95, 1}, {1e95, 1},   {1, 2},    {1e-95, 2},
                          {1, 3},     {1e95, 3},  {1, 4},      {1e-20, 4}};
  int inverted = 0;
  for (const Shape& sh : shapes) {
    Vec3 p[8];
    cube(p, sh.scale, sh.scale, sh.kind == 3 ? 0.0 : sh.scale, 0.5 * sh.scale);
    if (sh.kind == 1)
      for (int i = 0; i < 4; ++i) std::swap(p[i], p[i + 4]);
    if (sh.kind == 2) p[5] = p[1];
    if (sh.kind == 4) p[6].x = NAN;
    Mesh m;
    for (int i = 0; i < 8; ++i) REQUIRE(m.xyz.push_back(p[i]));
    Hex8 a;
    for (int i = 0; i < 8; ++i) a.n[i] = NodeId(i);
    REQUIRE(m.hexes.push_back(a));
    QualityStats s;
    mesh_quality(m, s);
    CAPTURE(sh.scale);
    CAPTURE(sh.kind);
    CHECK(has_inverted_hex(m) == (s.inverted > 0));
    inverted += s.inverted > 0;
  }
  // Mirrored, collapsed, flat and NaN-cornered (a NaN edge length scores -1) at every scale;
  // sheared ones are not, nor the one at 1e200, whose corners are all NaN (infinite lengths and
  // triple products), which the fmin over the corners leaves at +infinity.
  CHECK(inverted == 9);
  Mesh none;
  CHECK(!has_inverted_hex(none));
}
