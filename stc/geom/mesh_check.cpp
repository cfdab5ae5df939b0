// check_hex_mesh: hexcheck.py's checks over sorted incidence buckets (faces and edges bucketed by
// their smallest node, vertex links per node), so the cost is O(n log n) and memory ~80 B/hex.
#include "stc/geom/mesh_check.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "stc/core/hex_table.h"
#include "stc/dual/node_hexes.h"

namespace stc {
namespace geom {

namespace {

constexpr uint32_t kBoundary = 0xffffffffu;   // face_nbr of a face in one hex
constexpr uint32_t kOverShared = 0xfffffffeu; // face_nbr of a face in three or more hexes

void note(MeshCheckReport& r, MeshCheckFailure f, const char* fmt, ...)
    __attribute__((format(printf, 3, 4)));
void note(MeshCheckReport& r, MeshCheckFailure f, const char* fmt, ...) {
  if (r.first_failure != MeshCheckFailure::none) return;
  r.first_failure = f;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(r.message, sizeof r.message, fmt, ap);
  va_end(ap);
}

inline uint32_t node_of(const Mesh& m, uint32_t h, int corner) {
  return m.hexes[HexId(h)].n[corner].idx();
}

// Counting sort of `items` ids into buckets by key(item) in [0, nkeys): start has nkeys+1
// entries, out holds the ids of bucket k at [start[k], start[k+1]) in increasing id order.
template <class KeyFn>
bool bucket(size_t nkeys, uint32_t nitems, KeyFn key, Vec<uint32_t>& start, Vec<uint32_t>& out) {
  if (!start.assign(nkeys + 1, 0u) || !out.resize(nitems)) return false;
  for (uint32_t i = 0; i < nitems; ++i) ++start[key(i) + 1];
  for (size_t k = 0; k < nkeys; ++k) start[k + 1] += start[k];
  // Fill with a moving cursor (start[k] advanced), then shift back.
  for (uint32_t i = 0; i < nitems; ++i) out[start[key(i)]++] = i;
  for (size_t k = nkeys; k > 0; --k) start[k] = start[k - 1];
  start[0] = 0;
  return true;
}

struct FaceRec {
  uint32_t k[3];  // the face's nodes after its smallest, sorted
  uint32_t hf;    // half-face 6*hex + local face
  bool operator<(const FaceRec& o) const {
    if (k[0] != o.k[0]) return k[0] < o.k[0];
    if (k[1] != o.k[1]) return k[1] < o.k[1];
    if (k[2] != o.k[2]) return k[2] < o.k[2];
    return hf < o.hf;
  }
  bool same_face(const FaceRec& o) const {
    return k[0] == o.k[0] && k[1] == o.k[1] && k[2] == o.k[2];
  }
};

inline void cswap(uint32_t& a, uint32_t& b) {
  const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
  a = lo;
  b = hi;
}

inline void sorted_face(const Mesh& m, uint32_t hf, uint32_t s[4]) {
  const uint32_t h = hf / 6, f = hf % 6;
  for (int i = 0; i < 4; ++i) s[i] = node_of(m, h, hex::kFaceCorners[f][i]);
  // Sorting network for 4 (the face pass sorts every half-face).
  cswap(s[0], s[1]);
  cswap(s[2], s[3]);
  cswap(s[0], s[2]);
  cswap(s[1], s[3]);
  cswap(s[1], s[2]);
}

inline uint32_t face_min_node(const Mesh& m, uint32_t hf) {
  const uint32_t h = hf / 6, f = hf % 6;
  uint32_t lo = node_of(m, h, hex::kFaceCorners[f][0]);
  for (int i = 1; i < 4; ++i) {
    const uint32_t x = node_of(m, h, hex::kFaceCorners[f][i]);
    lo = x < lo ? x : lo;
  }
  return lo;
}

// Pairs the half-faces of all hexes: face_nbr[hf] is the half-face on the other side, kBoundary,
// or kOverShared. Counts faces; with a report, records faces in 3+ hexes and self-glued hexes.
// `start` and `items` are scratch (reused across the passes to touch fresh memory only once).
Status match_faces(const Mesh& m, Vec<uint32_t>& face_nbr, size_t* num_faces,
                   MeshCheckReport* r, Vec<uint32_t>& start, Vec<uint32_t>& items, Diag& d) {
  Alloc& a = m.xyz.raw().alloc();
  const uint32_t nh = static_cast<uint32_t>(m.hexes.size());
  const uint32_t nhf = nh * 6u;
  Vec<FaceRec> recs(a);
  auto min_node = [&](uint32_t hf) { return face_min_node(m, hf); };
  if (!bucket(m.xyz.size(), nhf, min_node, start, items) || !face_nbr.resize(nhf))
    return d.fail(Status::out_of_memory, "out of memory pairing the %u faces of %u hexes", nhf, nh);
  size_t faces = 0;
  for (size_t v = 0; v < m.xyz.size(); ++v) {
    const uint32_t b = start[v], e = start[v + 1];
    if (b == e) continue;
    recs.clear();
    for (uint32_t i = b; i < e; ++i) {
      uint32_t s[4];
      sorted_face(m, items[i], s);
      if (!recs.push_back(FaceRec{{s[1], s[2], s[3]}, items[i]}))
        return d.fail(Status::out_of_memory, "out of memory pairing faces at node %zu", v + 1);
    }
    std::sort(recs.begin(), recs.end());
    for (size_t i = 0; i < recs.size();) {
      size_t j = i + 1;
      while (j < recs.size() && recs[j].same_face(recs[i])) ++j;
      ++faces;
      const uint32_t hf0 = recs[i].hf;
      if (j - i == 1) {
        face_nbr[hf0] = kBoundary;
      } else if (j - i == 2) {
        const uint32_t hf1 = recs[i + 1].hf;
        face_nbr[hf0] = hf1;
        face_nbr[hf1] = hf0;
        if (r && hf0 / 6 == hf1 / 6) {
          ++r->hexes_glued_to_themselves;
          note(*r, MeshCheckFailure::hex_glued_to_itself,
               "hex %u: its Exodus sides %d and %d have the same nodes (%zu %u %u %u)",
               hf0 / 6 + 1, hex::kFaceToExodusSide[hf0 % 6], hex::kFaceToExodusSide[hf1 % 6],
               v + 1, recs[i].k[0] + 1, recs[i].k[1] + 1, recs[i].k[2] + 1);
        }
      } else {
        for (size_t k = i; k < j; ++k) face_nbr[recs[k].hf] = kOverShared;
        if (r) {
          ++r->faces_in_3plus_hexes;
          note(*r, MeshCheckFailure::face_in_3plus_hexes,
               "face (nodes %zu %u %u %u) is a side of %zu hexes (hexes %u, %u, %u%s)", v + 1,
               recs[i].k[0] + 1, recs[i].k[1] + 1, recs[i].k[2] + 1, j - i, hf0 / 6 + 1,
               recs[i + 1].hf / 6 + 1, recs[i + 2].hf / 6 + 1, j - i > 3 ? ", ..." : "");
        }
      }
      i = j;
    }
  }
  *num_faces = faces;
  return Status::ok;
}

// Hex pairs sharing two or more faces, counted once per pair as hexcheck.py does.
void count_doublets(const Mesh& m, const Vec<uint32_t>& face_nbr, MeshCheckReport& r) {
  const uint32_t nh = static_cast<uint32_t>(m.hexes.size());
  for (uint32_t h = 0; h < nh; ++h) {
    uint32_t nb[6];
    for (int f = 0; f < 6; ++f) {
      const uint32_t x = face_nbr[h * 6 + f];
      nb[f] = (x == kBoundary || x == kOverShared) ? kBoundary : x / 6;
    }
    for (int f = 0; f < 6; ++f) {
      const uint32_t g = nb[f];
      if (g == kBoundary || g <= h) continue;
      bool first = true, twice = false;
      for (int k = 0; k < f; ++k) first = first && nb[k] != g;
      for (int k = f + 1; k < 6; ++k) twice = twice || nb[k] == g;
      if (first && twice) {
        ++r.hex_pairs_sharing_2plus_faces;
        note(r, MeshCheckFailure::hexes_share_2plus_faces,
             "hexes %u and %u share two or more faces (a degree-2 2-cell)", h + 1, g + 1);
      }
    }
  }
}

inline void edge_nodes(const Mesh& m, uint32_t he, uint32_t* u, uint32_t* w) {
  const uint32_t h = he / 12, e = he % 12;
  *u = node_of(m, h, hex::kEdgeCorners[e][0]);
  *w = node_of(m, h, hex::kEdgeCorners[e][1]);
}

// The two faces of each local edge and the four edges of each face, derived from kFaceCorners
// and kEdgeCorners (the faces holding both corners), so the ring walk rests on the face table
// alone (hex::kEdgeFaces had its rows 10 and 11 swapped until commit 2d2a58d).
struct EdgeFaces {
  uint8_t f[hex::kEdges][2];       // the two faces of each edge
  uint8_t edges[hex::kFaces][4];   // the four edges of each face
  EdgeFaces() {
    uint8_t k[hex::kFaces] = {};
    for (int e = 0; e < hex::kEdges; ++e) {
      int j = 0;
      for (int fc = 0; fc < hex::kFaces; ++fc)
        if (hex::face_position(fc, hex::kEdgeCorners[e][0]) >= 0 &&
            hex::face_position(fc, hex::kEdgeCorners[e][1]) >= 0 && j < 2) {
          f[e][j++] = static_cast<uint8_t>(fc);
          if (k[fc] < 4) edges[fc][k[fc]++] = static_cast<uint8_t>(e);
        }
    }
  }
};

// Walks the hexes around the edge (u, w) of hex h, local edge e, through shared faces. Returns
// false if the hexes reached do not form one closed ring (no boundary face met) or one fan
// (exactly two boundary faces met) through all `k` hexes of the edge; *fan tells which.
bool edge_cycle_ok(const Mesh& m, const Vec<uint32_t>& face_nbr, const EdgeFaces& ef, uint32_t h,
                   uint32_t e, uint32_t k, bool* fan) {
  uint32_t u, w;
  edge_nodes(m, h * 12 + e, &u, &w);
  uint32_t visited = 1, ends = 0;
  bool closed = false, broken = false;
  for (int dir = 0; dir < 2 && !closed && !broken; ++dir) {
    uint32_t cur = h, exit_face = ef.f[e][dir];
    for (;;) {
      const uint32_t nb = face_nbr[cur * 6 + exit_face];
      if (nb == kBoundary) {
        ++ends;
        break;
      }
      if (nb == kOverShared) {
        broken = true;
        break;
      }
      const uint32_t g = nb / 6, gf = nb % 6;
      if (g == h) {
        // Back at the start: a ring only if we came in through the start edge's other face.
        closed = dir == 0 && gf == ef.f[e][1] && g != cur;
        broken = !closed;
        break;
      }
      // The edge (u, w) of g, which must lie on the face we entered g through.
      int found = -1;
      for (int i = 0; i < 4 && found < 0; ++i) {
        const int ge = ef.edges[gf][i];
        uint32_t a, b;
        edge_nodes(m, g * 12 + ge, &a, &b);
        if ((a == u && b == w) || (a == w && b == u)) found = ge;
      }
      if (found < 0 || ++visited > k) {
        broken = true;
        break;
      }
      exit_face = ef.f[found][0] == gf ? ef.f[found][1] : ef.f[found][0];
      cur = g;
    }
  }
  *fan = ends > 0;
  if (broken) return false;
  return closed ? (ends == 0 && visited == k) : (ends == 2 && visited == k);
}

struct EdgeRec {
  uint32_t other;  // the edge's larger node
  uint32_t he;     // half-edge 12*hex + local edge
  bool operator<(const EdgeRec& o) const { return other != o.other ? other < o.other : he < o.he; }
};

// Distinct edges, and the ring / fan condition around each (edges of a repeated node skipped:
// the degenerate hex is already reported).
Status check_edges(const Mesh& m, const Vec<uint32_t>& face_nbr, MeshCheckReport& r,
                   Vec<uint32_t>& start, Vec<uint32_t>& items, Diag& d) {
  Alloc& a = m.xyz.raw().alloc();
  const uint32_t nh = static_cast<uint32_t>(m.hexes.size());
  Vec<EdgeRec> recs(a);
  const EdgeFaces ef;
  auto min_node = [&](uint32_t he) {
    uint32_t u, w;
    edge_nodes(m, he, &u, &w);
    return u < w ? u : w;
  };
  if (!bucket(m.xyz.size(), nh * 12u, min_node, start, items))
    return d.fail(Status::out_of_memory, "out of memory grouping the edges of %u hexes", nh);
  for (size_t v = 0; v < m.xyz.size(); ++v) {
    recs.clear();
    for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
      uint32_t u, w;
      edge_nodes(m, items[i], &u, &w);
      if (!recs.push_back(EdgeRec{u > w ? u : w, items[i]}))
        return d.fail(Status::out_of_memory, "out of memory grouping edges at node %zu", v + 1);
    }
    std::sort(recs.begin(), recs.end());
    for (size_t i = 0; i < recs.size();) {
      size_t j = i + 1;
      while (j < recs.size() && recs[j].other == recs[i].other) ++j;
      ++r.edges;
      bool fan = false;
      if (recs[i].other != v &&
          !edge_cycle_ok(m, face_nbr, ef, recs[i].he / 12, recs[i].he % 12,
                         static_cast<uint32_t>(j - i), &fan)) {
        ++r.bad_edges;
        note(r, fan ? MeshCheckFailure::edge_not_a_fan : MeshCheckFailure::edge_not_a_ring,
             "edge (nodes %zu %u): its %zu hexes (first: hex %u) are not one %s", v + 1,
             recs[i].other + 1, j - i, recs[i].he / 12 + 1,
             fan ? "fan between two boundary faces" : "closed ring");
      }
      i = j;
    }
  }
  return Status::ok;
}

// Boundary quads: marks boundary nodes (flag bit 2), checks every boundary edge is in exactly
// two boundary quads, and computes the boundary's Euler characteristic.
Status check_boundary(const Mesh& m, const Vec<uint32_t>& face_nbr, Vec<uint8_t>& flags,
                      MeshCheckReport& r, Diag& d) {
  Alloc& a = m.xyz.raw().alloc();
  Vec<uint64_t> keys(a);
  const uint32_t nhf = static_cast<uint32_t>(face_nbr.size());
  for (uint32_t hf = 0; hf < nhf; ++hf) {
    if (face_nbr[hf] != kBoundary) continue;
    ++r.boundary_quads;
    uint32_t q[4];
    for (int i = 0; i < 4; ++i) q[i] = node_of(m, hf / 6, hex::kFaceCorners[hf % 6][i]);
    for (int i = 0; i < 4; ++i) {
      if (!(flags[q[i]] & 2)) {
        flags[q[i]] |= 2;
        ++r.boundary_nodes;
      }
      const uint64_t x = q[i], y = q[(i + 1) % 4];
      if (!keys.push_back(x < y ? (x << 32 | y) : (y << 32 | x)))
        return d.fail(Status::out_of_memory, "out of memory listing boundary edges");
    }
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    ++r.boundary_edges;
    if (j - i != 2) {
      ++r.bad_boundary_edges;
      note(r, MeshCheckFailure::boundary_not_closed,
           "boundary edge (nodes %u %u) is in %zu boundary quads, not 2",
           static_cast<uint32_t>(keys[i] >> 32) + 1, static_cast<uint32_t>(keys[i]) + 1, j - i);
    }
    i = j;
  }
  r.boundary_euler = static_cast<int64_t>(r.boundary_nodes) - static_cast<int64_t>(r.boundary_edges) +
                     static_cast<int64_t>(r.boundary_quads);
  return Status::ok;
}

// Vertex links exactly as hexcheck.py builds them: one triangle (the three corner neighbours)
// per hex corner at the node; a boundary node's link must be a connected disk (chi 1, some
// link edges once, none more than twice), an interior node's a connected sphere (chi 2).
Status check_vertex_links(const Mesh& m, const Vec<uint8_t>& flags, MeshCheckReport& r,
                          NodeCorners& inc, Diag& d) {
  Alloc& a = m.xyz.raw().alloc();
  Vec<uint32_t> verts(a), parent(a);
  Vec<uint64_t> edges(a);
  STC_TRY(build_node_corners(hex_span(m), inc, d));
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto local = [&](uint32_t n) {
    return static_cast<uint32_t>(std::lower_bound(verts.begin(), verts.end(), n) - verts.begin());
  };
  for (size_t v = 0; v < m.xyz.size(); ++v) {
    const Span<CornerId> cs = inc.span(NodeId(uint32_t(v)));
    if (cs.empty()) continue;
    verts.clear();
    edges.clear();
    for (CornerId hc : cs) {
      const uint32_t h = hex_of(hc).idx(), c = local_corner(hc);
      uint32_t t[3];
      for (int k = 0; k < 3; ++k) t[k] = node_of(m, h, hex::kCornerNeighbours[c][k]);
      for (int k = 0; k < 3; ++k) {
        const uint64_t x = t[k], y = t[(k + 1) % 3];
        if (!verts.push_back(t[k]) || !edges.push_back(x < y ? (x << 32 | y) : (y << 32 | x)))
          return d.fail(Status::out_of_memory, "out of memory for the link of node %zu", v + 1);
      }
    }
    std::sort(verts.begin(), verts.end());
    if (!verts.resize(static_cast<size_t>(std::unique(verts.begin(), verts.end()) - verts.begin())))
      return d.fail(Status::out_of_memory, "out of memory for the link of node %zu", v + 1);
    std::sort(edges.begin(), edges.end());
    if (!parent.resize(verts.size()))
      return d.fail(Status::out_of_memory, "out of memory for the link of node %zu", v + 1);
    for (uint32_t k = 0; k < verts.size(); ++k) parent[k] = k;
    size_t ne = 0, once = 0, over = 0, comps = verts.size();
    for (size_t i = 0; i < edges.size();) {
      size_t j = i + 1;
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      ++ne;
      if (j - i == 1) ++once;
      if (j - i > 2) ++over;
      const uint32_t x = find(local(static_cast<uint32_t>(edges[i] >> 32)));
      const uint32_t y = find(local(static_cast<uint32_t>(edges[i])));
      if (x != y) {
        parent[x] = y;
        --comps;
      }
      i = j;
    }
    const int64_t chi = static_cast<int64_t>(verts.size()) - static_cast<int64_t>(ne) +
                        static_cast<int64_t>(cs.size());
    const bool boundary = (flags[v] & 2) != 0;
    const bool ok = over == 0 && comps == 1 &&
                    (boundary ? (once > 0 && chi == 1) : (once == 0 && chi == 2));
    if (!ok) {
      ++r.bad_vertex_links;
      note(r, MeshCheckFailure::vertex_link,
           "node %zu (%s): its link (%u triangles, %zu vertices, %zu edges, %zu open, %zu in 3+ "
           "triangles, %zu components, chi %lld) is not a %s",
           v + 1, boundary ? "boundary" : "interior", cs.size(), verts.size(), ne, once, over, comps,
           static_cast<long long>(chi), boundary ? "disk" : "sphere");
    }
  }
  return Status::ok;
}

struct NodeKey {
  int64_t k[3];
  uint32_t node;
  bool operator<(const NodeKey& o) const {
    for (int i = 0; i < 3; ++i)
      if (k[i] != o.k[i]) return k[i] < o.k[i];
    return node < o.node;
  }
};

inline int64_t grid(double x, double tol) {
  // np.round rounds half to even, as nearbyint does in the default rounding mode.
  const double g = std::nearbyint(x / tol);
  return g > 9e18 ? INT64_MAX : (g < -9e18 ? INT64_MIN : static_cast<int64_t>(g));
}

struct QuadKey {
  int64_t k[4];  // sorted node numbers (surface nodes; -1 - node for unmatched mesh nodes)
  uint32_t id;   // surface quad or boundary half-face
  bool operator<(const QuadKey& o) const {
    for (int i = 0; i < 4; ++i)
      if (k[i] != o.k[i]) return k[i] < o.k[i];
    return id < o.id;
  }
  bool same(const QuadKey& o) const {
    return k[0] == o.k[0] && k[1] == o.k[1] && k[2] == o.k[2] && k[3] == o.k[3];
  }
};

inline QuadKey quad_key(const int64_t q[4], uint32_t id) {
  QuadKey r{{q[0], q[1], q[2], q[3]}, id};
  std::sort(r.k, r.k + 4);
  return r;
}

// Position of the first quad in the sorted `keys` with the node set of `q`, or keys.size().
size_t find_quad(const Vec<QuadKey>& keys, const QuadKey& q) {
  const QuadKey probe{{q.k[0], q.k[1], q.k[2], q.k[3]}, 0};
  const QuadKey* p = std::lower_bound(keys.begin(), keys.end(), probe);
  return (p != keys.end() && p->same(q)) ? static_cast<size_t>(p - keys.begin()) : keys.size();
}

// Boundary quads against the surface quads, matching nodes by coordinates like hexcheck.py.
Status compare_surface(const Mesh& m, const Mesh& s, const Vec<uint32_t>& face_nbr,
                       const Vec<uint8_t>& flags, MeshCheckReport& r, Diag& d) {
  Alloc& a = m.xyz.raw().alloc();
  r.has_surface = true;
  r.input_quads = s.quads.size();
  Vec3 lo, hi;
  bounding_box(s, &lo, &hi);
  double scale = fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z));
  if (!(scale > 0)) scale = 1.0;
  const double tol = 1e-6 * scale;

  Vec<NodeKey> keys(a);
  if (!keys.resize(s.xyz.size()))
    return d.fail(Status::out_of_memory, "out of memory matching %zu surface nodes", s.xyz.size());
  for (uint32_t i = 0; i < s.xyz.size(); ++i) {
    const Vec3& p = s.xyz[NodeId(i)];
    keys[i] = NodeKey{{grid(p.x, tol), grid(p.y, tol), grid(p.z, tol)}, i};
  }
  std::sort(keys.begin(), keys.end());
  // A Python dict keeps the last node given for a cell: keep the largest index of each cell.
  size_t nk = 0;
  for (size_t i = 0; i < keys.size(); ++i) {
    const bool last = i + 1 == keys.size() || keys[i + 1].k[0] != keys[i].k[0] ||
                      keys[i + 1].k[1] != keys[i].k[1] || keys[i + 1].k[2] != keys[i].k[2];
    if (last) keys[nk++] = keys[i];
  }
  if (!keys.resize(nk)) return d.fail(Status::out_of_memory, "out of memory");
  auto lookup = [&](int64_t x, int64_t y, int64_t z) -> int64_t {
    const NodeKey probe{{x, y, z}, 0};
    const NodeKey* p = std::lower_bound(keys.begin(), keys.end(), probe);
    if (p != keys.end() && p->k[0] == x && p->k[1] == y && p->k[2] == z) return p->node;
    return -1;
  };

  // Boundary node -> surface node (or -1 - node when none is within the grid neighbourhood).
  Vec<int64_t> node_map(a);
  if (!node_map.resize(m.xyz.size(), -1))
    return d.fail(Status::out_of_memory, "out of memory matching boundary nodes");
  for (uint32_t v = 0; v < m.xyz.size(); ++v) {
    if (!(flags[v] & 2)) continue;
    const Vec3& p = m.xyz[NodeId(v)];
    const int64_t gx = grid(p.x, tol), gy = grid(p.y, tol), gz = grid(p.z, tol);
    int64_t j = lookup(gx, gy, gz);
    if (j < 0) {
      // hexcheck.py scans the 27 cells in this order and keeps the last hit.
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const int64_t f = lookup(gx + dx, gy + dy, gz + dz);
            if (f >= 0) j = f;
          }
    }
    if (j < 0) {
      ++r.boundary_nodes_not_on_input;
      j = -1 - static_cast<int64_t>(v);
    }
    node_map[v] = j;
  }

  Vec<QuadKey> in_b(a), mesh_b(a);
  if (!in_b.resize(s.quads.size()) || !mesh_b.reserve(r.boundary_quads))
    return d.fail(Status::out_of_memory, "out of memory comparing boundary quads");
  for (uint32_t q = 0; q < s.quads.size(); ++q) {
    int64_t n[4];
    for (int i = 0; i < 4; ++i) n[i] = s.quads[QuadId(q)].n[i].idx();
    in_b[q] = quad_key(n, q);
  }
  const uint32_t nhf = static_cast<uint32_t>(face_nbr.size());
  for (uint32_t hf = 0; hf < nhf; ++hf) {
    if (face_nbr[hf] != kBoundary) continue;
    int64_t n[4];
    for (int i = 0; i < 4; ++i) n[i] = node_map[node_of(m, hf / 6, hex::kFaceCorners[hf % 6][i])];
    if (!mesh_b.push_back(quad_key(n, hf)))
      return d.fail(Status::out_of_memory, "out of memory comparing boundary quads");
  }
  std::sort(in_b.begin(), in_b.end());
  std::sort(mesh_b.begin(), mesh_b.end());

  // Set differences (hexcheck.py compares sets, so repeated quads count once).
  size_t i = 0, j = 0;
  while (i < in_b.size() || j < mesh_b.size()) {
    int cmp = 0;
    if (i == in_b.size()) cmp = 1;
    else if (j == mesh_b.size()) cmp = -1;
    else
      for (int c = 0; c < 4 && cmp == 0; ++c)
        cmp = in_b[i].k[c] < mesh_b[j].k[c] ? -1 : (in_b[i].k[c] > mesh_b[j].k[c] ? 1 : 0);
    if (cmp == 0) {
      // Same node set on both sides: compare the corner cycles of one representative each.
      const uint32_t q = in_b[i].id, hf = mesh_b[j].id;
      int64_t bn[4];
      for (int c = 0; c < 4; ++c)
        bn[c] = node_map[node_of(m, hf / 6, hex::kFaceCorners[hf % 6][c])];
      const int64_t s0 = s.quads[QuadId(q)].n[0].idx(), s1 = s.quads[QuadId(q)].n[1].idx();
      for (int c = 0; c < 4; ++c)
        if (bn[c] == s0 && bn[(c + 3) % 4] == s1) ++r.reversed_boundary_quads;
    } else if (cmp < 0) {
      ++r.input_quads_missing;
    } else {
      ++r.extra_boundary_quads;
    }
    // Skip the whole run of equal node sets on the side(s) just consumed.
    if (cmp <= 0) {
      const QuadKey k = in_b[i];
      while (i < in_b.size() && in_b[i].same(k)) ++i;
    }
    if (cmp >= 0) {
      const QuadKey k = mesh_b[j];
      while (j < mesh_b.size() && mesh_b[j].same(k)) ++j;
    }
  }

  // Name the first offending quad of each side in input order.
  if ((r.input_quads_missing || r.extra_boundary_quads) &&
      r.first_failure == MeshCheckFailure::none) {
    for (uint32_t q = 0; q < s.quads.size(); ++q) {
      int64_t n[4];
      for (int c = 0; c < 4; ++c) n[c] = s.quads[QuadId(q)].n[c].idx();
      if (find_quad(mesh_b, quad_key(n, q)) == mesh_b.size()) {
        note(r, MeshCheckFailure::boundary_differs,
             "boundary differs from the surface (%zu surface quads missing, %zu boundary quads "
             "not in the surface): surface quad %u (nodes %lld %lld %lld %lld) is not a boundary "
             "quad of the mesh",
             r.input_quads_missing, r.extra_boundary_quads, q + 1, (long long)n[0] + 1,
             (long long)n[1] + 1, (long long)n[2] + 1, (long long)n[3] + 1);
        break;
      }
    }
    for (uint32_t hf = 0; hf < nhf && r.first_failure == MeshCheckFailure::none; ++hf) {
      if (face_nbr[hf] != kBoundary) continue;
      int64_t n[4];
      for (int c = 0; c < 4; ++c) n[c] = node_map[node_of(m, hf / 6, hex::kFaceCorners[hf % 6][c])];
      if (find_quad(in_b, quad_key(n, hf)) == in_b.size()) {
        uint32_t mn[4];
        for (int c = 0; c < 4; ++c) mn[c] = node_of(m, hf / 6, hex::kFaceCorners[hf % 6][c]) + 1;
        note(r, MeshCheckFailure::boundary_differs,
             "boundary differs from the surface (%zu surface quads missing, %zu boundary quads "
             "not in the surface): the boundary face Exodus side %d of hex %u (nodes %u %u %u %u) "
             "is not a surface quad",
             r.input_quads_missing, r.extra_boundary_quads, hex::kFaceToExodusSide[hf % 6],
             hf / 6 + 1, mn[0], mn[1], mn[2], mn[3]);
      }
    }
  }
  return Status::ok;
}

template <class IdT, class Elem>
Status check_indices(const IdVec<IdT, Elem>& elems, int corners, size_t nn, const char* what,
                     Diag& d) {
  for (IdT e : elems.ids())
    for (int i = 0; i < corners; ++i) {
      const NodeId n = elems[e].n[i];
      if (!n.valid() || n.idx() >= nn)
        return d.fail(Status::index_out_of_range, "%s %u: node %d is %lld, outside 1..%zu", what,
                      e.idx() + 1, i + 1, n.valid() ? (long long)n.idx() + 1 : -1LL, nn);
    }
  return Status::ok;
}

Status check_finite(const Mesh& m, const Vec<uint8_t>& used, const char* what, Diag& d) {
  for (uint32_t v = 0; v < m.xyz.size(); ++v) {
    if (!used[v]) continue;
    const Vec3& p = m.xyz[NodeId(v)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return d.fail(Status::nonfinite_coordinate,
                    "%s node %u has a non-finite coordinate (%g, %g, %g)", what, v + 1, p.x, p.y,
                    p.z);
  }
  return Status::ok;
}

}  // namespace

const char* mesh_check_failure_name(MeshCheckFailure f) {
  switch (f) {
    case MeshCheckFailure::none: return "none";
    case MeshCheckFailure::no_hexes: return "no_hexes";
    case MeshCheckFailure::degenerate_hex: return "degenerate_hex";
    case MeshCheckFailure::face_in_3plus_hexes: return "face_in_3plus_hexes";
    case MeshCheckFailure::hex_glued_to_itself: return "hex_glued_to_itself";
    case MeshCheckFailure::hexes_share_2plus_faces: return "hexes_share_2plus_faces";
    case MeshCheckFailure::edge_not_a_ring: return "edge_not_a_ring";
    case MeshCheckFailure::edge_not_a_fan: return "edge_not_a_fan";
    case MeshCheckFailure::boundary_not_closed: return "boundary_not_closed";
    case MeshCheckFailure::vertex_link: return "vertex_link";
    case MeshCheckFailure::euler: return "euler";
    case MeshCheckFailure::boundary_differs: return "boundary_differs";
  }
  return "unknown";
}

Status check_hex_mesh(const Mesh& mesh, const Mesh* surface, MeshCheckReport& r, Diag& d) {
  r = MeshCheckReport();
  Alloc& a = mesh.xyz.raw().alloc();
  const size_t nh = mesh.hexes.size(), nn = mesh.xyz.size();
  r.hexes = nh;
  r.nodes = nn;
  // Half-edge ids 12 * hex + edge must fit 32 bits.
  if (nh > 0xffffffffu / 12u)
    return d.fail(Status::limit_exceeded, "%zu hexes: the check handles at most %u", nh,
                  0xffffffffu / 12u);
  STC_TRY(check_indices(mesh.hexes, 8, nn, "hex", d));
  if (surface) STC_TRY(check_indices(surface->quads, 4, surface->xyz.size(), "surface quad", d));

  // flags: bit 1 = node of a hex, bit 2 = node of a boundary quad.
  Vec<uint8_t> flags(a);
  if (!flags.assign(nn, 0))
    return d.fail(Status::out_of_memory, "out of memory for the flags of %zu nodes", nn);
  for (HexId h : mesh.hexes.ids())
    for (int i = 0; i < 8; ++i) flags[mesh.hexes[h].n[i].idx()] = 1;
  STC_TRY(check_finite(mesh, flags, "mesh", d));
  if (surface) {
    Vec<uint8_t> sused(a);
    if (!sused.assign(surface->xyz.size(), 0))
      return d.fail(Status::out_of_memory, "out of memory for the surface node flags");
    for (QuadId q : surface->quads.ids())
      for (int i = 0; i < 4; ++i) sused[surface->quads[q].n[i].idx()] = 1;
    STC_TRY(check_finite(*surface, sused, "surface", d));
  }
  for (size_t v = 0; v < nn; ++v) r.used_nodes += flags[v];

  if (nh == 0) {
    note(r, MeshCheckFailure::no_hexes, "the mesh has no HEX8 element (%zu nodes)", nn);
    return Status::ok;
  }

  for (HexId h : mesh.hexes.ids()) {
    const Hex8& e = mesh.hexes[h];
    bool rep = false;
    for (int i = 0; i < 8 && !rep; ++i)
      for (int j = 0; j < i && !rep; ++j)
        if (e.n[i] == e.n[j]) {
          rep = true;
          note(r, MeshCheckFailure::degenerate_hex, "hex %u repeats node %u (corners %d and %d)",
               h.idx() + 1, e.n[i].idx() + 1, j + 1, i + 1);
        }
    r.degenerate_hexes += rep;
  }

  Vec<uint32_t> face_nbr(a), start(a), items(a);
  // The largest bucket pass (12 half-edges per hex) sizes the shared scratch once.
  if (!items.reserve(nh * 12u) || !start.reserve(nn + 1))
    return d.fail(Status::out_of_memory, "out of memory for the incidences of %zu hexes", nh);
  STC_TRY(match_faces(mesh, face_nbr, &r.faces, &r, start, items, d));
  count_doublets(mesh, face_nbr, r);
  STC_TRY(check_edges(mesh, face_nbr, r, start, items, d));
  STC_TRY(check_boundary(mesh, face_nbr, flags, r, d));
  NodeCorners inc;  // in the scratch's blocks (8 of its 12 items per hex): no new pages
  inc.start.swap(start);
  inc.items.adopt_storage(items);
  STC_TRY(check_vertex_links(mesh, flags, r, inc, d));

  r.euler = static_cast<int64_t>(r.used_nodes) - static_cast<int64_t>(r.edges) +
            static_cast<int64_t>(r.faces) - static_cast<int64_t>(nh);
  // For a 3-manifold with boundary chi(M) = chi(dM) / 2; implied by the checks above, kept as
  // a cross-check of the counts.
  if (2 * r.euler != r.boundary_euler)
    note(r, MeshCheckFailure::euler,
         "Euler characteristic %lld (V %zu - E %zu + F %zu - C %zu) is not half the boundary's "
         "%lld",
         static_cast<long long>(r.euler), r.used_nodes, r.edges, r.faces, nh,
         static_cast<long long>(r.boundary_euler));

  if (surface) STC_TRY(compare_surface(mesh, *surface, face_nbr, flags, r, d));

  mesh_quality(mesh, r.quality);
  r.valid = r.first_failure == MeshCheckFailure::none;
  if (r.valid) snprintf(r.message, sizeof r.message, "ok");
  return Status::ok;
}

Status boundary_node_mask(const Mesh& mesh, Vec<uint8_t>& fixed, Diag& d) {
  if (mesh.hexes.size() > 0xffffffffu / 12u)
    return d.fail(Status::limit_exceeded, "%zu hexes: at most %u", mesh.hexes.size(),
                  0xffffffffu / 12u);
  Alloc& a = mesh.xyz.raw().alloc();
  Vec<uint32_t> face_nbr(a), start(a), items(a);
  size_t faces = 0;
  STC_TRY(match_faces(mesh, face_nbr, &faces, nullptr, start, items, d));
  if (!fixed.assign(mesh.xyz.size(), 0))
    return d.fail(Status::out_of_memory, "out of memory for the flags of %zu nodes",
                  mesh.xyz.size());
  for (uint32_t hf = 0; hf < face_nbr.size(); ++hf)
    if (face_nbr[hf] == kBoundary)
      for (int i = 0; i < 4; ++i) fixed[node_of(mesh, hf / 6, hex::kFaceCorners[hf % 6][i])] = 1;
  return Status::ok;
}

}  // namespace geom
}  // namespace stc
