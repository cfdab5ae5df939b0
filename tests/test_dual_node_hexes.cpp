// The node -> hexes and node -> corners tables (stc/dual/node_hexes.h): exact rows on a 2x2x2
// box, a hex repeating a node, skipped dead hexes, the live hexes of an STC after a collapse,
// merged-node counts, and the failures (node out of range, out of memory).
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "stc/dual/node_hexes.h"
#include "support/box.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::testmesh;

namespace {

std::vector<uint32_t> row(const NodeHexes& t, uint32_t v) {
  std::vector<uint32_t> r;
  for (HexId h : t.span(NodeId(v))) r.push_back(h.idx());
  return r;
}
std::vector<uint32_t> row(const NodeCorners& t, uint32_t v) {
  std::vector<uint32_t> r;
  for (CornerId c : t.span(NodeId(v))) r.push_back(c.idx());
  return r;
}

// The rows the long way: every (live) hex per node, once or once per corner.
std::vector<std::vector<uint32_t>> naive(const HexSpan& hs, bool corners) {
  std::vector<std::vector<uint32_t>> r(hs.num_nodes);
  for (uint32_t h = 0; h < hs.count; ++h) {
    if (hs.flags && !(hs.flags[h] & kHexAlive)) continue;
    for (uint32_t c = 0; c < 8; ++c) {
      std::vector<uint32_t>& x = r[hs.hexes[h].n[c].idx()];
      if (corners) x.push_back(8 * h + c);
      else if (x.empty() || x.back() != h) x.push_back(h);
    }
  }
  return r;
}

}  // namespace

TEST_CASE("2x2x2 box: row sizes, the centre node's hexes and corners, every row in order") {
  Mesh m;
  REQUIRE(make_box(m, 2, 2, 2));  // node (i,j,k) = i + 3(j + 3k), hex (i,j,k) = i + 2(j + 2k)
  Diag d;
  NodeHexes hx;
  NodeCorners cs;
  REQUIRE_OK(build_node_hexes(hex_span(m), hx, d));
  REQUIRE_OK(build_node_corners(hex_span(m), cs, d));
  CHECK(hx.rows() == 27);
  CHECK(cs.rows() == 27);
  CHECK(hx.items.size() == 64);
  CHECK(cs.items.size() == 64);
  // 8 box corners in 1 hex, 12 edge midpoints in 2, 6 face centres in 4, the centre in 8.
  int sizes[9] = {};
  for (uint32_t v = 0; v < 27; ++v) ++sizes[hx.row_size(NodeId(v))];
  CHECK(sizes[1] == 8);
  CHECK(sizes[2] == 12);
  CHECK(sizes[4] == 6);
  CHECK(sizes[8] == 1);
  CHECK(hx.max_row_size() == 8);
  CHECK(row(hx, 13) == std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7});
  // The centre is corner 6 of hex 0, 7 of hex 1, 5 of 2, 4 of 3, 2 of 4, 3 of 5, 1 of 6, 0 of 7.
  CHECK(row(cs, 13) == std::vector<uint32_t>{6, 15, 21, 28, 34, 43, 49, 56});
  CHECK(row(hx, 0) == std::vector<uint32_t>{0});
  CHECK(row(cs, 26) == std::vector<uint32_t>{8 * 7 + 6});
  CHECK(row(hx, 4) == std::vector<uint32_t>{0, 1, 2, 3});     // the z = 0 face centre
  CHECK(row(hx, 22) == std::vector<uint32_t>{4, 5, 6, 7});    // the z = 2 face centre
  CHECK(row(hx, 1) == std::vector<uint32_t>{0, 1});           // the edge midpoint (1,0,0)
  CHECK(row(cs, 1) == std::vector<uint32_t>{1, 8});
  const auto want_h = naive(hex_span(m), false), want_c = naive(hex_span(m), true);
  for (uint32_t v = 0; v < 27; ++v) {
    CAPTURE(v);
    CHECK(row(hx, v) == want_h[v]);
    CHECK(row(cs, v) == want_c[v]);
  }
  // Rebuilding into a used table gives the same rows.
  REQUIRE_OK(build_node_hexes(hex_span(m), hx, d));
  CHECK(hx.items.size() == 64);
  CHECK(row(hx, 13) == std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7});
}

TEST_CASE("a hex repeating a node is listed once as a hex, once per corner as corners") {
  Mesh m;
  REQUIRE(make_box(m, 1, 1, 1));
  // Nodes 0 1 3 2 4 5 7 6: corner 7 moved onto corner 6's node 7; node 6 unused.
  m.hexes[HexId(0)].n[7] = m.hexes[HexId(0)].n[6];
  Diag d;
  NodeHexes hx;
  NodeCorners cs;
  REQUIRE_OK(build_node_hexes(hex_span(m), hx, d));
  REQUIRE_OK(build_node_corners(hex_span(m), cs, d));
  CHECK(hx.items.size() == 7);
  CHECK(cs.items.size() == 8);
  CHECK(row(hx, 7) == std::vector<uint32_t>{0});
  CHECK(row(cs, 7) == std::vector<uint32_t>{6, 7});
  CHECK(row(hx, 6).empty());
  CHECK(row(cs, 6).empty());
  CHECK(row(cs, 2) == std::vector<uint32_t>{3});
  Vec<uint32_t> count;
  REQUIRE_OK(count_node_hexes(hex_span(m), nullptr, count, d));
  REQUIRE(count.size() == 8);
  for (uint32_t v = 0; v < 8; ++v) CHECK(count[v] == hx.row_size(NodeId(v)));
}

TEST_CASE("hexes without kHexAlive are left out") {
  Mesh m;
  REQUIRE(make_box(m, 2, 2, 2));
  std::vector<uint8_t> flags(8, uint8_t(kHexAlive));
  flags[3] = 0;
  flags[4] = kHexWedge;  // flagged, but not alive
  HexSpan hs = hex_span(m);
  hs.flags = flags.data();
  Diag d;
  NodeHexes hx;
  NodeCorners cs;
  REQUIRE_OK(build_node_hexes(hs, hx, d));
  REQUIRE_OK(build_node_corners(hs, cs, d));
  CHECK(hx.items.size() == 48);
  CHECK(row(hx, 13) == std::vector<uint32_t>{0, 1, 2, 5, 6, 7});
  CHECK(row(cs, 13) == std::vector<uint32_t>{6, 15, 21, 43, 49, 56});
  CHECK(row(hx, 8).empty());  // node (2,2,0): a corner of hex 3 only
  const auto want = naive(hs, false);
  for (uint32_t v = 0; v < 27; ++v) CHECK(row(hx, v) == want[v]);
}

TEST_CASE("the live hexes of the 4x4x4 box STC after a surface quad collapse") {
  Stc s;
  wedgetest::box_one_wedge(s);  // hex (1,1,3) is a wedge: its top corners 4,6 or 5,7 merged
  Diag d;
  REQUIRE_OK(check_wedge_state(s, d));
  NodeHexes hx;
  NodeCorners cs;
  REQUIRE_OK(build_node_hexes(live_hexes(s), hx, d));
  REQUIRE_OK(build_node_corners(live_hexes(s), cs, d));
  const uint32_t w = wedgetest::box_hex(1, 1, 3);
  const Hex8& wx = s.hex_nodes[HexId(w)];
  uint32_t distinct = 0;
  for (int i = 0; i < 8; ++i) {
    bool seen = false;
    for (int j = 0; j < i; ++j) seen = seen || wx.n[j] == wx.n[i];
    distinct += !seen;
  }
  CHECK(distinct == 7);
  CHECK(count_live_hexes(s) == 64);
  CHECK(hx.items.size() == 64 * 8 - 1);
  CHECK(cs.items.size() == 64 * 8);
  const auto want_h = naive(live_hexes(s), false), want_c = naive(live_hexes(s), true);
  for (uint32_t v = 0; v < s.node_xyz.size(); ++v) {
    CAPTURE(v);
    CHECK(row(hx, v) == want_h[v]);
    CHECK(row(cs, v) == want_c[v]);
  }
}

TEST_CASE("count_node_hexes through a node map: merged nodes count each hex once") {
  Mesh m;
  REQUIRE(make_box(m, 2, 1, 1));  // node (i,j,k) = i + 3(j + 2k): hex 0 nodes 0 1 4 3 6 7 10 9
  std::vector<NodeId> map(12);
  for (uint32_t v = 0; v < 12; ++v) map[v] = NodeId(v);
  map[2] = NodeId(1);   // hex 1 holds both 1 and 2: one hex at the merged node
  map[11] = NodeId(99); // past the nodes: not counted
  Diag d;
  Vec<uint32_t> count;
  REQUIRE_OK(count_node_hexes(hex_span(m), map.data(), count, d));
  const uint32_t want[12] = {1, 2, 0, 1, 2, 1, 1, 2, 1, 1, 2, 0};
  for (uint32_t v = 0; v < 12; ++v) {
    CAPTURE(v);
    CHECK(count[v] == want[v]);
  }
}

TEST_CASE("a node out of range and a failing allocator are Status values, the table empty") {
  Mesh m;
  REQUIRE(make_box(m, 2, 2, 2));
  m.hexes[HexId(5)].n[3] = NodeId(40);
  Diag d;
  NodeHexes hx;
  CHECK(build_node_hexes(hex_span(m), hx, d) == Status::index_out_of_range);
  CHECK(std::string(d.message()) == "hex 6 corner 4 is node 41, outside 1..27");
  CHECK(hx.items.empty());
  m.hexes[HexId(5)].n[3] = NodeId();
  NodeCorners cs;
  CHECK(build_node_corners(hex_span(m), cs, d) == Status::index_out_of_range);
  CHECK(std::string(d.message()) == "hex 6 corner 4 is node -1, outside 1..27");

  REQUIRE(make_box(m, 2, 2, 2));
  // Room for the row starts (28 * 4 bytes) but not the items: the second allocation fails.
  for (size_t limit : {size_t(16), size_t(120)}) {
    CAPTURE(limit);
    Alloc a;
    a.set_limit(limit);
    NodeHexes t;
    t.set_alloc(a);
    CHECK(build_node_hexes(hex_span(m), t, d) == Status::out_of_memory);
    CHECK(std::string(d.message()) == "out of memory for the node-hex incidences of 8 hexes");
    CHECK(t.items.empty());
    CHECK(t.rows() == 0);
    NodeCorners c;
    c.set_alloc(a);
    CHECK(build_node_corners(hex_span(m), c, d) == Status::out_of_memory);
    Vec<uint32_t> count(a);
    if (limit < 27 * 4) CHECK(count_node_hexes(hex_span(m), nullptr, count, d) == Status::out_of_memory);
  }
}
