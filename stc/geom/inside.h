// Point in a closed quad surface: ray parity along +z over the quads split into triangles, with
// a grid over (x, y) so that a query reads the few triangles above or below its point.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/mesh/mesh.h"

namespace stc {
namespace geom {

class InsideTest {
 public:
  explicit InsideTest(Alloc& a = default_alloc()) : tri_(a), cell_first_(a), cell_tris_(a) {}
  // The quads quads[0..nq) of m (a closed surface: each edge in two of them). Each quad is two
  // triangles (corners 0 1 2 and 0 2 3): neighbours share their edges, so the triangles close.
  Status build(const Mesh& m, const uint32_t* quads, size_t nq, Diag& d);
  bool empty() const { return tri_.empty(); }
  // Whether p is enclosed: an odd count of triangles whose plane the ray from p along +z
  // crosses. A point on the surface, or whose ray runs through a projected edge, may go either
  // way (the same way every time: the answer depends on p and the surface only).
  bool inside(const Vec3& p) const;

 private:
  struct Tri {
    Vec3 a, b, c;
  };
  Vec<Tri> tri_;
  Vec<uint32_t> cell_first_;  // cell k's triangles: cell_tris_[cell_first_[k], cell_first_[k+1])
  Vec<uint32_t> cell_tris_;
  double x0_ = 0, y0_ = 0, z0_ = 0, x1_ = 0, y1_ = 0, z1_ = 0, inv_ = 0;
  uint32_t nx_ = 0, ny_ = 0;
};

}  // namespace geom
}  // namespace stc
