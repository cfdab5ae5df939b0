// Node placement on a boundary that wedge resolution changed: input nodes back at their input
// coordinates, new boundary nodes on the input surface (surface Laplacian, projected).
#pragma once
#include <cstdint>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/mesh/mesh.h"

namespace stc {
namespace geom {

// A quad surface for closest-point queries: each quad split into four triangles at its centroid
// (a non-planar quad has no flat closest point). Linear in the triangles, with bounding-box
// culling: meant for the few nodes of a changed boundary, not for whole meshes.
class SurfaceProjector {
 public:
  explicit SurfaceProjector(Alloc& a = default_alloc()) : tris_(a) {}
  // Errors: index_out_of_range (a quad node beyond xyz), out_of_memory.
  Status build(const IdVec<NodeId, Vec3>& xyz, const IdVec<QuadId, Quad4>& quads, Diag& d);
  bool empty() const { return tris_.empty(); }
  // The closest point to p; *normal (if non-null) gets the unit normal of its triangle (zero
  // for a degenerate one), *corner (if non-null) its distance to the nearer of the triangle's
  // two quad corners. An empty projector returns p.
  Vec3 project(const Vec3& p, Vec3* normal = nullptr, double* corner = nullptr) const;

 private:
  struct Tri {
    Vec3 a, b, c, lo, hi;  // corners and bounding box
  };
  Vec<Tri> tris_;
};

struct SurfacePlaceReport {
  uint32_t restored = 0;      // input nodes that had moved and were put back exactly
  uint32_t placed = 0;        // new boundary nodes placed on the input surface
  uint32_t sweeps = 0;        // surface Laplacian sweeps done
  uint32_t rejected = 0;      // guarded sweep moves refused (a hex at the node got worse)
  double max_offset = 0;      // largest distance of a new node from the input surface before
};

struct SurfacePlaceOptions {
  uint32_t sweeps = 10;       // surface Laplacian sweeps of the new nodes (0: projection only)
};

// xyz: the node positions of the result, changed in place; boundary: its boundary quads;
// hexes: the result's hexes (may be null), which makes the sweeps guarded: a sweep moves a node
// only when the min scaled Jacobian of the hexes at it does not drop.
// Node v < input_nodes is the input node v (ids below input_nodes were kept by the operations
// that changed the surface; the callers guarantee it). Every node of a boundary quad is placed:
//   - an input node that lies on an input quad goes back to input_xyz[v] exactly, so the
//     boundary quads the operations kept are the input quads, point for point;
//   - any other boundary node (new, or an input node on no input quad) goes to the closest
//     point of the input surface, then `sweeps` times to the mean of its boundary-edge
//     neighbours, projected again, so that the opened quads are spread over the surface rather
//     than collapsed at the node they were split from.
// The input surface is the input quads, each split into four triangles at its centroid (a
// non-planar quad has no flat closest point). Interior nodes do not move. Errors:
// index_out_of_range (a quad node beyond xyz or input_xyz), out_of_memory.
Status place_on_input_surface(IdVec<NodeId, Vec3>& xyz, const IdVec<QuadId, Quad4>& boundary,
                              const Vec<Hex8>* hexes, uint32_t input_nodes,
                              const IdVec<NodeId, Vec3>& input_xyz,
                              const IdVec<QuadId, Quad4>& input_quads,
                              const SurfacePlaceOptions& o, SurfacePlaceReport& r, Diag& d);

// The closest point to p on the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace geom
}  // namespace stc
