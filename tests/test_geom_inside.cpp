// geom::InsideTest (point in a closed quad surface): every point of a half-unit lattice around a
// 3x3x3 box, its rays through the box's edges and vertices included; one volume of two; the
// bent rod's tube, just inside and just outside its skin and past its end caps; out of memory.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "stc/geom/inside.h"
#include "stc/io/surface_io.h"
#include "support/weave_surfaces.h"

using namespace stc;

namespace {

Vec<uint32_t> all_quads(const Mesh& m, uint32_t first = 0, uint32_t count = ~0u) {
  Vec<uint32_t> q;
  const uint32_t n = static_cast<uint32_t>(m.quads.size());
  for (uint32_t k = first; k < n && k - first < count; ++k) REQUIRE(q.push_back(k));
  return q;
}

// Points of the lattice of spacing 0.5 from -0.5 to 3.5 off the surface of the box [0, 3]^3:
// inside exactly when every coordinate is strictly between 0 and 3. Half of them project onto
// the box's edges or vertices (or a quad's diagonal), where the tie rule decides the crossing.
int lattice_errors(const geom::InsideTest& t, Vec3 origin, int* inside_count) {
  int errors = 0;
  *inside_count = 0;
  for (int i = -1; i <= 7; ++i)
    for (int j = -1; j <= 7; ++j)
      for (int k = -1; k <= 7; ++k) {
        const int c[3] = {i, j, k};
        bool on = false, in = true;
        for (int a = 0; a < 3; ++a) {
          on |= c[a] == 0 || c[a] == 6;
          in &= c[a] > 0 && c[a] < 6;
        }
        if (on) continue;
        const Vec3 p{origin.x + 0.5 * i, origin.y + 0.5 * j, origin.z + 0.5 * k};
        *inside_count += in;
        errors += t.inside(p) != in;
      }
  return errors;
}

}  // namespace

TEST_CASE("inside test: the lattice around a 3x3x3 box, rays through its edges and vertices") {
  Mesh m;
  weave_test::make_box_surface(3, 3, 3, m);
  REQUIRE(m.quads.size() == 54);
  const Vec<uint32_t> q = all_quads(m);
  geom::InsideTest t;
  Diag d;
  REQUIRE(t.build(m, q.data(), q.size(), d) == Status::ok);
  CHECK_FALSE(t.empty());
  int in = 0;
  CHECK(lattice_errors(t, Vec3{0, 0, 0}, &in) == 0);
  CHECK(in == 125);  // 5^3 lattice points strictly inside
  // Far away, and just off each face.
  CHECK_FALSE(t.inside(Vec3{100, 1.5, 1.5}));
  CHECK(t.inside(Vec3{1e-9, 1.5, 1.5}));
  CHECK_FALSE(t.inside(Vec3{-1e-9, 1.5, 1.5}));
  CHECK(t.inside(Vec3{1.5, 1.5, 3 - 1e-9}));
  CHECK_FALSE(t.inside(Vec3{1.5, 1.5, 3 + 1e-9}));
}

TEST_CASE("inside test: one volume of a surface of two boxes, the other one outside") {
  Mesh m;
  weave_test::make_box_surface(3, 3, 3, m);
  const uint32_t first = static_cast<uint32_t>(m.quads.size());
  weave_test::append_box_surface(3, 3, 3, m, 1.0, Vec3{5, 0.5, 0.25});
  const Vec<uint32_t> q = all_quads(m, first);
  REQUIRE(q.size() == 54);
  geom::InsideTest t;
  Diag d;
  REQUIRE(t.build(m, q.data(), q.size(), d) == Status::ok);
  int in = 0;
  CHECK(lattice_errors(t, Vec3{5, 0.5, 0.25}, &in) == 0);
  CHECK(in == 125);
  CHECK_FALSE(t.inside(Vec3{1.5, 1.5, 1.5}));  // in the first box, not in this volume
}

TEST_CASE("inside test: bentrod_fine's tube, 0.1 inside and outside its skin, and past its caps") {
  Mesh m;
  Diag d;
  const std::string path = STC_SHARED_DIR "/surfaces/gmsh/bentrod_fine.obj";
  if (read_obj(path.c_str(), m, d) != Status::ok) {
    MESSAGE("skipped: " << path << " is absent");
    return;
  }
  // A quarter of the torus of radii 2 and 0.5 around the z axis, from the x axis to the y
  // axis, closed by two flat disks (../shared/surfaces/gmsh/bentrod.geo); 2764 quads, edges of
  // 0.04-0.11: the facets stay within 0.01 of the skin.
  const Vec<uint32_t> q = all_quads(m);
  REQUIRE(q.size() == 2764);
  geom::InsideTest t;
  REQUIRE(t.build(m, q.data(), q.size(), d) == Status::ok);
  int errors = 0, checked = 0;
  for (int a = 1; a < 40; ++a) {
    const double th = 0.5 * M_PI * a / 40;  // along the tube
    for (int b = 0; b < 16; ++b) {
      const double ph = 2 * M_PI * b / 16 + 0.1;  // around it
      for (const double r : {0.0, 0.25, 0.4, 0.6, 0.9}) {
        const double rr = 2 + r * std::cos(ph);
        const Vec3 p{rr * std::cos(th), rr * std::sin(th), r * std::sin(ph)};
        errors += t.inside(p) != (r < 0.5);
        ++checked;
      }
    }
  }
  CHECK(checked == 39 * 16 * 5);
  CHECK(errors == 0);
  // Past the disk on the x axis (y < 0) and the one on the y axis (x < 0), and in the hole.
  CHECK_FALSE(t.inside(Vec3{2, -0.05, 0}));
  CHECK(t.inside(Vec3{2, 0.05, 0}));
  CHECK_FALSE(t.inside(Vec3{-0.05, 2, 0.1}));
  CHECK(t.inside(Vec3{0.05, 2, 0.1}));
  CHECK_FALSE(t.inside(Vec3{1, 1, 0}));
}

TEST_CASE("inside test: under a byte limit the build fails out_of_memory, naming its quads") {
  Mesh m;
  weave_test::make_box_surface(3, 3, 3, m);
  const Vec<uint32_t> q = all_quads(m);
  constexpr int kFailures = 8;  // 64 B to 8 KiB: the 108 triangles alone take 7776 B
  int failures = 0;
  for (size_t limit = 64; limit < 64 * 1024; limit *= 2) {
    Alloc a;
    a.set_limit(limit);
    geom::InsideTest t(a);
    Diag d;
    const Status s = t.build(m, q.data(), q.size(), d);
    if (s == Status::ok) {
      CHECK(t.inside(Vec3{1.5, 1.5, 1.5}));
      continue;
    }
    ++failures;
    CHECK(s == Status::out_of_memory);
    CHECK(std::string(d.message()).find("54 quads") != std::string::npos);
  }
  CHECK(failures == kFailures);
  CHECK(failures < 10);  // the largest limits suffice
}
