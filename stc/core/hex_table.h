// The one static table of hex combinatorics (Geogram style). Corners use the Exodus HEX8 order;
// local faces are ordered so that faces 2a and 2a+1 are opposite (axis a = x, y, z), which lets
// a chord be walked by `hf ^ 1` without lookups.
#pragma once
#include <cstdint>

namespace stc {
namespace hex {

// Exodus HEX8 corners: 0-3 bottom ring counterclockwise, 4+i above i.
// Axis x runs corner 0->1, axis y 0->3, axis z 0->4.
constexpr int kCorners = 8, kFaces = 6, kEdges = 12;

// Face corners, counterclockwise seen from outside the hex.
// 0: x- (Exodus side 4), 1: x+ (side 2), 2: y- (side 1), 3: y+ (side 3), 4: z- (side 5),
// 5: z+ (side 6).
inline constexpr uint8_t kFaceCorners[kFaces][4] = {
    {0, 4, 7, 3},  // x-
    {1, 2, 6, 5},  // x+
    {0, 1, 5, 4},  // y-
    {2, 3, 7, 6},  // y+
    {0, 3, 2, 1},  // z-
    {4, 5, 6, 7},  // z+
};
// Exodus side number (1-based) of a local face, and back.
inline constexpr uint8_t kFaceToExodusSide[kFaces] = {4, 2, 1, 3, 5, 6};
inline constexpr uint8_t kExodusSideToFace[7] = {255, 2, 1, 3, 0, 4, 5};  // index 1..6
// Edges as corner pairs; edge 4a+k is parallel to axis a (the four edges of one parallel group).
inline constexpr uint8_t kEdgeCorners[kEdges][2] = {
    {0, 1}, {3, 2}, {4, 5}, {7, 6},  // parallel to x
    {0, 3}, {1, 2}, {4, 7}, {5, 6},  // parallel to y
    {0, 4}, {1, 5}, {2, 6}, {3, 7},  // parallel to z
};
// The four edges of each face, edge i joining face corners i and i+1.
inline constexpr uint8_t kFaceEdges[kFaces][4] = {
    {8, 6, 11, 4},  // x-: 0-4, 4-7, 7-3, 3-0
    {5, 10, 7, 9},  // x+: 1-2, 2-6, 6-5, 5-1
    {0, 9, 2, 8},   // y-: 0-1, 1-5, 5-4, 4-0
    {1, 11, 3, 10}, // y+: 2-3, 3-7, 7-6, 6-2
    {4, 1, 5, 0},   // z-: 0-3, 3-2, 2-1, 1-0
    {2, 7, 3, 6},   // z+: 4-5, 5-6, 6-7, 7-4
};
// The two faces containing each edge.
inline constexpr uint8_t kEdgeFaces[kEdges][2] = {
    {2, 4}, {3, 4}, {2, 5}, {3, 5},  // x edges: y-/y+ with z-/z+
    {0, 4}, {1, 4}, {0, 5}, {1, 5},  // y edges: x-/x+ with z-/z+
    {0, 2}, {1, 2}, {1, 3}, {0, 3},  // z edges (0-4, 1-5, 2-6, 3-7): x-/x+ with y-/y+
};
// Neighbour corners of each corner along x, y, z, in the right-handed order used by the scaled
// Jacobian (for a positively oriented hex the triple product is positive).
inline constexpr uint8_t kCornerNeighbours[kCorners][3] = {
    {1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3},
};
// The corner of `face` at position i, and the position of a corner in a face (-1 if absent).
int face_position(int face, int corner);

inline int opposite_face(int f) { return f ^ 1; }
inline int face_axis(int f) { return f >> 1; }
inline int edge_axis(int e) { return e >> 2; }

}  // namespace hex
}  // namespace stc
