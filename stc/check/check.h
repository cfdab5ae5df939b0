// Entry points of the STC validator beyond check_stc(): flags for a partial STC (while weaving)
// and the primal link checks build_dual() relies on.
#pragma once
#include "stc/dual/stc.h"

namespace stc {

enum CheckFlags : uint32_t {
  // A growing STC: links may be open (whisker tips), 2-cells may be chains ending on open links,
  // chords may be incomplete, quads may be uncrossed (quad_link invalid), and two open
  // half-faces may share their nodes (a seam still to be made). Only the invariants that apply
  // to the grown part are checked; vertex links (3-cells) are not.
  kCheckPartial = 1,
  // Also reject degeneracies a finished mesh should not keep: degree-2 2-cells (two hexes
  // sharing two faces) and wedge hexes.
  kCheckStrict = 2,
};

// check_stc(s, d) is check_stc(s, 0, d). Invariants of the primal core are checked first, then,
// when s.dual_valid, those of the derived dual against the primal. Returns Status::invalid_stc
// with "invariant 'NAME' broken: ..." naming the first broken invariant and the entities
// (1-based; local faces 1..6 = x- x+ y- y+ z- z+, local edges 1..12).
Status check_stc(const Stc& s, uint32_t flags, Diag& d);

// Array sizes, node ranges, link ranges, link symmetry (link[link[hf]] == hf), quad_link
// agreement, no link to a removed hex or to itself. With allow_open, open links pass.
Status check_links(const Stc& s, bool allow_open, Diag& d);

// The 3-cells (check_stc's finished-mode 'vertex-link'): the hex corners at each node are
// connected through the faces at the node, and the node's link (2-cells, faces and corners at
// it) is a sphere, or a disk on the surface. Nodes with skip_node[v] != 0 are not checked
// (check_wedge_state skips the nodes of wedge z faces); skip_node may be null, else it has one
// entry per node. Needs s.dual_valid.
Status check_vertex_links(const Stc& s, const uint8_t* skip_node, Diag& d);

// "x-" ... "z+" for local faces 0..5.
const char* local_face_name(uint32_t f);

}  // namespace stc
