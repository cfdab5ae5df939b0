// The STC model: one structure for the dual of a finished hex mesh, the growing STC of a weave,
// and local surgery (wedge collapse/drive, pillows). Primal core (edited by operations) plus a
// derived dual index (chords, sheets, 2-cells, loops) rebuilt by build_dual() after edits.
#pragma once
#include "stc/core/hex_table.h"
#include "stc/core/ids.h"
#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/mesh/mesh.h"

namespace stc {

// What lies across one side of a centroid: the STC edge's other end.
//   half-face: another hex's side (interior face);
//   quad:      a surface quad (the chord ends on the boundary);
//   open:      nothing yet (a whisker tip / front quad during weaving, or a removed hex).
class Link {
 public:
  static constexpr uint32_t kOpen = 0xffffffffu;
  static constexpr uint32_t kQuadBit = 0x80000000u;
  constexpr Link() : v_(kOpen) {}
  static Link open() { return Link(); }
  static Link to(HalfFaceId hf) { return Link(hf.idx()); }
  static Link to(QuadId q) { return Link(q.idx() | kQuadBit); }
  bool is_open() const { return v_ == kOpen; }
  bool is_quad() const { return v_ != kOpen && (v_ & kQuadBit); }
  bool is_half_face() const { return !(v_ & kQuadBit); }
  HalfFaceId half_face() const { return HalfFaceId(v_); }
  QuadId quad() const { return QuadId(v_ & ~kQuadBit); }
  uint32_t raw() const { return v_; }
  bool operator==(Link o) const { return v_ == o.v_; }

 private:
  constexpr explicit Link(uint32_t v) : v_(v) {}
  uint32_t v_;
};

enum HexFlag : uint8_t {
  kHexAlive = 1,  // cleared when surgery removes the centroid (ids stay stable until compact())
  kHexWedge = 2,  // a degenerate hex (two corners of one face merged) recorded by weaving
};

// A chord's hex sequence item: the hex and the local face it enters through.
struct ChordStep {
  HexId hex;
  uint8_t enter_face;  // local face (0..5) the chord enters through; leaves via enter_face ^ 1
};

enum ChordFlag : uint8_t {
  kChordBlind = 1,             // closed curve, no boundary end
  kChordSelfIntersecting = 2,  // passes through one hex twice (along two axes)
  kChordOnSelfSheet = 4,       // its two sheets are the same sheet (the paper's
                               // "self-intersecting chord": it starts where a loop crosses itself)
  kChordIncomplete = 8,        // an end is an open link (a whisker tip while weaving)
};

// edge_boundary values: how the STC edges around a 2-cell close up.
enum TwoCellKind : uint8_t {
  kTwoCellCycle = 0,     // interior mesh edge: a cycle of STC edges
  kTwoCellSurface = 1,   // boundary mesh edge: a chain with both ends on surface quads
  kTwoCellOpen = 2,      // a chain with an end on an open link (the weaving front)
};

enum LoopFlag : uint8_t {
  kLoopOpen = 1,  // the surface quad mesh ends (an edge in one quad only): a path, not a cycle
};

// The surface quad across edge i (corners i, i+1) of a quad, and that edge's index in it.
struct QuadAdj {
  QuadId quad;
  uint8_t edge;
};

// The derived dual. Everything here is recomputed from the primal core by build_dual().
struct DualIndex {
  void set_alloc(Alloc& a);
  void clear();

  // 2-cells: one per distinct mesh edge (node pair). hex_edge[12*h + e] is the 2-cell of local
  // edge e of hex h; ids are numbered in the order of their first (hex, edge) incidence. A
  // 2-cell is the class of (hex, edge) incidences joined across linked faces, i.e. the ring of
  // hexes rotating around the edge through the links (so they exist on a partial STC too);
  // edge_a < edge_b are its nodes; edge_boundary is a TwoCellKind. edge_faces holds, per
  // 2-cell, the STC edges around it in cyclic order as half-faces (for a boundary edge: a chain
  // from boundary to boundary), and edge_sheet the sheet of each 2-cell; together they cost
  // 72 bytes per hex, so build_dual() leaves both empty: build_two_cell_index() fills them, and
  // two_cell_faces() walks one 2-cell on demand.
  IdVec<EdgeId, NodeId> edge_a, edge_b;
  Vec<EdgeId> hex_edge;
  Csr<EdgeId, HalfFaceId> edge_faces;
  IdVec<EdgeId, uint8_t> edge_boundary;

  // STC edges: canonical FaceId is the smaller half-face of the pair (or the lone boundary one).
  // num_faces counts interior faces once, boundary faces and open half-faces (whisker tips).
  size_t num_faces = 0, num_boundary_faces = 0, num_open_faces = 0;

  // Chords: hex_chord[3*h + a] is the chord along axis a of hex h.
  Vec<ChordId> hex_chord;
  Csr<ChordId, ChordStep> chord_steps;
  IdVec<ChordId, uint8_t> chord_flags;
  IdVec<ChordId, SheetId> chord_sheet_a, chord_sheet_b;
  // For open chords: the boundary quads at both ends (invalid for blind chords). chord_steps
  // runs from end a to end b: the first step enters from quad a, the last leaves to quad b.
  IdVec<ChordId, QuadId> chord_end_a, chord_end_b;
  // The chord ending on each surface quad (invalid while the quad is an uncrossed whisker).
  IdVec<QuadId, ChordId> quad_chord;

  // Sheets: hex_sheet[3*h + a] is the sheet perpendicular to axis a of hex h (it contains the
  // four edges of parallel group a). Each sheet lists its centroids (a hex on the sheet twice,
  // a self-intersection, is listed once), chords and loops; its 2-cells are the edges of group
  // a of its slots (edge_sheet, when filled, maps them back). sheet_euler is V - E + F of the
  // sheet's own quad complex: F = the (hex, axis) slots on the sheet (a hex it passes twice
  // counts twice), E = the (face, pair of opposite face edges) on it (an interior face once),
  // V = its 2-cells (sheet_two_cells). A disk gives 1, an annulus 0, a sphere 2.
  Vec<SheetId> hex_sheet;
  IdVec<EdgeId, SheetId> edge_sheet;
  Csr<SheetId, HexId> sheet_hexes;
  Csr<SheetId, ChordId> sheet_chords;
  Csr<SheetId, LoopId> sheet_loops;
  IdVec<SheetId, int32_t> sheet_euler;
  IdVec<SheetId, uint32_t> sheet_two_cells;  // V of sheet_euler: the 2-cells on each sheet
  IdVec<SheetId, uint8_t> sheet_self_intersecting;

  // Surface loops: chords of the boundary quad mesh, cyclic sequences of boundary quads
  // (a quad crossed twice appears twice), each bounding one sheet.
  // loop_slots parallels loop_quads.items: the slot of the quad the loop uses there (slot s
  // crosses quad edges s and s+2, edge i joining corners i and i+1); quad_loop[2*q + s] is the
  // loop through slot s of quad q. loop_sheet is invalid while its quads are not on hexes.
  Csr<LoopId, QuadId> loop_quads;
  Vec<uint8_t> loop_slots;
  IdVec<LoopId, SheetId> loop_sheet;
  IdVec<LoopId, uint8_t> loop_flags;  // LoopFlag bits
  Vec<LoopId> quad_loop;
  // The surface quad mesh's adjacency, as build_quad_adjacency() gives it: quad_adj[4*q + i].
  Vec<QuadAdj> quad_adj;

  size_t num_chords() const { return chord_flags.size(); }
  // Chords flagged kChordBlind (the others are open: both ends on the surface).
  size_t num_blind_chords() const {
    size_t n = 0;
    for (ChordId c : chord_flags.ids()) n += (chord_flags[c] & kChordBlind) != 0;
    return n;
  }
  size_t num_sheets() const { return sheet_euler.size(); }
  size_t num_loops() const { return loop_sheet.size(); }
  size_t num_edges() const { return edge_a.size(); }
};

class Stc {
 public:
  explicit Stc(Alloc& a = default_alloc());
  Stc(const Stc&) = delete;
  Stc& operator=(const Stc&) = delete;
  void clear();

  // ---- Primal core: the source of truth every operation edits ----
  IdVec<NodeId, Vec3> node_xyz;      // 3-cells (positions may be provisional while weaving)
  IdVec<HexId, Hex8> hex_nodes;      // centroids: corners in Exodus order
  IdVec<HexId, uint8_t> hex_flags;   // HexFlag bits
  IdVec<HexId, BlockId> hex_block;   // element block (volume) of each hex
  IdVec<HalfFaceId, Link> link;      // 6 per hex: the STC edge across each local face
  // Surface quads (boundary of the volume; during weaving: the loops' 2D centroids). quad_link
  // is the hex side on the quad, invalid while the quad is still an uncrossed whisker.
  IdVec<QuadId, Quad4> quad_nodes;
  IdVec<QuadId, HalfFaceId> quad_link;

  // ---- Derived ----
  DualIndex dual;
  bool dual_valid = false;

  size_t num_hexes() const { return hex_nodes.size(); }
  Alloc& alloc() const { return *alloc_; }

 private:
  Alloc* alloc_;
};

// Builds the primal core of `out` from a hex mesh: matches faces (a face in three or more hexes,
// mixed orientation and non-manifold vertices are errors naming the element), links boundary
// faces to quads (the mesh's own boundary quads are created in out.quad_nodes), then build_dual.
Status build_stc_from_hexes(const Mesh& m, Stc& out, Diag& d);
// Recomputes out.dual from the primal core.
Status build_dual(Stc& s, Diag& d);
// build_dual for links just made by face matching (build_stc_from_hexes): rot[hf] (6 per hex)
// already holds each interior face's corner correspondence (corner j of the linked side is
// corner (k - j) & 3 of this side), and the links are trusted to be symmetric, so neither is
// recomputed or revalidated. rot is freed.
Status build_dual_with_rotations(Stc& s, Vec<uint8_t>& rot, Diag& d);
// The validator (MOAB's check_* style): every invariant of the paper and design notes.
// Returns Status::invalid_stc naming the first broken invariant and the entity ids.
// This is the check of a finished STC; stc/check/check.h has the flags for a partial one.
Status check_stc(const Stc& s, Diag& d);

// Lookups for walks around edges, derived from hex::kEdgeFaces and hex::kFaceEdges:
// pos[e][t] is the position of edge e in kFaceEdges[kEdgeFaces[e][t]]; other_t[f][j] is the
// index t in kEdgeFaces of the face other than f holding edge kFaceEdges[f][j]; across[f2][k][i]
// is the local edge of face f2 that edge i (position in kFaceEdges) of a face linked to f2
// with rotation k is (see build_dual_with_rotations): kFaceEdges[f2][(k - 1 - i) & 3].
struct EdgeFaceTable {
  uint8_t pos[12][2];
  uint8_t other_t[6][4];
  uint8_t across[6][4][4];
};
const EdgeFaceTable& edge_face_table();

// ---- Local walks, usable on a partial STC (no derived index needed unless noted) ----
// The surface quad across edge i of each quad: adj[4*q + i] (QuadAdj); quad invalid where no
// other quad has the edge. Edges are matched by node
// pair; an edge in three or more quads fails with non_manifold_edge naming the quads.
Status build_quad_adjacency(const Stc& s, Vec<QuadAdj>& adj, Diag& d);
// The STC edges around the 2-cell of local edge `e` of hex `h`, rotating through the links
// (edges matched by node pair): out gets half-faces, each the side of a hex through which the
// walk leaves it; a chain starts with the hex side at one end (linked to a quad or open) and
// ends with the one at the other end. *kind gets a TwoCellKind. False if the links do not close
// up consistently (a corrupted STC).
bool two_cell_faces(const Stc& s, HexId h, uint32_t e, Vec<HalfFaceId>& out, uint8_t* kind);
// How surface quad q sits on hex side `side`: the r with quad corner i = face corner (r + i) & 3
// (hex::kFaceCorners order), so quad edge i is face edge (r + i) & 3 of hex::kFaceEdges; all
// four corners are matched, so a quad with a repeated node (a collapsed quad) is placed right.
// 4 if the quad is not that side in that orientation.
uint32_t quad_rotation(const Stc& s, QuadId q, HalfFaceId side);
// Fills s.dual.edge_faces and s.dual.edge_sheet (needs a valid dual).
Status build_two_cell_index(Stc& s, Diag& d);
// Moves slot (h, axis) of a sheet across side face `face` (axis_of(face) != axis) into the
// neighbouring hex: *h2, *axis2 get the slot the sheet continues in. Needs dual.hex_edge.
// False when the face is on the surface or open, or the 2-cells do not match.
bool slot_across(const Stc& s, HexId h, uint32_t axis, uint32_t face, HexId* h2, uint32_t* axis2);

}  // namespace stc
