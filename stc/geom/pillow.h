// A pillow layer under the boundary of a finished STC (every boundary node gets an inner copy,
// every boundary quad its own hex), its inner nodes placed along the vertex normals, and the
// shape figures that decide whether a mesh needs one. Measured on the plantri surfaces (stc
// weave, host_api/api.cpp chooses): a pillow of only the hexes with two or more boundary faces
// is the whole volume on the small meshes and nothing on the large ones (none has such a hex);
// a third layer changed nothing (39 inverted hexes over the 18 meshes that keep any, as with two).
#pragma once
#include <cstdint>

#include "stc/core/status.h"
#include "stc/dual/stc.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace geom {

// Hexes that no placement of the interior nodes can make good: a hex corner whose four nodes
// are all boundary nodes has its scaled Jacobian fixed by the surface (two boundary faces of
// the hex meeting at an edge fix the two corners on that edge). On a box those corners are
// right angles (1); on a rough sphere two boundary faces of one hex meet nearly flat.
struct BoundaryShape {
  uint32_t hexes = 0;                 // live hexes
  uint32_t two_boundary_faces = 0;    // hexes with two or more faces on the boundary
  uint32_t fixed_bad = 0;             // hexes with a fixed corner below the threshold
  double min_fixed_corner = 1;        // lowest scaled Jacobian of a fixed corner (1 if none)
};
// Needs only the primal core (hex_nodes, hex_flags, link, node_xyz). fixed_bad counts hexes
// with a fixed corner whose scaled Jacobian is below threshold.
Status boundary_shape(const Stc& s, double threshold, BoundaryShape& out, Diag& d);

struct BoundaryPillowOptions {
  uint32_t layers = 1;   // pillow layers, each under the last
  // Depth of the layer: the inner copy of a boundary node goes this fraction of the mean length
  // of its boundary edges inward along the vertex normal (the mean of the unit normals of its
  // boundary quads); each further layer is put at the fraction of the one before, halved, so
  // the outermost layer is the thinnest. 0 keeps pillow_hexes' placement (half way toward the
  // mean centre of the hexes at the node).
  double depth = 0.3;
};

struct BoundaryPillowReport {
  uint32_t hexes_before = 0, hexes_after = 0;
  uint32_t layers = 0;        // layers made
  uint32_t nodes_added = 0;
};

// Pillows the whole volume (pillow_hexes on every live hex) o.layers times; the boundary quads
// and their nodes stay exactly as they were (each quad is taken over by its pillow hex). The
// result is validated by pillow_hexes (wo.validate), and the dual is rebuilt. On failure the
// STC is as it was before the failing layer.
Status pillow_boundary(Stc& s, const BoundaryPillowOptions& o, const WedgeOptions& wo,
                       BoundaryPillowReport& r, Diag& d);

}  // namespace geom
}  // namespace stc
