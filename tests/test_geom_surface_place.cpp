// Tests of place_on_input_surface (nodes of a changed boundary put on the input surface) and of
// the closest point on a triangle it projects with.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "stc/geom/surface_place.h"

using namespace stc;
using namespace stc::geom;

namespace {

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

// The surface of [0,2]^3 with 2 x 2 quads per side: 26 nodes, 24 quads, outward.
void cube_surface(IdVec<NodeId, Vec3>& xyz, IdVec<QuadId, Quad4>& quads) {
  xyz.clear();
  quads.clear();
  // Node ids by lattice point (only surface points get one).
  int id[3][3][3];
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        id[i][j][k] = -1;
        if (i == 1 && j == 1 && k == 1) continue;
        id[i][j][k] = int(xyz.size());
        REQUIRE(xyz.push_back(Vec3{double(i), double(j), double(k)}));
      }
  auto N = [&](int i, int j, int k) { return NodeId(uint32_t(id[i][j][k])); };
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      // z = 0 (normal -z) and z = 2 (+z), y = 0 / 2, x = 0 / 2, counterclockwise from outside.
      REQUIRE(quads.push_back(Quad4{{N(a, b, 0), N(a, b + 1, 0), N(a + 1, b + 1, 0), N(a + 1, b, 0)}}));
      REQUIRE(quads.push_back(Quad4{{N(a, b, 2), N(a + 1, b, 2), N(a + 1, b + 1, 2), N(a, b + 1, 2)}}));
      REQUIRE(quads.push_back(Quad4{{N(a, 0, b), N(a + 1, 0, b), N(a + 1, 0, b + 1), N(a, 0, b + 1)}}));
      REQUIRE(quads.push_back(Quad4{{N(a, 2, b), N(a, 2, b + 1), N(a + 1, 2, b + 1), N(a + 1, 2, b)}}));
      REQUIRE(quads.push_back(Quad4{{N(0, a, b), N(0, a, b + 1), N(0, a + 1, b + 1), N(0, a + 1, b)}}));
      REQUIRE(quads.push_back(Quad4{{N(2, a, b), N(2, a + 1, b), N(2, a + 1, b + 1), N(2, a, b + 1)}}));
    }
}

}  // namespace

TEST_CASE("closest point on a triangle against dense sampling") {
  const Vec3 a{0, 0, 0}, b{2, 0.5, 0}, c{0.3, 1.7, 0.4};
  uint64_t s = 12345;
  auto uni = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) / 9007199254740992.0 * 6.0 - 3.0;
  };
  for (int t = 0; t < 200; ++t) {
    const Vec3 p{uni(), uni(), uni()};
    const Vec3 q = closest_point_on_triangle(p, a, b, c);
    double best = INFINITY;
    const int n = 120;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n, w = 1 - u - v;
        const Vec3 x{w * a.x + u * b.x + v * c.x, w * a.y + u * b.y + v * c.y,
                     w * a.z + u * b.z + v * c.z};
        best = fmin(best, dist(p, x));
      }
    INFO("point " << p.x << " " << p.y << " " << p.z);
    CHECK(dist(p, q) <= best + 1e-12);
    CHECK(dist(p, q) >= best - 0.03);  // the sampling's resolution
  }
}

TEST_CASE("a changed boundary: input nodes restored exactly, a new node spread on the surface") {
  IdVec<NodeId, Vec3> input_xyz;
  IdVec<QuadId, Quad4> input_quads;
  cube_surface(input_xyz, input_quads);
  REQUIRE(input_xyz.size() == 26);
  REQUIRE(input_quads.size() == 24);
  const uint32_t n_in = 26;
  // The result: the input nodes (one moved by the operations), an interior node, and a new
  // node that replaced the centre of the z = 0 side in its four quads (as a drive's new node
  // replaces the apex), placed by the operation at the cube's centre, off the surface.
  IdVec<NodeId, Vec3> xyz;
  REQUIRE(xyz.copy_from(input_xyz));
  uint32_t centre = 0;
  for (uint32_t v = 0; v < n_in; ++v)
    if (input_xyz[NodeId(v)].x == 1 && input_xyz[NodeId(v)].y == 1 && input_xyz[NodeId(v)].z == 0)
      centre = v;
  const NodeId moved(3);
  xyz[moved] = Vec3{0.25, 0.5, 0.75};
  const NodeId interior(n_in), fresh(n_in + 1);
  REQUIRE(xyz.push_back(Vec3{1.1, 0.9, 1.2}));
  REQUIRE(xyz.push_back(Vec3{1, 1, 1}));
  IdVec<QuadId, Quad4> boundary;
  REQUIRE(boundary.copy_from(input_quads));
  int replaced = 0;
  for (QuadId q : boundary.ids())
    for (int i = 0; i < 4; ++i)
      if (boundary[q].n[i].idx() == centre) {
        boundary[q].n[i] = fresh;
        ++replaced;
      }
  REQUIRE(replaced == 4);
  SurfacePlaceReport r;
  Diag d;
  REQUIRE_MESSAGE(place_on_input_surface(xyz, boundary, nullptr, n_in, input_xyz, input_quads,
                                         SurfacePlaceOptions(), r, d) == Status::ok,
                  d.message());
  CHECK(r.restored == 1);
  CHECK(r.placed == 1);
  CHECK(r.sweeps == 10);
  CHECK(r.max_offset == doctest::Approx(1.0));
  CHECK(memcmp(&xyz[moved], &input_xyz[moved], sizeof(Vec3)) == 0);
  for (uint32_t v = 0; v < n_in; ++v)
    if (v != centre) CHECK(memcmp(&xyz[NodeId(v)], &input_xyz[NodeId(v)], sizeof(Vec3)) == 0);
  // The interior node does not move; the new one is at the mean of its four edge neighbours
  // (the midpoints of the z = 0 side's edges), which is on the surface.
  CHECK(xyz[interior].x == 1.1);
  CHECK(xyz[interior].z == 1.2);
  CHECK(dist(xyz[fresh], Vec3{1, 1, 0}) < 1e-12);
  // The centre node itself is on no boundary quad any more: it stays where it was.
  CHECK(memcmp(&xyz[NodeId(centre)], &input_xyz[NodeId(centre)], sizeof(Vec3)) == 0);
}

TEST_CASE("bad arguments are refused with the offending quad named") {
  IdVec<NodeId, Vec3> input_xyz, xyz;
  IdVec<QuadId, Quad4> input_quads, boundary;
  cube_surface(input_xyz, input_quads);
  REQUIRE(xyz.copy_from(input_xyz));
  REQUIRE(boundary.copy_from(input_quads));
  SurfacePlaceReport r;
  Diag d;
  CHECK(place_on_input_surface(xyz, boundary, nullptr, 27, input_xyz, input_quads, SurfacePlaceOptions(),
                               r, d) == Status::invalid_argument);
  boundary[QuadId(5)].n[2] = NodeId(99);
  CHECK(place_on_input_surface(xyz, boundary, nullptr, 26, input_xyz, input_quads, SurfacePlaceOptions(),
                               r, d) == Status::index_out_of_range);
  CHECK(std::string(d.message()).find("boundary quad 6") != std::string::npos);
  // Nothing moved.
  for (NodeId v : xyz.ids()) CHECK(memcmp(&xyz[v], &input_xyz[v], sizeof(Vec3)) == 0);
}
