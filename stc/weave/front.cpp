// The advancing front: plans (pure validity checks) and commits of every local rewrite, the node
// merges that joins imply, and the links they write into the Stc. Every query is local: a fan
// walk, an edge list walk; nothing rescans the front.
#include "stc/weave/front.h"

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

#include "stc/core/hex_table.h"
#include "stc/weave/surface_check.h"

namespace stc {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

inline Vec3 add(Vec3 a, Vec3 b) { return Vec3{a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 sub(Vec3 a, Vec3 b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 mul(Vec3 a, double s) { return Vec3{a.x * s, a.y * s, a.z * s}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double len(Vec3 a) { return std::sqrt(dot(a, a)); }

inline uint32_t qd(uint32_t q, uint32_t i) { return 4 * q + (i & 3); }

// Corner pairs of the 12 hex edges.
constexpr int ec(int e, int s) { return hex::kEdgeCorners[e][s]; }

// Signed volume of a hex at corner positions p: the triple product of its mean edge vector along
// each local axis (positive for a hex oriented as the hex table's).
double signed_volume(const Vec3* p) {
  Vec3 ax[3] = {};
  for (int e = 0; e < 12; ++e) ax[e / 4] = add(ax[e / 4], mul(sub(p[ec(e, 1)], p[ec(e, 0)]), 0.25));
  const Vec3 &x = ax[0], &y = ax[1], &z = ax[2];
  return x.x * (y.y * z.z - y.z * z.y) - x.y * (y.x * z.z - y.z * z.x) +
         x.z * (y.x * z.y - y.y * z.x);
}

}  // namespace

const char* op_name(OpKind k) {
  switch (k) {
    case OpKind::none: return "none";
    case OpKind::glue: return "glue";
    case OpKind::cross: return "cross";
    case OpKind::blind: return "blind";
    case OpKind::strip: return "strip";
    case OpKind::cap: return "cap";
    case OpKind::ring: return "ring";
    case OpKind::close5: return "close5";
    case OpKind::pillow: return "pillow";
    case OpKind::collapse: return "collapse";
    case OpKind::wedge_glue: return "wedge glue";
    case OpKind::layer: return "layer";
  }
  return "?";
}

const char* refusal_name(Refusal r) {
  switch (r) {
    case Refusal::ok: return "ok";
    case Refusal::shape: return "shape";
    case Refusal::repeated_node: return "repeated node";
    case Refusal::low_degree: return "edge degree below three";
    case Refusal::double_cross: return "chords crossing twice";
    case Refusal::edge_exists: return "edge exists";
    case Refusal::surface_merge: return "surface nodes merged";
    case Refusal::merge_conflict: return "merge conflict";
    case Refusal::surface_chord: return "chord without hexes";
    case Refusal::face_exists: return "face exists";
    case Refusal::shared_hex: return "corners of one hex";
  }
  return "?";
}

Front::Front(Alloc& a)
    : alloc_(&a), quads_(a), free_quads_(a), nodes_(a), xyz_(a), edges_(a), free_edges_(a),
      touched_(a), relax_nodes_(a), wedges_(a), own_hexes_(a), hex_ref_next_(a) {}

Status Front::copy_from(const Front& o, Diag& d) {
  if (!quads_.copy_from(o.quads_) || !free_quads_.copy_from(o.free_quads_) ||
      !nodes_.copy_from(o.nodes_) || !xyz_.copy_from(o.xyz_) || !edges_.copy_from(o.edges_) ||
      !free_edges_.copy_from(o.free_edges_) || !touched_.copy_from(o.touched_) ||
      !wedges_.copy_from(o.wedges_) || !own_hexes_.copy_from(o.own_hexes_) ||
      !hex_ref_next_.copy_from(o.hex_ref_next_))
    return d.fail(Status::out_of_memory, "out of memory copying a front of %zu quads",
                  o.live_quads_);
  reserve_hexes_ = o.reserve_hexes_;
  ext_hexes_ = o.ext_hexes_;
  ext_count_ = o.ext_count_;
  live_quads_ = o.live_quads_;
  first_hex_ = o.first_hex_;
  next_hex_ = o.next_hex_;
  first_new_node_ = o.first_new_node_;
  block_ = o.block_;
  stats_ = o.stats_;
  min_interior_degree_ = o.min_interior_degree_;
  interior_slack_ = o.interior_slack_;
  geometry_checks_ = o.geometry_checks_;
  return Status::ok;
}

void Front::release() {
  release_all_but_nodes();
  nodes_.reset();
  xyz_.reset();
}

void Front::release_all_but_nodes() {
  quads_.reset();
  free_quads_.reset();
  edges_.reset();
  free_edges_.reset();
  touched_.reset();
  relax_nodes_.reset();
  wedges_.reset();
  own_hexes_.reset();
  ext_hexes_ = nullptr;
  ext_count_ = 0;
  hex_ref_next_.reset();
  live_quads_ = 0;
}

// ---- setup ------------------------------------------------------------------------------------

static Vec3 quad_normal(const Vec3* p) {
  // Newell's normal of the quad: robust for non-planar quads.
  Vec3 n{0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = p[i], b = p[(i + 1) & 3];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  const double l = len(n);
  return l > 0 ? mul(n, 1.0 / l) : n;
}

Status Front::init(const Mesh& m, const uint32_t* adj, const uint32_t* quads, size_t nq,
                   uint32_t first_new_node, uint32_t first_hex, BlockId block, Diag& d) {
  const auto oom = [&]() {
    return d.fail(Status::out_of_memory, "out of memory starting a front of %zu quads", nq);
  };
  quads_.clear();
  free_quads_.clear();
  edges_.clear();
  free_edges_.clear();
  touched_.clear();
  wedges_.clear();
  own_hexes_.clear();
  ext_hexes_ = nullptr;
  ext_count_ = 0;
  hex_ref_next_.clear();
  stats_ = FrontStats{};
  geometry_checks_ = false;
  const size_t had = nodes_.size() < xyz_.size() ? nodes_.size() : xyz_.size();
  if (!nodes_.resize(first_new_node) || !xyz_.resize(first_new_node) || !quads_.resize(nq))
    return oom();
  for (uint32_t v = 0; v < first_new_node; ++v) {
    // A node an earlier init made (another volume's) keeps its merge and position: the weave's
    // result reads them here once the last volume is woven.
    const bool earlier = v >= m.xyz.size() && v < had;
    nodes_[NodeId(v)] = FrontNode{kNoDart, kNone, earlier ? nodes_[NodeId(v)].parent : v, kNone, 0};
    if (!earlier) xyz_[NodeId(v)] = v < m.xyz.size() ? m.xyz[NodeId(v)] : Vec3{0, 0, 0};
  }
  // Position of a surface quad in `quads` (ascending) by binary search.
  const auto slot = [&](uint32_t q) -> uint32_t {
    size_t lo = 0, hi = nq;
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (quads[mid] < q) lo = mid + 1;
      else hi = mid;
    }
    return static_cast<uint32_t>(lo);
  };
  for (uint32_t k = 0; k < nq; ++k) {
    const uint32_t q = quads[k];
    FrontQuad& f = quads_[FrontQuadId(k)];
    for (int i = 0; i < 4; ++i) {
      f.n[i] = m.quads[QuadId(q)].n[i];
      const uint32_t t = adj[4 * q + i];
      f.twin[i] = qd(slot(t / 4), t % 4);
      FrontNode& fn = nodes_[f.n[i]];
      fn.flags |= kNodeSurface;
      if (fn.dart == kNoDart) fn.dart = qd(k, i);
    }
    f.back = Link::to(QuadId(q));
    f.alive = 1;
  }
  // Surface edges, once each (from the dart whose start has the smaller id), with the number
  // of hexes the dihedral angle asks for.
  for (uint32_t k = 0; k < nq; ++k) {
    const FrontQuad& f = quads_[FrontQuadId(k)];
    for (int i = 0; i < 4; ++i) {
      const NodeId u = f.n[i], v = f.n[(i + 1) & 3];
      if (!(u < v)) continue;
      const FrontQuad& g = quads_[FrontQuadId(f.twin[i] >> 2)];
      Vec3 pf[4], pg[4], cg{0, 0, 0};
      for (int j = 0; j < 4; ++j) {
        pf[j] = xyz_[f.n[j]];
        pg[j] = xyz_[g.n[j]];
        cg = add(cg, mul(pg[j], 0.25));
      }
      const Vec3 nf = quad_normal(pf), ng = quad_normal(pg);
      const Vec3 mid = mul(add(xyz_[u], xyz_[v]), 0.5);
      double c = dot(nf, ng);
      c = c > 1 ? 1 : (c < -1 ? -1 : c);
      const double bend = std::acos(c);  // angle between the outward normals
      const bool convex = dot(nf, sub(cg, mid)) <= 0;
      const double dihedral = convex ? M_PI - bend : M_PI + bend;
      int target = static_cast<int>(std::lround(dihedral / (0.5 * M_PI)));
      target = target < 1 ? 1 : (target > 3 ? 3 : target);
      FrontEdge e;
      e.n[0] = u;
      e.n[1] = v;
      e.next[0] = nodes_[u].edges;
      e.next[1] = nodes_[v].edges;
      e.hexes = 0;
      e.target = static_cast<uint8_t>(target);
      e.flags = kEdgeSurface;
      const uint32_t id = static_cast<uint32_t>(edges_.size());
      if (!edges_.push_back(e)) return oom();
      nodes_[u].edges = id;
      nodes_[v].edges = id;
    }
  }
  for (uint32_t k = 0; k < nq; ++k) set_dart_edges(k);
  live_quads_ = nq;
  first_hex_ = next_hex_ = first_hex;
  first_new_node_ = first_new_node;
  block_ = block;
  // Room for the hexes and nodes the volume will likely take (its volume over the cube of the
  // mean edge length, the weave's own estimate; exact for a box), so that the columns a weave
  // grows one hex at a time are not copied at every growth: on a 40^3 box those copies caused
  // a quarter of the page faults. Only a hint: without room, or under a byte limit, the
  // columns grow as before.
  {
    double l = 0;
    for (uint32_t k = 0; k < nq; ++k) {
      const Quad4& q = m.quads[QuadId(quads[k])];
      for (int i = 0; i < 4; ++i) l += len(sub(m.xyz[q.n[i]], m.xyz[q.n[(i + 1) & 3]]));
    }
    l = nq ? l / (4.0 * double(nq)) : 0;
    const double e = l > 0 ? quad_signed_volume(m, quads, nq) / (l * l * l) : 0;
    reserve_hexes_ = e >= 1 && e < 1e8 ? uint32_t(e) : 0;
    if (reserve_hexes_) {
      const size_t nodes = size_t(first_new_node) + reserve_hexes_;
      (void)reserve_hint(nodes_.raw(), nodes);
      (void)reserve_hint(xyz_.raw(), nodes);
      (void)reserve_hint(hex_ref_next_, 8 * size_t(reserve_hexes_));
      // Edge records are kept (only merges recycle them): about 3 per hex, 2 per quad.
      (void)reserve_hint(edges_.raw(), 3 * size_t(reserve_hexes_) + 2 * nq);
    }
  }
  return Status::ok;
}

// ---- queries ----------------------------------------------------------------------------------

FrontEdgeId Front::edge(NodeId u, NodeId v) const {
  uint32_t e = nodes_[u].edges;
  for (uint32_t guard = 0; e != kNone && guard < (1u << 20); ++guard) {
    const FrontEdge& r = edges_[FrontEdgeId(e)];
    const int s = r.n[0] == u ? 0 : 1;
    if (r.n[1 - s] == v) return FrontEdgeId(e);
    e = r.next[s];
  }
  return FrontEdgeId();
}

uint32_t Front::any_live_quad() const {
  for (uint32_t q = 0; q < quads_.size(); ++q)
    if (quads_[FrontQuadId(q)].alive) return q;
  return kNoDart;
}

uint32_t Front::component_size(uint32_t q0, uint32_t limit) const {
  // Breadth-first over quads through twins, bounded by limit (the caller only needs to know
  // whether a component is small).
  Vec<uint32_t> queue(*alloc_);
  Vec<uint32_t> seen(*alloc_);
  if (!queue.push_back(q0) || !seen.push_back(q0)) return limit;
  for (size_t h = 0; h < queue.size() && queue.size() < limit; ++h) {
    const FrontQuad& f = quads_[FrontQuadId(queue[h])];
    for (int i = 0; i < 4; ++i) {
      const uint32_t t = f.twin[i] >> 2;
      bool dup = false;
      for (uint32_t s : seen)
        if (s == t) {
          dup = true;
          break;
        }
      if (!dup && (!seen.push_back(t) || !queue.push_back(t))) return limit;
    }
  }
  return static_cast<uint32_t>(queue.size() < limit ? queue.size() : limit);
}

void Front::set_dart_edges(uint32_t q) {
  FrontQuad& f = quads_[FrontQuadId(q)];
  for (int i = 0; i < 4; ++i) f.edge[i] = edge(f.n[i], f.n[(i + 1) & 3]).idx();
}

uint32_t Front::dart_of(uint32_t q, NodeId v) const {
  const FrontQuad& f = quads_[FrontQuadId(q)];
  for (int i = 0; i < 4; ++i)
    if (f.n[i] == v) return qd(q, i);
  return kNoDart;
}

bool Front::node_has_corner(NodeId v, uint32_t dart) const {
  return dart != kNoDart && quads_[FrontQuadId(dart >> 2)].alive && dart_node(dart) == v;
}

// ---- plans ------------------------------------------------------------------------------------

namespace {

// What effect_of_hex needs of a placement's pattern (which faces it covers, which corners are
// new), derived from the hex table at compile time: the covered faces, the edges with old
// endpoints and how many covered faces hold each, and the uncovered faces whose four edges are
// old.
struct HexShape {
  uint8_t cover_mask = 0, fresh_mask = 0;
  uint8_t ncover = 0, nedges = 0, nfaces = 0;
  uint8_t cover[6];
  uint8_t edge[12], held[12];
  uint8_t face[6];
};

constexpr HexShape make_shape(uint8_t cover_mask, uint8_t fresh_mask) {
  HexShape s{};
  s.cover_mask = cover_mask;
  s.fresh_mask = fresh_mask;
  int held[12] = {};
  for (int f = 0; f < 6; ++f)
    if ((cover_mask >> f) & 1) s.cover[s.ncover++] = uint8_t(f);
  for (int e = 0; e < 12; ++e) {
    held[e] = ((cover_mask >> hex::kEdgeFaces[e][0]) & 1) +
              ((cover_mask >> hex::kEdgeFaces[e][1]) & 1);
    if (((fresh_mask >> ec(e, 0)) & 1) || ((fresh_mask >> ec(e, 1)) & 1)) continue;
    s.edge[s.nedges] = uint8_t(e);
    s.held[s.nedges++] = uint8_t(held[e]);
  }
  for (int f = 0; f < 6; ++f) {
    if ((cover_mask >> f) & 1) continue;
    bool all_old = true;
    for (int k = 0; k < 4; ++k) {
      const int e = hex::kFaceEdges[f][k];
      all_old = all_old && held[e] > 0 && !((fresh_mask >> ec(e, 0)) & 1) &&
                !((fresh_mask >> ec(e, 1)) & 1);
    }
    if (all_old) s.face[s.nfaces++] = uint8_t(f);
  }
  return s;
}

constexpr uint8_t bits(std::initializer_list<int> l) {
  uint8_t m = 0;
  for (int x : l) m = uint8_t(m | (1u << x));
  return m;
}

// The pattern plan_hex makes for each kind (cover mask by local face, fresh mask by corner),
// known at compile time: effect_of_hex is instantiated per kind, its loops over the pattern
// unrolled with the hex table folded in.
constexpr HexShape shape_of(OpKind k) {
  switch (k) {
    case OpKind::cross: return make_shape(bits({0, 2, 4}), bits({6}));
    case OpKind::blind: return make_shape(bits({0, 4}), bits({5, 6}));
    case OpKind::strip: return make_shape(bits({0, 1, 4}), 0);
    case OpKind::cap: return make_shape(bits({0, 2, 3, 4}), 0);
    case OpKind::ring: return make_shape(bits({0, 1, 2, 3}), 0);
    case OpKind::close5: return make_shape(bits({0, 1, 2, 3, 4}), 0);
    case OpKind::pillow: return make_shape(bits({4}), bits({4, 5, 6, 7}));
    default: return make_shape(0, 0);
  }
}

}  // namespace

// Checks shared by every hex placement: distinct corners and covered quads, no two covered
// faces of one hex, no new edge duplicating an existing one, and the degree of every edge the
// hex finishes. Fills the scoring effect. With `exact` (1: no degree error or overshoot, 2: no
// irregular edge either) the edges are scored first and the placement is given up (false) as
// soon as it cannot be exact: whether an inexact placement is valid is not needed then, and
// an exact one passes every check as in the plain order.
bool Front::effect_of_hex(OpKind kind, const HexPlan& hp, OpEffect& fx, int exact) const {
  switch (kind) {
    case OpKind::cross: return effect_of_shape<int(OpKind::cross)>(hp, fx, exact);
    case OpKind::blind: return effect_of_shape<int(OpKind::blind)>(hp, fx, exact);
    case OpKind::strip: return effect_of_shape<int(OpKind::strip)>(hp, fx, exact);
    case OpKind::cap: return effect_of_shape<int(OpKind::cap)>(hp, fx, exact);
    case OpKind::ring: return effect_of_shape<int(OpKind::ring)>(hp, fx, exact);
    case OpKind::close5: return effect_of_shape<int(OpKind::close5)>(hp, fx, exact);
    case OpKind::pillow: return effect_of_shape<int(OpKind::pillow)>(hp, fx, exact);
    default: return effect_of_shape<int(OpKind::none)>(hp, fx, exact);
  }
}

template <int K>
bool Front::effect_of_shape(const HexPlan& hp, OpEffect& fx, int exact) const {
  // plan_hex, the only caller, lays out exactly its kind's pattern (covered faces, new corners).
  static constexpr HexShape sh = shape_of(OpKind(K));
  fx.front_change = static_cast<int16_t>(6 - 2 * int(sh.ncover));
  const auto corners_and_covers = [&]() {
    // New corners are distinct from every node: only the pairs of old corners, all at once.
    bool repeated = false;
    #pragma GCC unroll 16
    for (int a = 1; a < 8; ++a)
      #pragma GCC unroll 16
      for (int b = 0; b < a; ++b)
        if (!(((sh.fresh_mask >> a) | (sh.fresh_mask >> b)) & 1)) repeated |= hp.c[a] == hp.c[b];
    if (repeated) {
      fx.refusal = Refusal::repeated_node;
      return false;
    }
    uint32_t back_hex[6];
    int nb = 0;
    #pragma GCC unroll 16
    for (int k = 0; k < sh.ncover; ++k) {
      const int f = sh.cover[k];
      #pragma GCC unroll 16
      for (int g = 0; g < k; ++g)
        if (hp.cover[sh.cover[g]] == hp.cover[f]) {
          fx.refusal = Refusal::shape;
          return false;
        }
      const Link b = quads_[FrontQuadId(uint32_t(hp.cover[f]))].back;
      if (b.is_half_face()) {
        const uint32_t h = hex_of(b.half_face()).idx();
        for (int i = 0; i < nb; ++i)
          if (back_hex[i] == h) {
            fx.refusal = Refusal::double_cross;
            return false;
          }
        back_hex[nb++] = h;
      }
    }
    return true;
  };
  if (!exact && !corners_and_covers()) return true;
  // The record of an edge on a covered face is its quad's cached one (the quad's corners are
  // the face's corners): no edge list walk for the edges that stay or leave the front.
  uint32_t rec[12];
  #pragma GCC unroll 16
  for (int e = 0; e < 12; ++e) rec[e] = kNone;
  #pragma GCC unroll 16
  for (int k = 0; k < sh.ncover; ++k) {
    const int f = sh.cover[k];
    const FrontQuad& q = quads_[FrontQuadId(uint32_t(hp.cover[f]))];
    const uint8_t* fc = hex::kFaceCorners[f];
    // The quad runs through the face's corners from its corner j0, in the face's order (face
    // edge i joins face corners i and i+1) or against it.
    int j0 = 0;
    while (j0 < 4 && q.n[j0] != hp.c[fc[0]]) ++j0;
    bool fwd = j0 < 4, rev = j0 < 4;
    for (int i = 1; i < 4 && (fwd || rev); ++i) {
      fwd = fwd && q.n[(j0 + i) & 3] == hp.c[fc[i]];
      rev = rev && q.n[(j0 - i) & 3] == hp.c[fc[i]];
    }
    if (fwd) {
      #pragma GCC unroll 16
      for (int i = 0; i < 4; ++i) rec[hex::kFaceEdges[f][i]] = q.edge[(j0 + i) & 3];
    } else if (rev) {
      #pragma GCC unroll 16
      for (int i = 0; i < 4; ++i) rec[hex::kFaceEdges[f][i]] = q.edge[(j0 + 3 - i) & 3];
    } else {
      for (int i = 0; i < 4; ++i) {
        const int e = hex::kFaceEdges[f][i];
        const NodeId a = hp.c[ec(e, 0)], b = hp.c[ec(e, 1)];
        for (int j = 0; j < 4; ++j) {
          const NodeId u = q.n[j], v = q.n[(j + 1) & 3];
          if ((u == a && v == b) || (u == b && v == a)) {
            rec[e] = q.edge[j];
            break;
          }
        }
      }
    }
  }
  // held (from the shape): how many covered faces hold the edge; two means the edge leaves the
  // front, one that it stays with one more hex, none that it is new.
  #pragma GCC unroll 16
  for (int k = 0; k < sh.nedges; ++k) {
    const int e = sh.edge[k], held = sh.held[k];
    const FrontEdgeId r =
        rec[e] != kNone ? FrontEdgeId(rec[e]) : edge(hp.c[ec(e, 0)], hp.c[ec(e, 1)]);
    if (held == 0) {
      if (r.valid()) {
        fx.refusal = Refusal::edge_exists;
        return !exact;
      }
      continue;
    }
    if (!r.valid()) {  // a front edge always has a record
      fx.refusal = Refusal::shape;
      return !exact;
    }
    const FrontEdge& er = edges_[r];
    const int after = int(er.hexes) + 1;
    if (held == 2) {
      const int need = (er.flags & kEdgeSurface) ? 1 : min_interior_degree_;
      if (after < need) {
        fx.refusal = Refusal::low_degree;
        return !exact;
      }
      ++fx.finished;
      if (!(er.flags & kEdgeSurface) && (after == 3 || after == 5))
        ++fx.irregular;
      else
        fx.degree_error = static_cast<int16_t>(fx.degree_error + std::abs(after - int(er.target)));
    } else if (after > int(er.target)) {
      const int over = after - int(er.target) - ((er.flags & kEdgeSurface) ? 0 : interior_slack_);
      if (over > 0) fx.overshoot = static_cast<int16_t>(fx.overshoot + over);
      else ++fx.irregular;
    }
  }
  // Exactness tested once, after the edges: check_exact's caller reads fx only when the answer
  // is true (nearly every call in a box weave), and a refusal in the loop says false as well.
  if (exact && (fx.degree_error || fx.overshoot || (exact > 1 && fx.irregular))) return false;
  if (exact && !corners_and_covers()) return false;
  // A new face whose four edges all exist (old nodes, old edges) must not repeat a hex side
  // that is not on the front; a face with a new edge cannot exist yet.
  for (int k = 0; k < sh.nfaces; ++k) {
    const uint8_t* fc = hex::kFaceCorners[sh.face[k]];
    const NodeId c4[4] = {hp.c[fc[0]], hp.c[fc[1]], hp.c[fc[2]], hp.c[fc[3]]};
    if (interior_face_exists(c4)) {
      fx.refusal = Refusal::face_exists;
      return !exact;
    }
  }
  return true;
}

OpEffect Front::plan_hex(Op op, HexPlan& hp, int mode) const {
  OpEffect fx;
  fx.refusal = Refusal::shape;
  const uint32_t d = op.dart;
  if (d == kNoDart || !quad_alive(d >> 2)) return fx;
  // The plan is laid out after the kind's test of the front around d (most tests fail).
  const auto reset = [&]() {
    for (int k = 0; k < 6; ++k) hp.cover[k] = -1;
    for (int k = 0; k < 8; ++k) {
      hp.fresh[k] = false;
      hp.c[k] = NodeId();
    }
  };
  const uint32_t A = d >> 2, i = d & 3;
  const FrontQuad& qa = quads_[FrontQuadId(A)];
  const auto node = [&](uint32_t dart) { return dart_node(dart); };
  switch (op.kind) {
    case OpKind::cross: {
      const uint32_t db = rotate(d), dc = rotate(db);
      if (rotate(dc) != d) return fx;  // valence 3 around the start of d
      reset();
      const uint32_t B = db >> 2, C = dc >> 2;
      hp.c[0] = qa.n[i];
      hp.c[3] = qa.n[(i + 1) & 3];
      hp.c[2] = qa.n[(i + 2) & 3];
      hp.c[1] = qa.n[(i + 3) & 3];
      hp.c[5] = node(qd(B, (db & 3) + 2));
      hp.c[4] = node(qd(B, (db & 3) + 3));
      hp.c[7] = node(qd(C, (dc & 3) + 2));
      hp.fresh[6] = true;
      hp.cover[4] = int32_t(A);
      hp.cover[2] = int32_t(B);
      hp.cover[0] = int32_t(C);
      break;
    }
    case OpKind::blind: {
      reset();
      const uint32_t t = twin(d), B = t >> 2, j = t & 3;
      hp.c[0] = qa.n[i];
      hp.c[3] = qa.n[(i + 1) & 3];
      hp.c[2] = qa.n[(i + 2) & 3];
      hp.c[1] = qa.n[(i + 3) & 3];
      hp.c[4] = node(qd(B, j + 2));
      hp.c[7] = node(qd(B, j + 3));
      hp.fresh[5] = hp.fresh[6] = true;
      hp.cover[4] = int32_t(A);
      hp.cover[0] = int32_t(B);
      break;
    }
    case OpKind::strip: {
      reset();
      const uint32_t t1 = twin(d), t3 = twin(qd(A, i + 2));
      hp.c[0] = qa.n[i];
      hp.c[3] = qa.n[(i + 1) & 3];
      hp.c[2] = qa.n[(i + 2) & 3];
      hp.c[1] = qa.n[(i + 3) & 3];
      hp.c[4] = node(qd(t1 >> 2, (t1 & 3) + 2));
      hp.c[7] = node(qd(t1 >> 2, (t1 & 3) + 3));
      hp.c[6] = node(qd(t3 >> 2, (t3 & 3) + 2));
      hp.c[5] = node(qd(t3 >> 2, (t3 & 3) + 3));
      hp.cover[4] = int32_t(A);
      hp.cover[0] = int32_t(t1 >> 2);
      hp.cover[1] = int32_t(t3 >> 2);
      break;
    }
    case OpKind::cap: {
      const uint32_t t = twin(d), B = t >> 2, j = t & 3;
      const uint32_t dcq = rotate(d);          // third quad at the start u of d
      const uint32_t ddq = rotate(t);          // third quad at the end v of d
      // Both ends of d have valence 3: the fans u: A, C, B and v: A, B, D close up.
      if (rotate(dcq) != qd(B, j + 1) || rotate(qd(B, j + 1)) != d || rotate(ddq) != qd(A, i + 1))
        return fx;
      reset();
      hp.c[0] = qa.n[i];
      hp.c[3] = qa.n[(i + 1) & 3];
      hp.c[2] = qa.n[(i + 2) & 3];
      hp.c[1] = qa.n[(i + 3) & 3];
      hp.c[4] = node(qd(B, j + 2));
      hp.c[7] = node(qd(B, j + 3));
      hp.c[5] = node(qd(dcq >> 2, (dcq & 3) + 2));
      hp.c[6] = node(qd(ddq >> 2, (ddq & 3) + 2));
      hp.cover[4] = int32_t(A);
      hp.cover[0] = int32_t(B);
      hp.cover[2] = int32_t(dcq >> 2);
      hp.cover[3] = int32_t(ddq >> 2);
      break;
    }
    case OpKind::ring: {
      const uint32_t t2 = twin(qd(A, i + 1));
      const uint32_t t3 = twin(qd(t2 >> 2, (t2 & 3) + 2));
      const uint32_t t4 = twin(qd(t3 >> 2, (t3 & 3) + 2));
      if (twin(qd(t4 >> 2, (t4 & 3) + 2)) != qd(A, i + 3)) return fx;  // a loop of length 4
      reset();
      hp.c[0] = qa.n[i];
      hp.c[1] = qa.n[(i + 1) & 3];
      hp.c[5] = qa.n[(i + 2) & 3];
      hp.c[4] = qa.n[(i + 3) & 3];
      hp.c[2] = node(qd(t2 >> 2, (t2 & 3) + 2));
      hp.c[6] = node(qd(t2 >> 2, (t2 & 3) + 3));
      hp.c[3] = node(qd(t3 >> 2, (t3 & 3) + 2));
      hp.c[7] = node(qd(t3 >> 2, (t3 & 3) + 3));
      if (node(qd(t4 >> 2, (t4 & 3) + 2)) != hp.c[0] || node(qd(t4 >> 2, (t4 & 3) + 3)) != hp.c[4])
        return fx;
      hp.cover[2] = int32_t(A);
      hp.cover[1] = int32_t(t2 >> 2);
      hp.cover[3] = int32_t(t3 >> 2);
      hp.cover[0] = int32_t(t4 >> 2);
      break;
    }
    case OpKind::close5: {
      reset();
      hp.c[0] = qa.n[i];
      hp.c[3] = qa.n[(i + 1) & 3];
      hp.c[2] = qa.n[(i + 2) & 3];
      hp.c[1] = qa.n[(i + 3) & 3];
      const uint32_t s0 = twin(qd(A, i)), s1 = twin(qd(A, i + 1));
      const uint32_t s2 = twin(qd(A, i + 2)), s3 = twin(qd(A, i + 3));
      hp.c[4] = node(qd(s0 >> 2, (s0 & 3) + 2));
      hp.c[7] = node(qd(s0 >> 2, (s0 & 3) + 3));
      hp.c[6] = node(qd(s1 >> 2, (s1 & 3) + 3));
      hp.c[5] = node(qd(s2 >> 2, (s2 & 3) + 3));
      if (node(qd(s1 >> 2, (s1 & 3) + 2)) != hp.c[7] || node(qd(s2 >> 2, (s2 & 3) + 2)) != hp.c[6] ||
          node(qd(s3 >> 2, (s3 & 3) + 2)) != hp.c[5] || node(qd(s3 >> 2, (s3 & 3) + 3)) != hp.c[4])
        return fx;
      hp.cover[4] = int32_t(A);
      hp.cover[0] = int32_t(s0 >> 2);
      hp.cover[3] = int32_t(s1 >> 2);
      hp.cover[1] = int32_t(s2 >> 2);
      hp.cover[2] = int32_t(s3 >> 2);
      break;
    }
    case OpKind::pillow: {
      reset();
      hp.c[0] = qa.n[i];
      hp.c[3] = qa.n[(i + 1) & 3];
      hp.c[2] = qa.n[(i + 2) & 3];
      hp.c[1] = qa.n[(i + 3) & 3];
      hp.fresh[4] = hp.fresh[5] = hp.fresh[6] = hp.fresh[7] = true;
      hp.cover[4] = int32_t(A);
      break;
    }
    default:
      return fx;
  }
  fx.refusal = Refusal::ok;
  if (!effect_of_hex(op.kind, hp, fx, mode > 0 ? mode : 0)) {
    fx.refusal = Refusal::shape;  // not exact (only asked by check_exact, which says false)
    return fx;
  }
  if (fx.refusal != Refusal::ok || (mode != kPlanCommit && !geometry_checks_)) return fx;
  // Provisional positions of new corners: parallelepiped completion from the corners known.
  for (int c = 0; c < 8; ++c)
    if (!hp.fresh[c]) hp.pos[c] = xyz_[hp.c[c]];
  const auto P = [&](int c) { return hp.pos[c]; };
  if (op.kind == OpKind::cross) {
    // c6 = c0 + (c1-c0) + (c3-c0) + (c4-c0), averaged over the three faces at c6.
    hp.pos[6] = mul(add(add(sub(add(P(2), P(4)), P(0)), sub(add(P(5), P(3)), P(0))),
                        sub(add(P(7), P(1)), P(0))),
                    1.0 / 3.0);
  } else if (op.kind == OpKind::blind) {
    hp.pos[5] = sub(add(P(1), P(4)), P(0));
    hp.pos[6] = sub(add(P(2), P(7)), P(3));
  } else if (op.kind == OpKind::pillow) {
    Vec3 p[4] = {P(0), P(3), P(2), P(1)};  // the covered quad in front order
    const Vec3 n = quad_normal(p);
    double l = 0;
    for (int k = 0; k < 4; ++k) l += len(sub(p[(k + 1) & 3], p[k]));
    l *= 0.25;
    for (int k = 0; k < 4; ++k) hp.pos[4 + k] = sub(P(k), mul(n, l));
  }
  if (geometry_checks_) fx.flat = signed_volume(hp.pos) <= 0;
  return fx;
}

// Node identifications of a glue or collapse: no class of more than two nodes, no two surface
// nodes, no merged nodes joined by an edge, and no two edge records brought onto one node pair
// unless they are one of the identified dart pairs (pd[k], qd[k]).
Refusal Front::check_merges(const NodeId* from, const NodeId* into, int n, const uint32_t* pd,
                            const uint32_t* qdarts, int nd, const uint32_t* except) const {
  if (n == 0) return Refusal::ok;
  // Two corners of one hex never merge: the hex would repeat a node (and a wedge keeps exactly
  // its one merged pair).
  for (int a = 0; a < n; ++a)
    if (share_hex(from[a], into[a], except ? except[a] : kNoDart)) return Refusal::shared_hex;
  for (int a = 0; a < n; ++a) {
    if ((nodes_[from[a]].flags & kNodeSurface) && (nodes_[into[a]].flags & kNodeSurface))
      return Refusal::surface_merge;
    if (edge(from[a], into[a]).valid()) return Refusal::merge_conflict;
    for (int b = 0; b < a; ++b)
      if (from[a] == from[b] || from[a] == into[b] || into[a] == from[b] || into[a] == into[b])
        return Refusal::shape;
  }
  const auto map = [&](NodeId x) {
    for (int a = 0; a < n; ++a)
      if (x == from[a]) return into[a];
    return x;
  };
  // Edge records at the nodes involved, with their endpoints after the merge.
  struct Item {
    uint32_t rec;
    uint32_t lo, hi;
  };
  Item items[192];
  int ni = 0;
  for (int a = 0; a < n; ++a)
    for (int s = 0; s < 2; ++s) {
      const NodeId v = s ? into[a] : from[a];
      uint32_t e = nodes_[v].edges;
      while (e != kNone) {
        const FrontEdge& r = edges_[FrontEdgeId(e)];
        const int side = r.n[0] == v ? 0 : 1;
        const uint32_t x = map(r.n[0]).idx(), y = map(r.n[1]).idx();
        if (x == y) return Refusal::merge_conflict;
        bool dup = false;
        for (int k = 0; k < ni; ++k)
          if (items[k].rec == e) {
            dup = true;
            break;
          }
        if (!dup) {
          if (ni == 192) return Refusal::shape;  // a pathological valence
          items[ni++] = Item{e, x < y ? x : y, x < y ? y : x};
        }
        e = r.next[side];
      }
    }
  const auto rec_of = [&](uint32_t dart) { return dart_edge(dart).idx(); };
  for (int a = 0; a < ni; ++a)
    for (int b = 0; b < a; ++b) {
      if (items[a].lo != items[b].lo || items[a].hi != items[b].hi) continue;
      bool intended = false;
      for (int k = 0; k < nd && !intended; ++k) {
        const uint32_t ra = rec_of(pd[k]), rb = rec_of(qdarts[k]);
        intended = (ra == items[a].rec && rb == items[b].rec) ||
                   (ra == items[b].rec && rb == items[a].rec);
      }
      if (!intended) return Refusal::merge_conflict;
    }
  return Refusal::ok;
}

OpEffect Front::plan_fold(uint32_t glue_dart, const uint32_t* fold_darts, int nfold,
                          FoldPlan& fp) const {
  OpEffect fx;
  fx.refusal = Refusal::shape;
  fp.glue_p = fp.glue_q = kNoDart;
  fp.nfold = fp.npairs = fp.nmerge = 0;
  NodeId cand[4][2];
  uint32_t cand_hex[4] = {kNoDart, kNoDart, kNoDart, kNoDart};  // the wedge hex a merge folds
  uint32_t merge_hex[2] = {kNoDart, kNoDart};
  int ncand = 0;
  uint32_t removed[4];
  int nremoved = 0;
  // Whiskers glued to themselves: a hex side, not already a wedge, its opposite corners merged.
  for (int k = 0; k < nfold; ++k) {
    const uint32_t fd = fold_darts[k];
    if (fd == kNoDart || !quad_alive(fd >> 2)) return fx;
    const uint32_t R = fd >> 2, i = fd & 3;
    const FrontQuad& fr = quads_[FrontQuadId(R)];
    if (fr.back.is_quad()) {
      fx.refusal = Refusal::surface_chord;
      return fx;
    }
    if (is_wedge_hex(hex_of(fr.back.half_face()).idx())) return fx;  // one wedge face per hex
    for (int r = 0; r < nremoved; ++r)
      if (removed[r] == R || hex_of(quads_[FrontQuadId(removed[r])].back.half_face()) ==
                                 hex_of(fr.back.half_face()))
        return fx;  // one wedge face per hex, also within one operation
    for (uint32_t m = 0; m < 4; ++m)
      if ((twin(qd(R, i + m)) >> 2) == R) return fx;
    if ((twin(qd(R, i)) >> 2) == (twin(qd(R, i + 1)) >> 2) ||
        (twin(qd(R, i + 2)) >> 2) == (twin(qd(R, i + 3)) >> 2))
      return fx;  // a corner of valence two: seam it instead
    removed[nremoved++] = R;
    fp.fold_dart[fp.nfold++] = fd;
    // Edges at corner i+1 are identified, and those at corner i+3.
    fp.pd[fp.npairs] = qd(R, i);
    fp.qd[fp.npairs] = qd(R, i + 1);
    fp.glue_pair[fp.npairs++] = false;
    fp.pd[fp.npairs] = qd(R, i + 3);
    fp.qd[fp.npairs] = qd(R, i + 2);
    fp.glue_pair[fp.npairs++] = false;
    cand_hex[ncand] = hex_of(fr.back.half_face()).idx();
    cand[ncand][0] = fr.n[i];
    cand[ncand++][1] = fr.n[(i + 2) & 3];
  }
  double elen = 0;
  if (glue_dart != kNoDart) {
    if (!quad_alive(glue_dart >> 2)) return fx;
    const uint32_t t = twin(glue_dart);
    const uint32_t P = glue_dart >> 2, Q = t >> 2, i = glue_dart & 3, j = t & 3;
    if (P == Q) return fx;
    for (int r = 0; r < nremoved; ++r)
      if (removed[r] == P || removed[r] == Q) return fx;
    const FrontQuad &fpq = quads_[FrontQuadId(P)], &fqq = quads_[FrontQuadId(Q)];
    if (fpq.back.is_quad() && fqq.back.is_quad()) {
      fx.refusal = Refusal::surface_chord;
      return fx;
    }
    if (fpq.back.is_half_face() && fqq.back.is_half_face() &&
        hex_of(fpq.back.half_face()) == hex_of(fqq.back.half_face())) {
      fx.refusal = Refusal::double_cross;
      return fx;
    }
    fp.glue_p = P;
    fp.glue_q = Q;
    removed[nremoved++] = P;
    removed[nremoved++] = Q;
    for (uint32_t k = 0; k < 4; ++k) {
      fp.pd[fp.npairs] = qd(P, i + k);
      fp.qd[fp.npairs] = qd(Q, j + 4 - k);
      fp.glue_pair[fp.npairs++] = true;
      elen += len(sub(xyz_[fpq.n[(i + k + 1) & 3]], xyz_[fpq.n[(i + k) & 3]]));
    }
    elen *= 0.25;
    for (uint32_t k = 2; k < 4; ++k) {
      cand[ncand][0] = fpq.n[(i + k) & 3];
      cand[ncand++][1] = fqq.n[(j + 5 - k) & 3];
    }
  }
  fx.front_change = static_cast<int16_t>(-nremoved);
  // Distinct merges; a node in two different merges would merge three nodes: refused.
  for (int c = 0; c < ncand; ++c) {
    const NodeId x = cand[c][0], y = cand[c][1];
    if (x == y) continue;
    bool dup = false;
    for (int m = 0; m < fp.nmerge; ++m) {
      const bool same = (fp.from[m] == x && fp.into[m] == y) || (fp.from[m] == y && fp.into[m] == x);
      if (same) {
        dup = true;
        if (cand_hex[c] != kNoDart) merge_hex[m] = cand_hex[c];
        continue;
      }
      if (fp.from[m] == x || fp.into[m] == x || fp.from[m] == y || fp.into[m] == y) return fx;
    }
    if (dup) continue;
    if (fp.nmerge == 2) return fx;
    // The surface node survives; otherwise the older node.
    const bool xs = nodes_[x].flags & kNodeSurface, ys = nodes_[y].flags & kNodeSurface;
    const bool keep_x = xs != ys ? xs : x < y;
    fp.from[fp.nmerge] = keep_x ? y : x;
    fp.into[fp.nmerge] = keep_x ? x : y;
    merge_hex[fp.nmerge] = cand_hex[c];
    if (elen > 0) {
      const double dist = len(sub(xyz_[x], xyz_[y])) / elen;
      if (dist > fx.geometry) fx.geometry = dist;
    }
    ++fp.nmerge;
  }
  fx.merges = uint8_t(fp.nmerge);
  fx.refusal = check_merges(fp.from, fp.into, fp.nmerge, fp.pd, fp.qd, fp.npairs, merge_hex);
  if (fx.refusal != Refusal::ok) return fx;
  // Coinciding faces are looked for last (the costly test), but refuse before a merge conflict
  // found by the cheap tests below, as if they came first.
  const auto coincide = [&]() {
    uint32_t ga = kNoDart, gb = kNoDart;
    if (fp.glue_p != kNoDart) {
      const Link bp = quads_[FrontQuadId(fp.glue_p)].back, bq = quads_[FrontQuadId(fp.glue_q)].back;
      if (bp.is_half_face()) ga = bp.half_face().idx();
      if (bq.is_half_face()) gb = bq.half_face().idx();
    }
    return fp.nmerge && faces_coincide(fp.from, fp.into, fp.nmerge, ga, gb);
  };
  fx.refusal = Refusal::shape;
  // Rewire on paper, in order: a pair whose darts are twins is an edge leaving the front; the
  // others make their outer neighbours twins. No outer neighbour may be a removed quad.
  uint32_t ov_from[16], ov_to[16];
  int nov = 0;
  const auto cur = [&](uint32_t dd) {
    for (int o = nov - 1; o >= 0; --o)
      if (ov_from[o] == dd) return ov_to[o];
    return twin(dd);
  };
  bool internal[8];
  for (int k = 0; k < fp.npairs; ++k) {
    const uint32_t ta = cur(fp.pd[k]);
    internal[k] = ta == fp.qd[k];
    if (internal[k]) continue;
    const uint32_t tb = cur(fp.qd[k]);
    ov_from[nov] = ta;
    ov_to[nov++] = tb;
    ov_from[nov] = tb;
    ov_to[nov++] = ta;
  }
  // In the end every live quad's rewired dart must face a live quad.
  for (int o = 0; o < nov; ++o) {
    bool from_removed = false, to_removed = false;
    for (int r = 0; r < nremoved; ++r) {
      from_removed |= (ov_from[o] >> 2) == removed[r];
      to_removed |= (cur(ov_from[o]) >> 2) == removed[r];
    }
    if (!from_removed && to_removed) return fx;
    // A live whisker left facing itself would be folded: only a wedge glue may do that.
    if (!from_removed && (cur(ov_from[o]) >> 2) == (ov_from[o] >> 2)) {
      fx.refusal = coincide() ? Refusal::face_exists : Refusal::merge_conflict;
      return fx;
    }
  }
  // Each merged node must end with one fan: walking around `from` through the rewired twins
  // must meet `into` (otherwise the front would be pinched there, two fans at one node).
  const auto removed_q = [&](uint32_t q) {
    for (int r = 0; r < nremoved; ++r)
      if (removed[r] == q) return true;
    return false;
  };
  const auto live_dart_at = [&](NodeId v) {
    const uint32_t d0 = nodes_[v].dart;
    if (d0 == kNoDart) return kNoDart;
    uint32_t dd = d0, g = 0;
    do {
      if (!removed_q(dd >> 2)) return dd;
      dd = rotate(dd);
    } while (dd != d0 && ++g < kFanBound);
    return kNoDart;
  };
  const auto live_count = [&](NodeId v) {
    const uint32_t d0 = nodes_[v].dart;
    if (d0 == kNoDart) return 0u;
    uint32_t dd = d0, g = 0, n = 0;
    do {
      n += !removed_q(dd >> 2);
      dd = rotate(dd);
    } while (dd != d0 && ++g < kFanBound);
    return n;
  };
  for (int m = 0; m < fp.nmerge; ++m) {
    const uint32_t a0 = live_dart_at(fp.from[m]);
    if (a0 == kNoDart) continue;
    const uint32_t expect = live_count(fp.from[m]) + live_count(fp.into[m]);
    uint32_t dd = a0, g = 0;
    do {
      if (removed_q(dd >> 2)) return fx;  // the walk must stay on live quads
      dd = cur((dd & ~3u) | ((dd + 3) & 3));
    } while (dd != a0 && ++g < kFanBound);
    if (g + 1 != expect) {
      fx.refusal = coincide() ? Refusal::face_exists : Refusal::merge_conflict;
      return fx;
    }
  }
  if (coincide()) {
    fx.refusal = Refusal::face_exists;
    return fx;
  }
  fx.refusal = Refusal::ok;
  for (int k = 0; k < fp.npairs; ++k) {
    const uint32_t a = fp.pd[k], b = fp.qd[k];
    const FrontEdgeId ra = dart_edge(a);
    const FrontEdgeId rb = dart_edge(b);
    if (!ra.valid() || !rb.valid()) {
      fx.refusal = Refusal::shape;
      return fx;
    }
    const FrontEdge &ea = edges_[ra], &eb = edges_[rb];
    const int hexes = int(ea.hexes) + (rb != ra ? int(eb.hexes) : 0);
    const bool surface = (ea.flags | (rb != ra ? eb.flags : 0)) & kEdgeSurface;
    const int target = (ea.flags & kEdgeSurface) ? ea.target : eb.target;
    if (internal[k]) {
      if (!fp.glue_pair[k]) {
        fx.refusal = Refusal::shape;
        return fx;
      }
      if (hexes < (surface ? 1 : min_interior_degree_)) {
        fx.refusal = Refusal::low_degree;
        return fx;
      }
      ++fx.finished;
      if (!surface && (hexes == 3 || hexes == 5))
        ++fx.irregular;
      else
        fx.degree_error = static_cast<int16_t>(fx.degree_error + std::abs(hexes - target));
    } else if (rb != ra && hexes > target) {
      const int over = hexes - target - (surface ? 0 : interior_slack_);
      if (over > 0) fx.overshoot = static_cast<int16_t>(fx.overshoot + over);
      else ++fx.irregular;
    }
  }
  return fx;
}

int Front::folded_by_glue(uint32_t dart, uint32_t* wedge_darts, int cap) const {
  FoldPlan fp;
  const OpEffect fx = plan_fold(dart, nullptr, 0, fp);
  if (fx.refusal != Refusal::merge_conflict && fx.refusal != Refusal::shared_hex) return 0;
  // A whisker other than the two joined ones holding a merged pair at opposite corners would
  // be folded onto itself by the merge: the paper's adjacent sheetchords of a self-intersecting
  // chord.
  int n = 0;
  for (int a = 0; a < fp.nmerge; ++a) {
    const NodeId x = fp.from[a], y = fp.into[a];
    const uint32_t d0 = nodes_[x].dart;
    if (d0 == kNoDart) continue;
    uint32_t dd = d0, g = 0;
    do {
      const uint32_t q = dd >> 2;
      if (q != fp.glue_p && q != fp.glue_q && quads_[FrontQuadId(q)].n[((dd & 3) + 2) & 3] == y) {
        if (n == cap) return -1;
        wedge_darts[n++] = dd;
      }
      dd = rotate(dd);
    } while (dd != d0 && ++g < kFanBound);
  }
  return n;
}

bool Front::is_wedge_hex(uint32_t h) const {
  for (const WedgeRecord& w : wedges_)
    if (w.hex.idx() == h) return true;
  return false;
}

OpEffect Front::plan_op_fold(Op op, FoldPlan& fp) const {
  if (op.kind == OpKind::glue) return plan_fold(op.dart, nullptr, 0, fp);
  if (op.kind == OpKind::collapse) return plan_fold(kNoDart, &op.dart, 1, fp);
  uint32_t wd[2];
  const int n = folded_by_glue(op.dart, wd, 2);
  if (n <= 0) {
    OpEffect fx;
    fx.refusal = n < 0 ? Refusal::merge_conflict : Refusal::shape;
    return fx;
  }
  return plan_fold(op.dart, wd, n, fp);
}

OpEffect Front::check(Op op) const {
  if (op.kind == OpKind::layer) {
    // Valid when every front node has valence three or more (a vertical edge per node).
    OpEffect fx;
    fx.front_change = 0;
    for (uint32_t q = 0; q < quads_.size(); ++q) {
      if (!quads_[FrontQuadId(q)].alive) continue;
      for (int i = 0; i < 4; ++i) {
        if (valence(quads_[FrontQuadId(q)].n[i]) < 3) {
          fx.refusal = Refusal::shape;
          return fx;
        }
        // Every front edge leaves the front with one more hex: an interior one needs the
        // least interior degree then.
        const FrontEdgeId e = dart_edge(qd(q, i));
        if (!e.valid()) {
          fx.refusal = Refusal::shape;
          return fx;
        }
        const FrontEdge& er = edges_[e];
        if (int(er.hexes) + 1 < ((er.flags & kEdgeSurface) ? 1 : min_interior_degree_)) {
          fx.refusal = Refusal::low_degree;
          return fx;
        }
      }
    }
    return fx;
  }
  if (op.kind == OpKind::glue || op.kind == OpKind::collapse || op.kind == OpKind::wedge_glue) {
    FoldPlan fp;
    return plan_op_fold(op, fp);
  }
  HexPlan hp;
  return plan_hex(op, hp, kPlanCheck);
}

bool Front::check_exact_planned(Op op, bool no_irregular, OpEffect& fx) const {
  const auto exact = [&]() {
    return fx.refusal == Refusal::ok && fx.degree_error == 0 && fx.overshoot == 0 &&
           (!no_irregular || fx.irregular == 0);
  };
  switch (op.kind) {
    case OpKind::close5:
      // Every side of the quad leaves the front with the hex (held by it and a side face):
      // without irregular edges, effect_of_hex gives up on the first one not exactly one hex
      // short of its target. Most close5 plans end there (a box weave: 14 a hex, nearly none
      // exact), so test the four cached records before laying out the plan.
      if (no_irregular && quad_alive(op.dart >> 2)) {
        const FrontQuad& q = quads_[FrontQuadId(op.dart >> 2)];
        for (int j = 0; j < 4; ++j) {
          const FrontEdgeId e(q.edge[j]);
          if (e.valid() && int(edges_[e].target) - int(edges_[e].hexes) != 1) {
            fx = OpEffect{};
            fx.refusal = Refusal::shape;
            return false;
          }
        }
      }
      [[fallthrough]];
    case OpKind::cross: case OpKind::blind: case OpKind::strip: case OpKind::cap:
    case OpKind::ring: case OpKind::pillow: {
      HexPlan hp;
      fx = plan_hex(op, hp, no_irregular ? 2 : 1);
      return exact();
    }
    default:
      fx = check(op);
      return exact();
  }
}

// ---- commits ----------------------------------------------------------------------------------

Status Front::new_node(const Vec3& p, NodeId* out, Diag& d) {
  const uint32_t id = static_cast<uint32_t>(nodes_.size());
  if (id >= 0xfffffff0u) return d.fail(Status::limit_exceeded, "more than 2^32 nodes");
  if (!nodes_.push_back(FrontNode{kNoDart, kNone, id, kNone, 0}) || !xyz_.push_back(p))
    return d.fail(Status::out_of_memory, "out of memory adding node %u", id + 1);
  *out = NodeId(id);
  return Status::ok;
}

Status Front::new_quad(uint32_t* out, Diag& d) {
  if (!free_quads_.empty()) {
    *out = free_quads_.back();
    free_quads_.pop_back();
  } else {
    *out = static_cast<uint32_t>(quads_.size());
    if (!quads_.push_back(FrontQuad{}))
      return d.fail(Status::out_of_memory, "out of memory growing the front to %zu quads",
                    quads_.size() + 1);
  }
  quads_[FrontQuadId(*out)].alive = 1;
  ++live_quads_;
  return Status::ok;
}

Status Front::free_quad(uint32_t q, Diag& d) {
  quads_[FrontQuadId(q)].alive = 0;
  --live_quads_;
  // The slot is reused last-in first-out. A failed push is reported: absorbed, it let a weave
  // under a byte limit go on with less memory than the same weave takes without the limit.
  if (!free_quads_.push_back(q)) return d.fail(Status::out_of_memory, "out of memory");
  return Status::ok;
}

Status Front::add_edge_hex(NodeId u, NodeId v, Diag& d) {
  FrontEdgeId e = edge(u, v);
  if (!e.valid()) {
    FrontEdge r;
    r.n[0] = u;
    r.n[1] = v;
    r.next[0] = nodes_[u].edges;
    r.next[1] = nodes_[v].edges;
    r.hexes = 0;
    r.target = 4;
    r.flags = 0;
    uint32_t id;
    if (!free_edges_.empty()) {
      id = free_edges_.back();
      free_edges_.pop_back();
      edges_[FrontEdgeId(id)] = r;
    } else {
      id = static_cast<uint32_t>(edges_.size());
      if (!edges_.push_back(r))
        return d.fail(Status::out_of_memory, "out of memory adding edge %u-%u", u.idx() + 1,
                      v.idx() + 1);
    }
    nodes_[u].edges = id;
    nodes_[v].edges = id;
    e = FrontEdgeId(id);
  }
  if (edges_[e].hexes < 0xffff) edges_[e].hexes++;
  return Status::ok;
}

void Front::unlink_edge(NodeId v, uint32_t e) {
  uint32_t* link = &nodes_[v].edges;
  for (uint32_t guard = 0; *link != kNone && guard < (1u << 20); ++guard) {
    FrontEdge& r = edges_[FrontEdgeId(*link)];
    const int s = r.n[0] == v ? 0 : 1;
    if (*link == e) {
      *link = r.next[s];
      return;
    }
    link = &r.next[s];
  }
}

// Re-anchors a node on a live dart after its quads changed, or takes it off the front. When a
// node leaves the front for good, the edge records it shares with nodes already off the front
// are no longer needed by any check and are recycled.
void Front::fix_node_dart(NodeId v) {
  FrontNode& fn = nodes_[v];
  if (node_has_corner(v, fn.dart)) return;
  fn.dart = kNoDart;
  release_node_hexes(v);
}

Status Front::add_node_hex(NodeId v, uint32_t h, uint32_t c, Diag& d) {
  const uint32_t hi = h - first_hex_;
  if (hi >= (1u << 29))
    return d.fail(Status::limit_exceeded, "more than 2^29 hexes in one front");
  const uint32_t r = 8 * hi + c;
  if (r >= hex_ref_next_.size() && !hex_ref_next_.resize(size_t(8) * (hi + 1), kNone))
    return d.fail(Status::out_of_memory, "out of memory listing the hexes at node %u", v.idx() + 1);
  if (nodes_[v].hexes == kNone) nodes_[v].hexes_tail = r;
  hex_ref_next_[r] = nodes_[v].hexes;
  nodes_[v].hexes = r;
  return Status::ok;
}

void Front::release_node_hexes(NodeId v) {
  // The entries stay where they are (one per hex corner, never reused): no walk.
  FrontNode& fn = nodes_[v];
  fn.hexes = kNone;
}

bool Front::share_hex(NodeId u, NodeId v, uint32_t except) const {
  for (uint32_t r = nodes_[u].hexes, g = 0; r != kNone && g < (1u << 20); ++g) {
    if (ref_hex(r) == except) {
      r = hex_ref_next_[r];
      continue;
    }
    const uint32_t hi = r / 8;
    if (hi < hexes_made())
      for (int c = 0; c < 8; ++c)
        if (find(corners(hi).n[c]) == v) return true;
    r = hex_ref_next_[r];
  }
  return false;
}

bool Front::faces_coincide(const NodeId* from, const NodeId* into, int n, uint32_t glued_a,
                           uint32_t glued_b) const {
  const auto map = [&](NodeId x) {
    x = find(x);
    for (int a = 0; a < n; ++a)
      if (x == from[a]) return into[a];
    return x;
  };
  const auto sorted_face = [&](uint32_t h, uint32_t f, NodeId* out, bool mapped) {
    const uint32_t hi = h - first_hex_;
    for (int k = 0; k < 4; ++k) {
      const NodeId c = corners(hi).n[hex::kFaceCorners[f][k]];
      out[k] = mapped ? map(c) : find(c);
    }
    for (int a = 1; a < 4; ++a)
      for (int b = a; b > 0 && out[b] < out[b - 1]; --b) {
        const NodeId t = out[b];
        out[b] = out[b - 1];
        out[b - 1] = t;
      }
    return out[0] != out[1] && out[1] != out[2] && out[2] != out[3];  // not folded
  };
  // The sides at each merged pair, sorted node sets after the merge (mapped) and before it,
  // gathered once per node; then compared pairwise.
  struct Side {
    NodeId m[4], u[4];
    uint32_t id;  // hex * 6 + face
  };
  Vec<Side> sa(*alloc_), sb(*alloc_);
  for (int a = 0; a < n; ++a) {
    sa.clear();
    sb.clear();
    for (int pass = 0; pass < 2; ++pass) {
      const NodeId v = pass ? into[a] : from[a];
      Vec<Side>& dst = pass ? sb : sa;
      for (uint32_t r = nodes_[v].hexes, g = 0; r != kNone && g < 4096; ++g) {
        const uint32_t h = ref_hex(r);
        r = hex_ref_next_[r];
        if (h - first_hex_ >= hexes_made()) continue;
        for (uint32_t f = 0; f < 6; ++f) {
          Side sd;
          if (!sorted_face(h, f, sd.m, true)) continue;
          {
            // Only sides holding into[a] after the merge can coincide with one that does.
            bool has = false;
            for (int k = 0; k < 4; ++k) has |= sd.m[k] == into[a];
            if (!has) continue;
          }
          (void)sorted_face(h, f, sd.u, false);
          sd.id = h * 6 + f;
          if (!dst.push_back(sd)) return true;  // out of memory: refuse the merge
        }
      }
    }
    for (const Side& x : sa)
      for (const Side& y : sb) {
        if (x.id == y.id) continue;
        if (x.m[0] != y.m[0] || x.m[1] != y.m[1] || x.m[2] != y.m[2] || x.m[3] != y.m[3]) continue;
        // Two sides of one interior face coincide already: that is not a new coincidence.
        if (x.u[0] == y.u[0] && x.u[1] == y.u[1] && x.u[2] == y.u[2] && x.u[3] == y.u[3]) continue;
        if ((x.id == glued_a && y.id == glued_b) || (x.id == glued_b && y.id == glued_a)) continue;
        if (getenv("STC_WEAVE_DEBUG_FACES"))
          fprintf(stderr, "faces coincide: hex %u face %u and hex %u face %u\n", x.id / 6, x.id % 6,
                  y.id / 6, y.id % 6);
        return true;
      }
  }
  return false;
}

bool Front::interior_face_exists(const NodeId* c4) const {
  NodeId want[4] = {c4[0], c4[1], c4[2], c4[3]};
  for (int a = 1; a < 4; ++a)
    for (int b = a; b > 0 && want[b] < want[b - 1]; --b) {
      const NodeId t = want[b];
      want[b] = want[b - 1];
      want[b - 1] = t;
    }
  for (uint32_t r = nodes_[c4[0]].hexes, g = 0; r != kNone && g < (1u << 20); ++g) {
    const uint32_t h = ref_hex(r), hi = h - first_hex_;
    r = hex_ref_next_[r];
    if (hi >= hexes_made()) continue;
    for (uint32_t f = 0; f < 6; ++f) {
      NodeId got[4];
      for (int k = 0; k < 4; ++k) got[k] = find(corners(hi).n[hex::kFaceCorners[f][k]]);
      for (int a = 1; a < 4; ++a)
        for (int b = a; b > 0 && got[b] < got[b - 1]; --b) {
          const NodeId t = got[b];
          got[b] = got[b - 1];
          got[b - 1] = t;
        }
      if (got[0] != want[0] || got[1] != want[1] || got[2] != want[2] || got[3] != want[3]) continue;
      // The same nodes on a whisker of the front are fine: the new face is glued to it next.
      bool on_front = false;
      const uint32_t d0 = nodes_[c4[0]].dart;
      uint32_t dd = d0, n = 0;
      if (d0 != kNoDart) do {
          const Link b = quads_[FrontQuadId(dd >> 2)].back;
          on_front |= b.is_half_face() && b.half_face() == half_face(HexId(h), f);
          dd = rotate(dd);
        } while (dd != d0 && ++n < kFanBound);
      if (!on_front) return true;
    }
  }
  return false;
}

Status Front::commit_hex(const HexPlan& plan, OpKind kind, Stc* out, Diag& d) {
  HexPlan hp = plan;
  const uint32_t h = next_hex_++;
  for (int c = 0; c < 8; ++c)
    if (hp.fresh[c]) STC_TRY(new_node(hp.pos[c], &hp.c[c], d));
  // Darts around the covered disk, seen from outside it: they get new twins.
  struct Outer {
    NodeId from, to;
    uint32_t dart;
  };
  Outer outer[24];
  int no = 0;
  for (int f = 0; f < 6; ++f) {
    if (hp.cover[f] < 0) continue;
    const FrontQuad& q = quads_[FrontQuadId(uint32_t(hp.cover[f]))];
    for (int i = 0; i < 4; ++i) {
      const uint32_t t = q.twin[i];
      bool inside = false;
      for (int g = 0; g < 6; ++g)
        if (hp.cover[g] >= 0 && uint32_t(hp.cover[g]) == (t >> 2)) inside = true;
      if (!inside) outer[no++] = Outer{q.n[(i + 1) & 3], q.n[i], t};
    }
  }
  // The hex in the Stc, its covered sides linked to what their whiskers started from.
  if (out) {
    Hex8 hx;
    for (int c = 0; c < 8; ++c) hx.n[c] = hp.c[c];
    if (out->hex_nodes.size() != h)
      return d.fail(Status::weave_failed, "could not add hex %u to the STC (%zu hexes there)",
                    h + 1, out->hex_nodes.size());
    if (h == first_hex_ && reserve_hexes_) {  // see init
      const size_t n = size_t(h) + reserve_hexes_;
      (void)(reserve_hint(out->hex_nodes.raw(), n) && reserve_hint(out->hex_flags.raw(), n) &&
             reserve_hint(out->hex_block.raw(), n) && reserve_hint(out->link.raw(), 6 * n));
    }
    if (!out->hex_nodes.push_back(hx) || !out->hex_flags.push_back(kHexAlive) ||
        !out->hex_block.push_back(block_) || !out->link.resize(size_t(h + 1) * 6, Link::open()))
      return d.fail(Status::out_of_memory, "out of memory adding hex %u to the STC", h + 1);
    for (int f = 0; f < 6; ++f) {
      if (hp.cover[f] < 0) continue;
      const HalfFaceId hf = half_face(HexId(h), uint32_t(f));
      const Link b = quads_[FrontQuadId(uint32_t(hp.cover[f]))].back;
      out->link[hf] = b;
      if (b.is_quad()) out->quad_link[b.quad()] = hf;
      else out->link[b.half_face()] = Link::to(hf);
    }
  }
  for (int f = 0; f < 6; ++f)
    if (hp.cover[f] >= 0) STC_TRY(free_quad(uint32_t(hp.cover[f]), d));
  // New whiskers on the uncovered sides, oriented away from the void (reversed hex order).
  uint32_t made[6];
  int nm = 0;
  for (int f = 0; f < 6; ++f) {
    if (hp.cover[f] >= 0) continue;
    uint32_t q;
    STC_TRY(new_quad(&q, d));
    FrontQuad& fq = quads_[FrontQuadId(q)];
    const uint8_t* fc = hex::kFaceCorners[f];
    fq.n[0] = hp.c[fc[0]];
    fq.n[1] = hp.c[fc[3]];
    fq.n[2] = hp.c[fc[2]];
    fq.n[3] = hp.c[fc[1]];
    fq.back = Link::to(half_face(HexId(h), uint32_t(f)));
    for (int k = 0; k < 4; ++k) fq.twin[k] = kNoDart;
    made[nm++] = q;
  }
  for (int a = 0; a < nm; ++a) {
    FrontQuad& fq = quads_[FrontQuadId(made[a])];
    for (int k = 0; k < 4; ++k) {
      if (fq.twin[k] != kNoDart) continue;
      const NodeId u = fq.n[k], v = fq.n[(k + 1) & 3];
      uint32_t t = kNoDart;
      for (int o = 0; o < no && t == kNoDart; ++o)
        if (outer[o].from == v && outer[o].to == u) t = outer[o].dart;
      for (int b = 0; b < nm && t == kNoDart; ++b) {
        if (b == a) continue;
        const FrontQuad& g = quads_[FrontQuadId(made[b])];
        for (int l = 0; l < 4; ++l)
          if (g.n[l] == v && g.n[(l + 1) & 3] == u) t = qd(made[b], l);
      }
      if (t == kNoDart)
        return d.fail(Status::weave_failed,
                      "internal: new whisker of hex %u has no neighbour across edge %u-%u", h + 1,
                      u.idx() + 1, v.idx() + 1);
      fq.twin[k] = t;
      quads_[FrontQuadId(t >> 2)].twin[t & 3] = qd(made[a], k);
    }
  }
  for (int e = 0; e < 12; ++e) STC_TRY(add_edge_hex(hp.c[ec(e, 0)], hp.c[ec(e, 1)], d));
  for (int a = 0; a < nm; ++a) set_dart_edges(made[a]);
  {
    Hex8 hx;
    for (int c = 0; c < 8; ++c) hx.n[c] = hp.c[c];
    STC_TRY(record_hex(hx, out, d));
    for (int c = 0; c < 8; ++c) STC_TRY(add_node_hex(hp.c[c], h, uint32_t(c), d));
  }
  // Anchor the corners on live darts: a new whisker, an outer quad, or off the front.
  for (int c = 0; c < 8; ++c) {
    const NodeId v = hp.c[c];
    FrontNode& fn = nodes_[v];
    if (node_has_corner(v, fn.dart)) continue;
    fn.dart = kNoDart;
    for (int a = 0; a < nm && fn.dart == kNoDart; ++a) fn.dart = dart_of(made[a], v);
    for (int o = 0; o < no && fn.dart == kNoDart; ++o) fn.dart = dart_of(outer[o].dart >> 2, v);
    fix_node_dart(v);
  }
  for (int c = 0; c < 8; ++c)
    if (!touched_.push_back(hp.c[c])) return d.fail(Status::out_of_memory, "out of memory");
  if (geometry_checks_ && hex_volume(h) <= 0) stats_.flat_hexes++;
  stats_.hexes++;
  stats_.by_kind[int(kind)]++;
  if (kind == OpKind::blind) stats_.blind_chords++;
  if (kind == OpKind::pillow) stats_.blind_chords += 2;
  return Status::ok;
}

Status Front::record_hex(const Hex8& hx, Stc* out, Diag& d) {
  if (!out) {
    if (!own_hexes_.push_back(hx)) return d.fail(Status::out_of_memory, "out of memory");
    return Status::ok;
  }
  const IdVec<HexId, Hex8>* hs = &out->hex_nodes;
  if (hs != ext_hexes_ || !own_hexes_.empty()) {
    // Another Stc than the last one (a copy of it: apply checked that it holds this front's
    // earlier hexes), or hexes made without one, which it must hold alike.
    for (uint32_t i = ext_count_; i < hexes_made(); ++i)
      if (std::memcmp(&own_hexes_[i - ext_count_], &(*hs)[HexId(first_hex_ + i)], sizeof(Hex8)))
        return d.fail(Status::weave_failed,
                      "internal: hex %u of the STC differs from the front's hex made without it",
                      first_hex_ + i + 1);
    ext_count_ = uint32_t(hexes_made());
    ext_hexes_ = hs;
    own_hexes_.clear();
  }
  ++ext_count_;
  return Status::ok;
}

Status Front::merge_node(NodeId from, NodeId into, Diag& d) {
  // Edge records: move each to `into`, or fold it into the record already there.
  uint32_t e = nodes_[from].edges;
  for (uint32_t guard = 0; e != kNone && guard < (1u << 20); ++guard) {
    FrontEdge& r = edges_[FrontEdgeId(e)];
    const int s = r.n[0] == from ? 0 : 1;
    const uint32_t next = r.next[s];
    const NodeId o = r.n[1 - s];
    if (o == into)
      return d.fail(Status::weave_failed, "internal: merging nodes %u and %u joined by an edge",
                    from.idx() + 1, into.idx() + 1);
    const FrontEdgeId f = edge(into, o);
    if (f.valid()) {
      FrontEdge& g = edges_[f];
      const uint32_t sum = uint32_t(g.hexes) + r.hexes;
      g.hexes = static_cast<uint16_t>(sum > 0xffff ? 0xffff : sum);
      if ((r.flags & kEdgeSurface) && !(g.flags & kEdgeSurface)) g.target = r.target;
      g.flags |= r.flags & kEdgeSurface;
      unlink_edge(o, e);
      r.flags = kEdgeDead;
      // A failure here is reported, not absorbed: the weave under a byte limit must not go on
      // on a path that only exists because the limit was hit (test_weave_reliability).
      if (!free_edges_.push_back(e))
        return d.fail(Status::out_of_memory, "out of memory merging node %u into %u",
                      from.idx() + 1, into.idx() + 1);
    } else {
      r.n[s] = into;
      r.next[s] = nodes_[into].edges;
      nodes_[into].edges = e;
    }
    e = next;
  }
  nodes_[from].edges = kNone;
  // Hex lists: from's hexes are now at into (from's list first).
  if (nodes_[from].hexes != kNone) {
    hex_ref_next_[nodes_[from].hexes_tail] = nodes_[into].hexes;
    if (nodes_[into].hexes == kNone) nodes_[into].hexes_tail = nodes_[from].hexes_tail;
    nodes_[into].hexes = nodes_[from].hexes;
    nodes_[from].hexes = kNone;
  }
  // Corners: the two fans were joined by the rewiring; rename every corner of the joint fan.
  const uint32_t d0 = nodes_[from].dart != kNoDart ? nodes_[from].dart : nodes_[into].dart;
  if (d0 != kNoDart) {
    uint32_t dd = d0, n = 0;
    do {
      FrontQuad& q = quads_[FrontQuadId(dd >> 2)];
      if (q.n[dd & 3] == from) q.n[dd & 3] = into;
      dd = rotate(dd);
    } while (dd != d0 && ++n < kFanBound);
    if (n >= kFanBound)
      return d.fail(Status::weave_failed, "internal: the fan of node %u does not close",
                    into.idx() + 1);
    nodes_[into].dart = d0;
    // The darts out of and into the merged node may now have folded records.
    dd = d0;
    n = 0;
    do {
      FrontQuad& q = quads_[FrontQuadId(dd >> 2)];
      const uint32_t i = dd & 3, p = (i + 3) & 3;
      q.edge[i] = edge(q.n[i], q.n[(i + 1) & 3]).idx();
      q.edge[p] = edge(q.n[p], q.n[i]).idx();
      dd = rotate(dd);
    } while (dd != d0 && ++n < kFanBound);
  }
  // A surface node keeps its input position; two interior nodes meet half way.
  if (!(nodes_[into].flags & kNodeSurface)) xyz_[into] = mul(add(xyz_[into], xyz_[from]), 0.5);
  nodes_[into].flags |= nodes_[from].flags;
  nodes_[from].dart = kNoDart;
  nodes_[from].parent = into.idx();
  return Status::ok;
}

Status Front::commit_fold(const FoldPlan& fp, Stc* out, Diag& d) {
  uint32_t removed[4];
  int nremoved = 0;
  for (int k = 0; k < fp.nfold; ++k) removed[nremoved++] = fp.fold_dart[k] >> 2;
  if (fp.glue_p != kNoDart) {
    removed[nremoved++] = fp.glue_p;
    removed[nremoved++] = fp.glue_q;
  }
  const auto is_removed = [&](uint32_t q) {
    for (int r = 0; r < nremoved; ++r)
      if (removed[r] == q) return true;
    return false;
  };
  // Nodes of the removed quads, each re-anchored on a dart outside them.
  NodeId ns[16];
  uint32_t anchor[16];
  int nn = 0;
  for (int r = 0; r < nremoved; ++r)
    for (int i = 0; i < 4; ++i) {
      const NodeId v = quads_[FrontQuadId(removed[r])].n[i];
      bool dup = false;
      for (int k = 0; k < nn; ++k) dup |= ns[k] == v;
      if (dup) continue;
      uint32_t dd = qd(removed[r], i), a = kNoDart;
      for (uint32_t g = 0; g < kFanBound; ++g) {
        dd = rotate(dd);
        if (dd == qd(removed[r], i)) break;
        if (!is_removed(dd >> 2)) {
          a = dd;
          break;
        }
      }
      ns[nn] = v;
      anchor[nn++] = a;
    }
  // Wedge records (corners as they are now; resolved to representatives below).
  WedgeRecord wr[2];
  for (int k = 0; k < fp.nfold; ++k) {
    const uint32_t fd = fp.fold_dart[k], i = fd & 3;
    const FrontQuad& fr = quads_[FrontQuadId(fd >> 2)];
    const HalfFaceId z = fr.back.half_face();
    WedgeRecord& w = wr[k];
    w.hex = hex_of(z);
    w.z_face = uint8_t(local_face(z));
    w.base_face = uint8_t(local_face(z) ^ 1);
    int ks = 0;
    for (uint32_t f = 0; f < 6; ++f)
      if (axis_of(f) != axis_of(local_face(z))) w.side_faces[ks++] = uint8_t(f);
    w.blade_apex = fr.n[i];
    w.blade_ends[0] = fr.n[(i + 1) & 3];
    w.blade_ends[1] = fr.n[(i + 3) & 3];
  }

  int internal = 0;
  for (int k = 0; k < fp.npairs; ++k) {
    const uint32_t tp = twin(fp.pd[k]);
    if (tp == fp.qd[k]) {
      internal += fp.glue_pair[k];
      continue;
    }
    const uint32_t tq = twin(fp.qd[k]);
    quads_[FrontQuadId(tp >> 2)].twin[tp & 3] = tq;
    quads_[FrontQuadId(tq >> 2)].twin[tq & 3] = tp;
  }
  if (out) {
    for (int k = 0; k < fp.nfold; ++k) out->hex_flags[wr[k].hex] |= kHexWedge;
    if (fp.glue_p != kNoDart) {
      const Link bp = quads_[FrontQuadId(fp.glue_p)].back, bq = quads_[FrontQuadId(fp.glue_q)].back;
      if (bp.is_quad()) {
        out->link[bq.half_face()] = bp;
        out->quad_link[bp.quad()] = bq.half_face();
      } else if (bq.is_quad()) {
        out->link[bp.half_face()] = bq;
        out->quad_link[bq.quad()] = bp.half_face();
      } else {
        out->link[bp.half_face()] = bq;
        out->link[bq.half_face()] = bp;
      }
    }
  }
  for (int r = 0; r < nremoved; ++r) STC_TRY(free_quad(removed[r], d));
  for (int k = 0; k < nn; ++k) nodes_[ns[k]].dart = anchor[k];
  for (int a = 0; a < fp.nmerge; ++a) STC_TRY(merge_node(fp.from[a], fp.into[a], d));
  for (int k = 0; k < fp.nfold; ++k) {
    wr[k].blade_apex = find(wr[k].blade_apex);
    wr[k].blade_ends[0] = find(wr[k].blade_ends[0]);
    wr[k].blade_ends[1] = find(wr[k].blade_ends[1]);
    if (!wedges_.push_back(wr[k])) return d.fail(Status::out_of_memory, "out of memory");
  }
  for (int k = 0; k < nn; ++k) {
    const NodeId v = find(ns[k]);
    fix_node_dart(v);
    if (!touched_.push_back(v)) return d.fail(Status::out_of_memory, "out of memory");
  }
  stats_.wedges += uint32_t(fp.nfold);
  if (fp.glue_p == kNoDart) {
    stats_.by_kind[int(OpKind::collapse)]++;
  } else {
    stats_.by_kind[int(fp.nfold ? OpKind::wedge_glue : OpKind::glue)]++;
    if (internal >= 2) stats_.seams++;
    else stats_.merges++;
  }
  return Status::ok;
}

Status Front::apply(Op op, Stc* out, Diag& d) {
  stats_.steps++;
  if (op.kind == OpKind::layer) return layer(out, d);
  if (op.kind == OpKind::glue || op.kind == OpKind::collapse || op.kind == OpKind::wedge_glue) {
    FoldPlan fp;
    const OpEffect fx = plan_op_fold(op, fp);
    if (fx.refusal != Refusal::ok)
      return d.fail(Status::weave_failed, "internal: %s at dart %u refused (%s)", op_name(op.kind),
                    op.dart, refusal_name(fx.refusal));
    return commit_fold(fp, out, d);
  }
  HexPlan hp;
  const OpEffect fx = plan_hex(op, hp, kPlanCommit);
  if (fx.refusal != Refusal::ok)
    return d.fail(Status::weave_failed, "internal: %s at dart %u refused (%s)", op_name(op.kind),
                  op.dart, refusal_name(fx.refusal));
  return commit_hex(hp, op.kind, out, d);
}

// ---- positions ---------------------------------------------------------------------------------

double Front::hex_volume(uint32_t h) const {
  const Hex8& hx = corners(h - first_hex_);
  Vec3 p[8];
  for (int k = 0; k < 8; ++k) p[k] = xyz_[find(hx.n[k])];
  return signed_volume(p);
}

Status Front::move_node(NodeId v, const Vec3& p, Diag& d) {
  if (v.idx() >= nodes_.size() || (nodes_[v].flags & kNodeSurface) || find(v) != v)
    return d.fail(Status::weave_failed, "internal: node %u may not move (a surface or merged node)",
                  v.idx() + 1);
  xyz_[v] = p;
  if (!touched_.push_back(v)) return d.fail(Status::out_of_memory, "out of memory");
  const uint32_t d0 = nodes_[v].dart;
  if (d0 == kNoDart) return Status::ok;
  // The corners of its quads: a join anchored at a quad's far corner measures v's distance.
  uint32_t dd = d0, n = 0;
  do {
    const FrontQuad& q = quads_[FrontQuadId(dd >> 2)];
    if (!touched_.push_back(q.n[(dd + 2) & 3])) return d.fail(Status::out_of_memory, "out of memory");
    dd = rotate(dd);
  } while (dd != d0 && ++n < kFanBound);
  return Status::ok;
}

Status Front::relax(int passes, Diag& d) {
  relax_nodes_.clear();
  for (uint32_t q = 0; q < quads_.size(); ++q) {
    const FrontQuad& f = quads_[FrontQuadId(q)];
    if (!f.alive) continue;
    for (uint32_t i = 0; i < 4; ++i) {
      const NodeId v = f.n[i];
      if (nodes_[v].dart != qd(q, i) || (nodes_[v].flags & kNodeSurface)) continue;
      if (!relax_nodes_.push_back(v)) return d.fail(Status::out_of_memory, "out of memory");
    }
  }
  // Hexes at v without positive volume, with v at its current position.
  const auto flat_at = [&](NodeId v) {
    int n = 0;
    for (uint32_t r = nodes_[v].hexes, g = 0; r != kNone && g < (1u << 16); ++g, r = hex_ref_next_[r])
      n += hex_volume(ref_hex(r)) <= 0;
    return n;
  };
  constexpr int kMaxNear = 32;
  for (int pass = 0; pass < passes; ++pass) {
    for (NodeId v : relax_nodes_) {
      if (nodes_[v].dart == kNoDart || find(v) != v) continue;
      const Vec3 p = xyz_[v];
      // Front neighbours: their mean, the mean front edge length.
      NodeId nb[kMaxNear];
      int nn = 0;
      Vec3 lap{0, 0, 0};
      double ell = 0;
      const uint32_t d0 = nodes_[v].dart;
      uint32_t dd = d0, guard = 0;
      do {
        const NodeId w = find(dart_node(twin(dd)));
        if (nn < kMaxNear) nb[nn++] = w;
        lap = add(lap, xyz_[w]);
        ell += len(sub(xyz_[w], p));
        dd = rotate(dd);
      } while (dd != d0 && ++guard < kFanBound);
      if (nn == 0) continue;
      lap = mul(lap, 1.0 / nn);
      ell /= nn;
      // The nodes behind v: its hex edge neighbours that are not front neighbours.
      Vec3 target{0, 0, 0};
      int nb_behind = 0;
      NodeId behind[kMaxNear];
      for (uint32_t r = nodes_[v].hexes, g = 0; r != kNone && g < (1u << 16); ++g, r = hex_ref_next_[r]) {
        const Hex8& hx = corners(r / 8);
        for (int k = 0; k < 3; ++k) {
          const NodeId u = find(hx.n[hex::kCornerNeighbours[r % 8][k]]);
          bool seen = u == v;
          for (int a = 0; a < nn && !seen; ++a) seen = nb[a] == u;
          for (int a = 0; a < nb_behind && !seen; ++a) seen = behind[a] == u;
          if (seen || nb_behind == kMaxNear) continue;
          behind[nb_behind++] = u;
          const Vec3 dir = sub(lap, xyz_[u]);
          const double l = len(dir);
          target = add(target, l > 0 ? add(xyz_[u], mul(dir, ell / l)) : lap);
        }
      }
      target = nb_behind ? mul(target, 1.0 / nb_behind) : lap;
      const Vec3 np = add(p, mul(sub(target, p), 0.5));
      if (np.x == p.x && np.y == p.y && np.z == p.z) continue;
      const int before = flat_at(v);
      xyz_[v] = np;
      const int after = flat_at(v);
      xyz_[v] = p;
      if (after > before) continue;
      STC_TRY(move_node(v, np, d));
      stats_.relaxed++;
    }
  }
  return Status::ok;
}

Status Front::layer(Stc* out, Diag& d) {
  // Live quads in slot order, and a copy of every front node.
  Vec<uint32_t> qs(*alloc_);
  Vec<uint32_t> copy(*alloc_);
  Vec<uint32_t> hex_of_quad(*alloc_);
  if (!copy.assign(nodes_.size(), kNone) || !hex_of_quad.assign(quads_.size(), kNone))
    return d.fail(Status::out_of_memory, "out of memory pillowing the front");
  for (uint32_t q = 0; q < quads_.size(); ++q)
    if (quads_[FrontQuadId(q)].alive && !qs.push_back(q))
      return d.fail(Status::out_of_memory, "out of memory pillowing the front");
  for (uint32_t q : qs)
    for (int i = 0; i < 4; ++i) {
      const NodeId v = quads_[FrontQuadId(q)].n[i];
      if (copy[v.idx()] != kNone) continue;
      if (valence(v) < 3)
        return d.fail(Status::weave_failed,
                      "cannot pillow the front: node %u has valence %u (seam it first)",
                      v.idx() + 1, valence(v));
      // The copy sits a quarter of the mean incident edge length inside, along the average
      // normal of the quads around v.
      Vec3 nrm{0, 0, 0};
      double l = 0;
      uint32_t dd = nodes_[v].dart, n = 0;
      do {
        const FrontQuad& fq = quads_[FrontQuadId(dd >> 2)];
        Vec3 p[4];
        for (int k = 0; k < 4; ++k) p[k] = xyz_[fq.n[k]];
        nrm = add(nrm, quad_normal(p));
        l += len(sub(xyz_[dart_node(twin(dd))], xyz_[v]));
        dd = rotate(dd);
      } while (dd != nodes_[v].dart && ++n < kFanBound);
      const double ln = len(nrm);
      const Vec3 pos = sub(xyz_[v], mul(nrm, ln > 0 ? 0.25 * l / (n * ln) : 0));
      NodeId c;
      STC_TRY(new_node(pos, &c, d));
      copy[v.idx()] = c.idx();
    }
  // One hex per quad: the quad on z- (corners 0, 3, 2, 1 = quad corners 0, 1, 2, 3), its copy
  // on z+. Side faces: y- over quad edge 3, x+ over edge 2, y+ over edge 1, x- over edge 0.
  static const uint8_t kSideFace[4] = {0, 3, 1, 2};  // local face over quad edge i
  const uint32_t h0 = next_hex_;
  for (uint32_t k = 0; k < qs.size(); ++k) {
    const FrontQuad& fq = quads_[FrontQuadId(qs[k])];
    Hex8 hx;
    hx.n[0] = fq.n[0];
    hx.n[3] = fq.n[1];
    hx.n[2] = fq.n[2];
    hx.n[1] = fq.n[3];
    for (int c = 0; c < 4; ++c) hx.n[4 + c] = NodeId(copy[hx.n[c].idx()]);
    const uint32_t h = next_hex_++;
    hex_of_quad[qs[k]] = h;
    if (out) {
      if (out->hex_nodes.size() != h || !out->hex_nodes.push_back(hx) ||
          !out->hex_flags.push_back(kHexAlive) || !out->hex_block.push_back(block_) ||
          !out->link.resize(size_t(h + 1) * 6, Link::open()))
        return d.fail(Status::out_of_memory, "could not add layer hex %u to the STC", h + 1);
      const HalfFaceId hf = half_face(HexId(h), 4);
      out->link[hf] = fq.back;
      if (fq.back.is_quad()) out->quad_link[fq.back.quad()] = hf;
      else out->link[fq.back.half_face()] = Link::to(hf);
    }
    for (int e = 0; e < 12; ++e) STC_TRY(add_edge_hex(hx.n[ec(e, 0)], hx.n[ec(e, 1)], d));
    STC_TRY(record_hex(hx, out, d));
    for (int c = 0; c < 8; ++c) STC_TRY(add_node_hex(hx.n[c], h, uint32_t(c), d));
    stats_.hexes++;
  }
  stats_.by_kind[int(OpKind::layer)]++;
  if (out)
    for (uint32_t q : qs)
      for (int i = 0; i < 4; ++i) {
        const uint32_t t = quads_[FrontQuadId(q)].twin[i];
        if ((t >> 2) < q) continue;  // each pair of side faces once
        const HalfFaceId a = half_face(HexId(hex_of_quad[q]), kSideFace[i]);
        const HalfFaceId b = half_face(HexId(hex_of_quad[t >> 2]), kSideFace[t & 3]);
        out->link[a] = Link::to(b);
        out->link[b] = Link::to(a);
      }
  // The front moves onto the copies: same quads and twins, new corners and backs.
  for (uint32_t q : qs) {
    FrontQuad& fq = quads_[FrontQuadId(q)];
    for (int i = 0; i < 4; ++i) fq.n[i] = NodeId(copy[fq.n[i].idx()]);
    fq.back = Link::to(half_face(HexId(hex_of_quad[q]), 5));
    set_dart_edges(q);
  }
  for (uint32_t v = 0; v < copy.size(); ++v) {
    if (copy[v] == kNone) continue;
    nodes_[NodeId(copy[v])].dart = nodes_[NodeId(v)].dart;
    nodes_[NodeId(v)].dart = kNoDart;
    release_node_hexes(NodeId(v));
    if (!touched_.push_back(NodeId(copy[v]))) return d.fail(Status::out_of_memory, "out of memory");
  }
  (void)h0;
  return Status::ok;
}

void Front::debug_fold(Op op) const {
  FoldPlan fp;
  const OpEffect fx = plan_op_fold(op, fp);
  fprintf(stderr, "fold %s: refusal %s, glue %u/%u, folds %d:", op_name(op.kind),
          refusal_name(fx.refusal), fp.glue_p, fp.glue_q, fp.nfold);
  for (int k = 0; k < fp.nfold; ++k) fprintf(stderr, " q%u@%u", fp.fold_dart[k] >> 2, fp.fold_dart[k] & 3);
  fprintf(stderr, "\n pairs:");
  for (int k = 0; k < fp.npairs; ++k)
    fprintf(stderr, " (%u>%u %u>%u%s)", dart_node(fp.pd[k]).idx(),
            dart_node(qd(fp.pd[k] >> 2, (fp.pd[k] & 3) + 1)).idx(), dart_node(fp.qd[k]).idx(),
            dart_node(qd(fp.qd[k] >> 2, (fp.qd[k] & 3) + 1)).idx(), fp.glue_pair[k] ? "g" : "");
  fprintf(stderr, "\n merges:");
  for (int k = 0; k < fp.nmerge; ++k) fprintf(stderr, " %u->%u", fp.from[k].idx(), fp.into[k].idx());
  fprintf(stderr, "\n");
}

bool Front::has_face_on_three_sides(Vec<unsigned __int128>& key, bool* answer) const {
  *answer = false;
  const size_t nf = 6 * hexes_made();
  if (!key.resize(nf)) return false;
  for (size_t a = 0; a < nf; ++a) {
    uint32_t x[4];
    for (int k = 0; k < 4; ++k) x[k] = find(corners(uint32_t(a / 6)).n[hex::kFaceCorners[a % 6][k]]).idx();
    std::sort(x, x + 4);
    key[a] = (unsigned __int128)(uint64_t(x[0]) << 32 | x[1]) << 64 | (uint64_t(x[2]) << 32 | x[3]);
  }
  std::sort(key.begin(), key.end());
  for (size_t a = 0; a + 2 < nf; ++a)
    if (key[a] == key[a + 2]) {
      *answer = true;
      break;
    }
  return true;
}

// ---- canonical hash -----------------------------------------------------------------------

uint64_t Front::canonical_hash(CanonScratch& cs) const {
  const uint32_t nq = static_cast<uint32_t>(quads_.size());
  const uint32_t nn = static_cast<uint32_t>(nodes_.size());
  if (cs.qlabel.size() < nq && (!cs.qlabel.resize(nq, -1) || !cs.qrot.resize(nq, 0))) return 0;
  if (cs.nlabel.size() < nn && !cs.nlabel.resize(nn, -1)) return 0;
  // Starting darts: those of the smallest surface quad still on the front; else the darts out
  // of the smallest surface node on the front; else the darts out of the nodes with the
  // smallest (valence, degree) signature.
  cs.starts.clear();
  uint32_t best_q = kNone, best_qid = kNone;
  NodeId best_surface;
  uint64_t best_sig = ~0ull;
  for (uint32_t q = 0; q < nq; ++q) {
    const FrontQuad& f = quads_[FrontQuadId(q)];
    if (!f.alive) continue;
    if (f.back.is_quad() && f.back.quad().idx() < best_qid) {
      best_qid = f.back.quad().idx();
      best_q = q;
    }
    for (int i = 0; i < 4; ++i) {
      const NodeId v = f.n[i];
      if ((nodes_[v].flags & kNodeSurface) && (!best_surface.valid() || v < best_surface))
        best_surface = v;
    }
  }
  if (best_q != kNone) {
    for (uint32_t i = 0; i < 4; ++i) (void)cs.starts.push_back(qd(best_q, i));
  } else if (best_surface.valid()) {
    uint32_t dd = nodes_[best_surface].dart, g = 0;
    do {
      (void)cs.starts.push_back(dd);
      dd = rotate(dd);
    } while (dd != nodes_[best_surface].dart && ++g < kFanBound);
  } else {
    for (uint32_t q = 0; q < nq; ++q) {
      if (!quads_[FrontQuadId(q)].alive) continue;
      for (uint32_t i = 0; i < 4; ++i) {
        const NodeId v = quads_[FrontQuadId(q)].n[i];
        uint32_t deg = 0;
        for (uint32_t e = nodes_[v].edges; e != kNone && deg < 1000; ++deg) {
          const FrontEdge& r = edges_[FrontEdgeId(e)];
          e = r.next[r.n[0] == v ? 0 : 1];
        }
        const uint64_t sig = uint64_t(valence(v)) << 32 | deg;
        if (sig < best_sig) {
          best_sig = sig;
          cs.starts.clear();
        }
        if (sig == best_sig) (void)cs.starts.push_back(qd(q, i));
      }
    }
  }
  uint64_t best = ~0ull;
  for (uint32_t d0 : cs.starts) {
    uint64_t h = 1469598103934665603ull;
    const auto mix = [&](uint64_t x) {
      h ^= x;
      h *= 1099511628211ull;
      h ^= h >> 31;
    };
    cs.order.clear();
    cs.seen_nodes.clear();
    cs.seen_hexes.clear();
    cs.qlabel[d0 >> 2] = 0;
    cs.qrot[d0 >> 2] = uint8_t(d0 & 3);
    (void)cs.order.push_back(d0 >> 2);
    for (size_t k = 0; k < cs.order.size(); ++k) {
      const uint32_t q = cs.order[k], r = cs.qrot[q];
      const FrontQuad& f = quads_[FrontQuadId(q)];
      for (uint32_t m = 0; m < 4; ++m) {
        const uint32_t dd = qd(q, r + m), t = twin(dd), tq = t >> 2;
        if (cs.qlabel[tq] < 0) {
          cs.qlabel[tq] = int32_t(cs.order.size());
          cs.qrot[tq] = uint8_t(t & 3);
          (void)cs.order.push_back(tq);
        }
        mix(uint64_t(cs.qlabel[tq]) * 4 + ((t - cs.qrot[tq]) & 3));
        const NodeId v = f.n[(r + m) & 3];
        if (nodes_[v].flags & kNodeSurface) {
          mix((1ull << 40) | v.idx());
        } else {
          if (cs.nlabel[v.idx()] < 0) {
            cs.nlabel[v.idx()] = int32_t(cs.seen_nodes.size());
            (void)cs.seen_nodes.push_back(v.idx());
            uint32_t deg = 0;
            for (uint32_t e = nodes_[v].edges; e != kNone && deg < 1000; ++deg) {
              const FrontEdge& rr = edges_[FrontEdgeId(e)];
              e = rr.next[rr.n[0] == v ? 0 : 1];
            }
            mix((2ull << 40) | deg);
          }
          mix((3ull << 40) | uint32_t(cs.nlabel[v.idx()]));
        }
        const FrontEdgeId e = edge(v, f.n[(r + m + 1) & 3]);
        if (e.valid()) {
          const FrontEdge& er = edges_[e];
          mix((4ull << 40) | uint64_t(er.hexes) << 8 | uint64_t(er.target) << 1 | (er.flags & 1));
        }
      }
      if (f.back.is_quad()) {
        mix((5ull << 40) | f.back.quad().idx());
      } else {
        const uint32_t hx = hex_of(f.back.half_face()).idx();
        uint32_t label = kNone;
        for (uint32_t l = 0; l < cs.seen_hexes.size(); ++l)
          if (cs.seen_hexes[l] == hx) label = l;
        if (label == kNone) {
          label = static_cast<uint32_t>(cs.seen_hexes.size());
          (void)cs.seen_hexes.push_back(hx);
        }
        mix((6ull << 40) | label | (is_wedge_hex(hx) ? 1ull << 39 : 0));
      }
    }
    for (uint32_t q : cs.order) cs.qlabel[q] = -1;
    for (uint32_t v : cs.seen_nodes) cs.nlabel[v] = -1;
    if (h < best) best = h;
  }
  return best;
}

// ---- self-check -------------------------------------------------------------------------------

Status Front::validate(Diag& d) const {
  size_t live = 0;
  for (uint32_t q = 0; q < quads_.size(); ++q) {
    const FrontQuad& f = quads_[FrontQuadId(q)];
    if (!f.alive) continue;
    ++live;
    for (int i = 0; i < 4; ++i) {
      const NodeId u = f.n[i], v = f.n[(i + 1) & 3];
      if (nodes_[u].parent != u.idx())
        return d.fail(Status::weave_failed, "front quad %u corner %d is merged node %u", q, i,
                      u.idx() + 1);
      for (int j = 0; j < i; ++j)
        if (f.n[j] == u)
          return d.fail(Status::weave_failed, "front quad %u repeats node %u", q, u.idx() + 1);
      const uint32_t t = f.twin[i];
      if (t == kNoDart || !quad_alive(t >> 2) || twin(t) != qd(q, i))
        return d.fail(Status::weave_failed, "front quad %u edge %d: twin broken", q, i);
      if (dart_node(t) != v || dart_node(qd(t >> 2, (t & 3) + 1)) != u)
        return d.fail(Status::weave_failed,
                      "front quad %u edge %d (%u-%u): twin runs %u-%u, not the reverse", q, i,
                      u.idx() + 1, v.idx() + 1, dart_node(t).idx() + 1,
                      dart_node(qd(t >> 2, (t & 3) + 1)).idx() + 1);
      if (!edge(u, v).valid())
        return d.fail(Status::weave_failed, "front edge %u-%u has no record", u.idx() + 1,
                      v.idx() + 1);
      if (f.edge[i] != edge(u, v).idx())
        return d.fail(Status::weave_failed,
                      "front quad %u edge %d (%u-%u): cached record %u, the edge lists say %u", q,
                      i, u.idx() + 1, v.idx() + 1, f.edge[i], edge(u, v).idx());
      if (!node_has_corner(u, nodes_[u].dart))
        return d.fail(Status::weave_failed, "node %u on the front has no live dart", u.idx() + 1);
      if (nodes_[u].hexes != kNone) {
        uint32_t r = nodes_[u].hexes, g = 0;
        while (hex_ref_next_[r] != kNone && ++g < (1u << 20)) r = hex_ref_next_[r];
        if (r != nodes_[u].hexes_tail)
          return d.fail(Status::weave_failed, "node %u: its hex list ends at %u, not at its tail %u",
                        u.idx() + 1, r, nodes_[u].hexes_tail);
      }
    }
    // Each front edge in exactly two front quads: the fan of every corner is one cycle
    // containing this corner.
    for (int i = 0; i < 4; ++i) {
      const NodeId u = f.n[i];
      uint32_t dd = nodes_[u].dart, n = 0;
      bool found = false;
      do {
        found |= dd == qd(q, i);
        dd = rotate(dd);
      } while (dd != nodes_[u].dart && ++n < kFanBound);
      if (!found)
        return d.fail(Status::weave_failed, "node %u: quad %u is not in its fan (two fans)",
                      u.idx() + 1, q);
    }
  }
  if (live != live_quads_)
    return d.fail(Status::weave_failed, "front count %zu but %zu live quads", live_quads_, live);
  return Status::ok;
}

}  // namespace stc
