// build_node_hexes, build_node_corners, count_node_hexes (node_hexes.h): a counting sort of the
// hex corners by node, in hex order, so each row comes out in ascending id with no sort.
#include "stc/dual/node_hexes.h"

namespace stc {
namespace {

bool skipped(const HexSpan& hs, size_t h) { return hs.flags && !(hs.flags[h] & kHexAlive); }

// Bit i set: corner i is the first corner of h on its node (all eight on a proper hex).
uint32_t first_corners(const Hex8& hx) {
  uint32_t bits = 0;
  for (int i = 0; i < 8; ++i) {
    bool seen = false;
    for (int j = 0; j < i; ++j) seen = seen || hx.n[j] == hx.n[i];
    if (!seen) bits |= 1u << i;
  }
  return bits;
}

// f(h, c, node) for the corners c that select(hex) marks (a bit per corner) of the hexes hs
// keeps, in hex then corner order; stops at the first f that returns false.
template <class Select, class F>
bool each_corner(const HexSpan& hs, Select select, F f) {
  for (size_t h = 0; h < hs.count; ++h) {
    if (skipped(hs, h)) continue;
    const Hex8& hx = hs.hexes[h];
    const uint32_t bits = select(hx);
    for (uint32_t c = 0; c < 8; ++c)
      if ((bits >> c & 1u) && !f(uint32_t(h), c, hx.n[c])) return false;
  }
  return true;
}

// Rows of the items make(h, c) of those corners, grouped by node in the order met.
template <class Item, class Select, class Make>
Status build_rows(const HexSpan& hs, Select select, Make make, Csr<NodeId, Item>& out,
                  const char* what, Diag& d) {
  out.clear();
  const size_t nn = hs.num_nodes;
  if (hs.count > 0xffffffffu / 8u)
    return d.fail(Status::limit_exceeded, "%zu hexes: at most %u are supported for %s", hs.count,
                  0xffffffffu / 8u, what);
  if (!out.start.assign(nn + 1, 0u))
    return d.fail(Status::out_of_memory, "out of memory for the %s of %zu hexes", what, hs.count);
  uint32_t* st = out.start.data();
  uint32_t bad = 0;
  if (!each_corner(hs, select, [&](uint32_t h, uint32_t c, NodeId v) {
        if (!v.valid() || v.idx() >= nn) {
          bad = 8 * h + c;
          return false;
        }
        ++st[v.idx() + 1];
        return true;
      })) {
    out.clear();
    const NodeId v = hs.hexes[bad / 8].n[bad % 8];
    return d.fail(Status::index_out_of_range, "hex %u corner %u is node %lld, outside 1..%zu",
                  bad / 8 + 1, bad % 8 + 1, v.valid() ? (long long)v.idx() + 1 : -1LL, nn);
  }
  for (size_t v = 0; v < nn; ++v) st[v + 1] += st[v];
  if (!out.items.resize(st[nn])) {
    out.clear();
    return d.fail(Status::out_of_memory, "out of memory for the %s of %zu hexes", what, hs.count);
  }
  Item* it = out.items.data();
  // st[v] is the cursor of row v, which ends where row v + 1 starts; shifted back after.
  each_corner(hs, select, [&](uint32_t h, uint32_t c, NodeId v) {
    it[st[v.idx()]++] = make(h, c);
    return true;
  });
  for (size_t v = nn; v > 0; --v) st[v] = st[v - 1];
  st[0] = 0;
  return Status::ok;
}

}  // namespace

HexSpan hex_span(const Hex8* hexes, size_t count, size_t num_nodes) {
  HexSpan hs;
  hs.hexes = hexes;
  hs.count = count;
  hs.num_nodes = num_nodes;
  return hs;
}

HexSpan hex_span(const Mesh& m) { return hex_span(m.hexes.data(), m.hexes.size(), m.xyz.size()); }

HexSpan live_hexes(const Stc& s) {
  HexSpan hs = hex_span(s.hex_nodes.data(), s.hex_nodes.size(), s.node_xyz.size());
  hs.flags = s.hex_flags.data();
  return hs;
}

Status build_node_hexes(const HexSpan& hs, NodeHexes& out, Diag& d) {
  return build_rows<HexId>(
      hs, first_corners, [](uint32_t h, uint32_t) { return HexId(h); }, out, "node-hex incidences",
      d);
}

Status build_node_corners(const HexSpan& hs, NodeCorners& out, Diag& d) {
  return build_rows<CornerId>(
      hs, [](const Hex8&) { return 0xffu; },
      [](uint32_t h, uint32_t c) { return corner(HexId(h), c); }, out, "node-corner incidences", d);
}

Status count_node_hexes(const HexSpan& hs, const NodeId* map, Vec<uint32_t>& count, Diag& d) {
  if (!count.assign(hs.num_nodes, 0u))
    return d.fail(Status::out_of_memory, "out of memory counting the hexes at %zu nodes",
                  hs.num_nodes);
  for (size_t h = 0; h < hs.count; ++h) {
    if (skipped(hs, h)) continue;
    Hex8 hx = hs.hexes[h];
    if (map)
      for (int c = 0; c < 8; ++c) hx.n[c] = map[hx.n[c].idx()];
    const uint32_t bits = first_corners(hx);
    for (int c = 0; c < 8; ++c)
      if ((bits >> c & 1u) && hx.n[c].idx() < hs.num_nodes) ++count[hx.n[c].idx()];
  }
  return Status::ok;
}

}  // namespace stc
