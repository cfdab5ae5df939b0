// The node -> hexes and node -> hex corners incidence tables (CSR, ascending ids per node) of a
// hex array, a Mesh or the live hexes of an STC: the one counting sort every phase uses.
#pragma once
#include <cstddef>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/dual/stc.h"
#include "stc/mesh/mesh.h"

namespace stc {

// Here rather than in stc/core: it reads Hex8 (stc/mesh) and the STC's kHexAlive flag, which
// the core (ids, containers, allocator) does not know about.

using NodeHexes = Csr<NodeId, HexId>;      // node -> the hexes with a corner there
using NodeCorners = Csr<NodeId, CornerId>; // node -> the hex corners on it

// The hexes a table is built over: hexes[0..count), nodes < num_nodes; with flags, only the
// hexes whose flags have kHexAlive (an STC's removed hexes keep their ids until compact_stc).
struct HexSpan {
  const Hex8* hexes = nullptr;
  size_t count = 0;
  size_t num_nodes = 0;
  const uint8_t* flags = nullptr;
};
HexSpan hex_span(const Hex8* hexes, size_t count, size_t num_nodes);
HexSpan hex_span(const Mesh& m);
HexSpan live_hexes(const Stc& s);

// Row v: each hex with a corner at v once, even where it repeats v (a wedge's apex), in
// ascending hex id. A corner node at or past num_nodes is index_out_of_range (naming the hex
// and the corner); running out of memory is out_of_memory. out is rebuilt from empty.
Status build_node_hexes(const HexSpan& hs, NodeHexes& out, Diag& d);
// Row v: every corner on v, in ascending 8 * hex + corner (a hex repeating v gives one per
// corner). Errors as build_node_hexes.
Status build_node_corners(const HexSpan& hs, NodeCorners& out, Diag& d);

// The row sizes of build_node_hexes alone, without the rows: count[n] = the hexes at node n,
// with corner node c read as map[c] when map is set (a weave's merged nodes); nodes at or past
// num_nodes are not counted. count is resized to num_nodes. Only running out of memory fails.
Status count_node_hexes(const HexSpan& hs, const NodeId* map, Vec<uint32_t>& count, Diag& d);

}  // namespace stc
