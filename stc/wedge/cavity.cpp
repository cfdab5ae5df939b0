// Re-weaving a cavity around stuck wedges (cavity.h): the cavity grown until its boundary is a
// quad sphere the weave takes, the weave of that sphere with surface-preserving resolution, and
// the splice of the new hexes in place of the cavity's.
#include "stc/wedge/cavity.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "stc/check/check.h"
#include "stc/core/clock.h"
#include "stc/core/union_find.h"
#include "stc/dual/node_hexes.h"
#include "stc/geom/mesh_check.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

// One quad of the cavity's boundary: its nodes (global ids, counterclockwise seen from outside
// the cavity) and what lies across it: an outside hex's side, or an input surface quad.
struct BQuad {
  Quad4 q;
  Link across;
};

struct Key4 {
  uint32_t n[4];
  bool operator<(const Key4& o) const { return memcmp(n, o.n, sizeof n) < 0; }
  bool operator==(const Key4& o) const { return memcmp(n, o.n, sizeof n) == 0; }
};

Key4 key4(const Quad4& q) {
  Key4 k;
  for (int i = 0; i < 4; ++i) k.n[i] = q.n[i].idx();
  std::sort(k.n, k.n + 4);
  return k;
}

struct KeyIdx {
  Key4 k;
  uint32_t i;
  bool operator<(const KeyIdx& o) const { return k < o.k || (k == o.k && i < o.i); }
};

struct Edge3 {
  uint32_t a, b, q;
  bool operator<(const Edge3& o) const {
    return a != o.a ? a < o.a : b != o.b ? b < o.b : q < o.q;
  }
};

struct Pair {
  uint32_t p, q;
  bool operator<(const Pair& o) const { return p != o.p ? p < o.p : q < o.q; }
  bool operator==(const Pair& o) const { return p == o.p && q == o.q; }
};

// What the boundary check found: the nodes where it is not a surface the weave takes.
struct BoundaryCheck {
  uint32_t quads = 0, nodes = 0, edges = 0, components = 0, doublets = 0;
  int64_t euler = 0;
  bool clean = false;
  char why[120] = {};
};

class Cavity {
 public:
  Cavity(Stc& s) : s_(s), in_(s.alloc()), list_(s.alloc()), bq_(s.alloc()), bad_(s.alloc()),
                   bad_edges_(s.alloc()), local_(s.alloc()) {
    star_.set_alloc(s.alloc());
  }

  Status init(Diag& d) {
    if (!in_.assign(s_.hex_nodes.size(), 0))
      return d.fail(Status::out_of_memory, "out of memory starting a cavity");
    // node -> live hexes, each hex once per distinct node (a wedge repeats its apex).
    return build_node_hexes(live_hexes(s_), star_, d);
  }

  Status add(uint32_t h, Diag& d) {
    if (in_[h]) return Status::ok;
    in_[h] = 1;
    if (!list_.push_back(h)) return d.fail(Status::out_of_memory, "out of memory growing a cavity");
    return Status::ok;
  }
  Status add_star(uint32_t v, Diag& d) {
    for (HexId h : star_.span(NodeId(v))) STC_TRY(add(h.idx(), d));
    return Status::ok;
  }
  // Hexes of v's star (with b: of those, the hexes also holding node b: the ring of edge v-b)
  // not yet in the cavity.
  bool holds(uint32_t h, uint32_t b) const {
    if (b == kNone) return true;
    for (int i = 0; i < 8; ++i)
      if (s_.hex_nodes[HexId(h)].n[i].idx() == b) return true;
    return false;
  }
  uint32_t star_new(uint32_t v, uint32_t b = kNone) const {
    uint32_t n = 0;
    for (HexId h : star_.span(NodeId(v))) n += in_[h.idx()] == 0 && holds(h.idx(), b);
    return n;
  }
  Status add_edge_ring(uint32_t a, uint32_t b, Diag& d) {
    for (HexId h : star_.span(NodeId(a)))
      if (holds(h.idx(), b)) STC_TRY(add(h.idx(), d));
    return Status::ok;
  }
  Status add_ring(Diag& d) {
    const size_t n = list_.size();
    for (size_t i = 0; i < n; ++i) {
      const Hex8 hx = s_.hex_nodes[HexId(list_[i])];
      for (int c = 0; c < 8; ++c) STC_TRY(add_star(hx.n[c].idx(), d));
    }
    return Status::ok;
  }
  // Back to the first n hexes added.
  void truncate(size_t n) {
    for (size_t i = n; i < list_.size(); ++i) in_[list_[i]] = 0;
    (void)list_.resize(n);
  }
  void clear() {
    for (uint32_t h : list_) in_[h] = 0;
    list_.clear();
  }
  size_t size() const { return list_.size(); }
  const Vec<uint32_t>& hexes() const { return list_; }
  bool contains(uint32_t h) const { return in_[h] != 0; }
  const Vec<BQuad>& boundary() const { return bq_; }
  const Vec<uint32_t>& bad() const { return bad_; }
  const Vec<Pair>& bad_edges() const { return bad_edges_; }
  const Vec<uint32_t>& local_nodes() const { return local_; }

  // The boundary quads of the cavity: its input surface quads in their order, then the outside
  // hexes' faces in hex and face order (the weave depends on the order: on the whole of
  // cube_coarse's surface in hex order it did not close in 20 s, in input order in 1 s).
  Status collect_boundary(Diag& d) {
    bq_.clear();
    Vec<uint32_t> sorted(s_.alloc());
    if (!sorted.copy_from(list_)) return d.fail(Status::out_of_memory, "out of memory");
    std::sort(sorted.begin(), sorted.end());
    for (uint32_t h : sorted)
      for (uint32_t f = 0; f < 6; ++f) {
        const Link l = s_.link[half_face(HexId(h), f)];
        if (l.is_open()) continue;  // a wedge's z face, folded onto itself: inside
        BQuad b;
        b.across = l;
        if (l.is_quad()) {
          b.q = s_.quad_nodes[l.quad()];
        } else {
          const HexId h2 = hex_of(l.half_face());
          if (in_[h2.idx()]) continue;
          // The outside hex's face runs counterclockwise seen from inside the cavity: reversed.
          const uint8_t* fc = hex::kFaceCorners[local_face(l.half_face())];
          const Hex8& hx = s_.hex_nodes[h2];
          b.q.n[0] = hx.n[fc[0]];
          b.q.n[1] = hx.n[fc[3]];
          b.q.n[2] = hx.n[fc[2]];
          b.q.n[3] = hx.n[fc[1]];
        }
        if (!bq_.push_back(b)) return d.fail(Status::out_of_memory, "out of memory");
      }
    std::stable_sort(bq_.begin(), bq_.end(), [](const BQuad& a, const BQuad& b) {
      if (a.across.is_quad() != b.across.is_quad()) return a.across.is_quad();
      return a.across.is_quad() && a.across.quad() < b.across.quad();
    });
    return Status::ok;
  }

  // Checks the boundary as the weave will (closed, manifold, oriented, no doublet, no two quads
  // on two edges, no duplicate, one sphere); bad() gets the offending nodes (global ids).
  Status check_boundary(BoundaryCheck& c, Diag& d) {
    c = BoundaryCheck{};
    bad_.clear();
    bad_edges_.clear();
    local_.clear();
    const uint32_t nq = uint32_t(bq_.size());
    c.quads = nq;
    for (const BQuad& b : bq_)
      for (int i = 0; i < 4; ++i)
        if (!local_.push_back(b.q.n[i].idx())) return d.fail(Status::out_of_memory, "out of memory");
    std::sort(local_.begin(), local_.end());
    (void)local_.resize(size_t(std::unique(local_.begin(), local_.end()) - local_.begin()));
    const uint32_t nv = uint32_t(local_.size());
    c.nodes = nv;
    auto loc = [&](NodeId v) {
      return uint32_t(std::lower_bound(local_.begin(), local_.end(), v.idx()) - local_.begin());
    };
    auto mark = [&](uint32_t v) { return bad_.push_back(v); };
    Vec<Edge3> de(s_.alloc()), ue(s_.alloc());
    Vec<Pair> pairs(s_.alloc());
    Vec<uint32_t> up(s_.alloc()), deg(s_.alloc());
    Vec<KeyIdx> keys(s_.alloc());
    if (!de.reserve(4 * size_t(nq)) || !ue.reserve(4 * size_t(nq)) || !up.resize(nq) ||
        !deg.assign(nv, 0) || !keys.reserve(nq))
      return d.fail(Status::out_of_memory, "out of memory checking a cavity");
    for (uint32_t q = 0; q < nq; ++q) {
      up[q] = q;
      (void)keys.push_back(KeyIdx{key4(bq_[q].q), q});
      for (int i = 0; i < 4; ++i) {
        const uint32_t a = bq_[q].q.n[i].idx(), b = bq_[q].q.n[(i + 1) & 3].idx();
        (void)de.push_back(Edge3{a, b, q});
        (void)ue.push_back(Edge3{std::min(a, b), std::max(a, b), q});
        ++deg[loc(bq_[q].q.n[i])];
      }
    }
    bool ok = true;
    std::sort(keys.begin(), keys.end());
    for (uint32_t i = 1; i < nq; ++i)
      if (keys[i].k == keys[i - 1].k) {
        for (int j = 0; j < 4; ++j) ok = mark(keys[i].k.n[j]) && ok;
        snprintf(c.why, sizeof c.why, "duplicate quads at node %u", keys[i].k.n[0] + 1);
      }
    std::sort(de.begin(), de.end());
    for (size_t i = 1; i < de.size(); ++i)
      if (de[i].a == de[i - 1].a && de[i].b == de[i - 1].b) {
        ok = mark(de[i].a) && mark(de[i].b) && ok;
        snprintf(c.why, sizeof c.why, "edge %u-%u used twice the same way", de[i].a + 1,
                 de[i].b + 1);
      }
    std::sort(ue.begin(), ue.end());
    for (size_t i = 0; i < ue.size();) {
      size_t j = i;
      while (j < ue.size() && ue[j].a == ue[i].a && ue[j].b == ue[i].b) ++j;
      ++c.edges;
      if (j - i != 2) {
        ok = mark(ue[i].a) && mark(ue[i].b) && bad_edges_.push_back(Pair{ue[i].a, ue[i].b}) && ok;
        snprintf(c.why, sizeof c.why, "edge %u-%u in %zu quads", ue[i].a + 1, ue[i].b + 1, j - i);
      } else {
        const uint32_t p = std::min(ue[i].q, ue[i + 1].q), q = std::max(ue[i].q, ue[i + 1].q);
        ok = pairs.push_back(Pair{p, q}) && ok;
        const uint32_t rp = uf_find(up.data(), p), rq = uf_find(up.data(), q);
        if (rp != rq) up[std::max(rp, rq)] = std::min(rp, rq);
      }
      i = j;
    }
    std::sort(pairs.begin(), pairs.end());
    for (size_t i = 1; i < pairs.size(); ++i)
      if (pairs[i] == pairs[i - 1]) {
        // Two quads on two edges: their shared nodes.
        const Quad4& a = bq_[pairs[i].p].q;
        const Quad4& b = bq_[pairs[i].q].q;
        for (int x = 0; x < 4; ++x)
          for (int y = 0; y < 4; ++y)
            if (a.n[x] == b.n[y]) ok = mark(a.n[x].idx()) && ok;
        if (!c.why[0])
          snprintf(c.why, sizeof c.why, "two boundary quads share two edges");
      }
    for (uint32_t v = 0; v < nv; ++v)
      if (deg[v] < 3) {
        if (deg[v] == 2) ++c.doublets;
        ok = mark(local_[v]) && ok;
      }
    if (c.doublets && !c.why[0])
      snprintf(c.why, sizeof c.why, "%u nodes in two boundary quads only", c.doublets);
    // Each node's quads must form one cycle around it (one fan): walked by the edges leaving it.
    Vec<uint32_t> vs(s_.alloc()), vq(s_.alloc());
    if (!vs.assign(size_t(nv) + 1, 0)) return d.fail(Status::out_of_memory, "out of memory");
    for (uint32_t v = 0; v < nv; ++v) vs[v + 1] = vs[v] + deg[v];
    if (!vq.assign(vs[nv], 0)) return d.fail(Status::out_of_memory, "out of memory");
    {
      Vec<uint32_t> fill(s_.alloc());
      if (!fill.copy_from(vs)) return d.fail(Status::out_of_memory, "out of memory");
      for (uint32_t q = 0; q < nq; ++q)
        for (int i = 0; i < 4; ++i) vq[fill[loc(bq_[q].q.n[i])]++] = q * 4 + uint32_t(i);
    }
    for (uint32_t v = 0; v < nv; ++v) {
      const uint32_t n = vs[v + 1] - vs[v];
      if (n < 3) continue;
      const uint32_t start = vq[vs[v]];
      uint32_t cur = start, steps = 0;
      bool closed = false;
      while (steps <= n) {
        const Quad4& q = bq_[cur >> 2].q;
        const NodeId next = q.n[((cur & 3) + 1) & 3];
        uint32_t found = kNone;
        for (uint32_t k = vs[v]; k < vs[v + 1] && found == kNone; ++k) {
          const Quad4& q2 = bq_[vq[k] >> 2].q;
          if (q2.n[((vq[k] & 3) + 3) & 3] == next) found = vq[k];
        }
        if (found == kNone) break;
        ++steps;
        cur = found;
        if (cur == start) {
          closed = true;
          break;
        }
      }
      if (!closed || steps != n) {
        ok = mark(local_[v]) && ok;
        if (!c.why[0]) snprintf(c.why, sizeof c.why, "node %u is not one fan", local_[v] + 1);
      }
    }
    if (!ok) return d.fail(Status::out_of_memory, "out of memory checking a cavity");
    for (uint32_t q = 0; q < nq; ++q) c.components += uf_find(up.data(), q) == q;
    c.euler = int64_t(nv) - int64_t(c.edges) + int64_t(nq);
    std::sort(bad_.begin(), bad_.end());
    (void)bad_.resize(size_t(std::unique(bad_.begin(), bad_.end()) - bad_.begin()));
    c.clean = bad_.empty() && c.components == 1 && c.euler == 2 && nq % 2 == 0;
    if (bad_.empty() && !c.clean)
      snprintf(c.why, sizeof c.why, "boundary of %u components, Euler characteristic %lld, %u quads",
               c.components, static_cast<long long>(c.euler), nq);
    return Status::ok;
  }

 private:
  Stc& s_;
  Vec<uint8_t> in_;
  NodeHexes star_;
  Vec<uint32_t> list_;
  Vec<BQuad> bq_;
  Vec<uint32_t> bad_;
  Vec<Pair> bad_edges_;  // boundary edges in other than two quads
  Vec<uint32_t> local_;  // boundary nodes (global ids), sorted: local id = position
};

// Weaves the cavity's boundary into cs (nodes 0.. are local_nodes(), in order) and resolves its
// wedges without changing that surface; qmap[q] gets the boundary quad each quad of cs is.
Status weave_cavity(const Stc& s, const Cavity& cav, const CavityOptions& o, Stc& cs,
                    Vec<uint32_t>& qmap, CavityTry& t, Diag& d) {
  const Vec<uint32_t>& nodes = cav.local_nodes();
  const Vec<BQuad>& bq = cav.boundary();
  Mesh m(s.alloc());
  if (!m.xyz.reserve(nodes.size()) || !m.quads.reserve(bq.size()))
    return d.fail(Status::out_of_memory, "out of memory");
  for (uint32_t v : nodes) (void)m.xyz.push_back(s.node_xyz[NodeId(v)]);
  auto loc = [&](NodeId v) {
    return NodeId(uint32_t(std::lower_bound(nodes.begin(), nodes.end(), v.idx()) - nodes.begin()));
  };
  Vec<KeyIdx> keys(s.alloc());
  for (uint32_t j = 0; j < bq.size(); ++j) {
    Quad4 q;
    for (int i = 0; i < 4; ++i) q.n[i] = loc(bq[j].q.n[i]);
    if (!m.quads.push_back(q) || !keys.push_back(KeyIdx{key4(q), j}))
      return d.fail(Status::out_of_memory, "out of memory");
  }
  std::sort(keys.begin(), keys.end());
  ResolveOptions inner;
  inner.preserve_surface = true;
  inner.reweave_cavity = false;  // no cavity inside a cavity
  WeaveOptions wo;
  wo.max_seconds = o.max_seconds;
  wo.max_cpu_seconds = o.max_cpu_seconds;
  wo.max_steps = o.max_steps;
  WeaveReport wr(s.alloc());
  // The plain weave first (its first closing, in about a second on these sizes); only when its
  // wedges do not resolve keeping the surface, the weave that tests its closings (much slower).
  t.weave = weave(m, wo, cs, wr, d);
  t.plain_steps = wr.steps;
  if (t.weave == Status::ok && count_wedge_hexes(cs) > 0) {
    t.plain_wedges = count_wedge_hexes(cs);
    t.plain_hexes = uint32_t(wr.hexes);
    ResolutionReport pr(s.alloc());
    Diag pd;
    t.plain_resolve = resolve_wedges(cs, inner, pr, pd);
    if (t.plain_resolve == Status::out_of_memory) return d.fail(t.plain_resolve, "%s", pd.message());
    if (t.plain_resolve != Status::ok && !o.trial_weave) {
      snprintf(t.why, sizeof t.why, "plain weave: %u wedges: %s: %.80s", t.plain_wedges,
               status_name(t.plain_resolve), pd.message());
      return d.fail(t.plain_resolve, "%s", t.why);
    }
    if (t.plain_resolve != Status::ok) {
      wo.resolve = &inner;
      t.weave = weave(m, wo, cs, wr, d);
    }
  }
  t.closings_tested = wr.closings_tested;
  t.closings_resolved = wr.closings_resolved;
  for (int k = 0; k < 4; ++k) t.closing_kinds[k] = wr.closing_kinds[k];
  if (t.weave != Status::ok) {
    snprintf(t.why, sizeof t.why, "weave: %s: %.100s", status_name(t.weave), d.message());
    return t.weave;
  }
  t.weave_hexes = uint32_t(wr.hexes);
  t.weave_wedges = count_wedge_hexes(cs);
  // Also without wedges: degree-2 2-cells removed, compaction and the strict check.
  ResolutionReport rr(s.alloc());
  t.resolve = resolve_wedges(cs, inner, rr, d);
  if (t.resolve != Status::ok) {
    snprintf(t.why, sizeof t.why, "%u wedges: resolve_wedges (surface preserved): %s: %.80s",
             t.weave_wedges, status_name(t.resolve), d.message());
    return t.resolve;
  }
  if (count_wedge_hexes(cs) != 0 || cs.quad_nodes.size() != bq.size()) {
    snprintf(t.why, sizeof t.why, "the resolved cavity has %u wedges and %zu boundary quads (of %zu)",
             count_wedge_hexes(cs), cs.quad_nodes.size(), bq.size());
    return d.fail(Status::unsupported, "%s", t.why);
  }
  // The same quads, with the same nodes.
  Vec<uint8_t> used(s.alloc());
  if (!qmap.assign(cs.quad_nodes.size(), kNone) || !used.assign(bq.size(), 0))
    return d.fail(Status::out_of_memory, "out of memory");
  for (QuadId q : cs.quad_nodes.ids()) {
    const Key4 k = key4(cs.quad_nodes[q]);
    const KeyIdx* it = std::lower_bound(keys.begin(), keys.end(), KeyIdx{k, 0});
    if (it == keys.end() || !(it->k == k) || used[it->i] || !cs.quad_link[q].valid()) {
      snprintf(t.why, sizeof t.why, "the cavity's boundary quad %u is not one of its surface",
               q.idx() + 1);
      return d.fail(Status::unsupported, "%s", t.why);
    }
    used[it->i] = 1;
    qmap[q.idx()] = it->i;
  }
  return Status::ok;
}

// Replaces the cavity's hexes of s by those of cs (see weave_cavity), then compacts and checks.
// On failure s may be half spliced: the caller restores it.
Status splice(Stc& s, const Cavity& cav, const Stc& cs, const Vec<uint32_t>& qmap,
              CavityReport& r, Diag& d) {
  const Vec<uint32_t>& nodes = cav.local_nodes();
  const Vec<BQuad>& bq = cav.boundary();
  const BlockId block = s.hex_block[HexId(cav.hexes()[0])];
  Vec<NodeId> nmap(s.alloc());
  if (!nmap.assign(cs.node_xyz.size(), NodeId::invalid()))
    return d.fail(Status::out_of_memory, "out of memory");
  r.nodes_added = 0;
  for (NodeId v : cs.node_xyz.ids()) {
    if (v.idx() < nodes.size()) {
      nmap[v.idx()] = NodeId(nodes[v.idx()]);
    } else {
      STC_TRY(append_node(s, cs.node_xyz[v], &nmap[v.idx()], d));
      ++r.nodes_added;
    }
  }
  for (uint32_t h : cav.hexes()) kill_hex(s, HexId(h));
  const uint32_t base = uint32_t(s.hex_nodes.size());
  for (HexId h : cs.hex_nodes.ids()) {
    Hex8 hx = cs.hex_nodes[h];
    for (int i = 0; i < 8; ++i) hx.n[i] = nmap[hx.n[i].idx()];
    STC_TRY(append_hex(s, hx, block, kHexAlive, nullptr, d));
  }
  for (HexId h : cs.hex_nodes.ids())
    for (uint32_t f = 0; f < 6; ++f) {
      const HalfFaceId to = half_face(HexId(base + h.idx()), f);
      const Link l = cs.link[half_face(h, f)];
      if (l.is_open()) return d.fail(Status::invalid_stc, "the cavity's hex %u has an open side", h.idx() + 1);
      if (l.is_quad())
        link_sides(s, to, bq[qmap[l.quad().idx()]].across);
      else
        s.link[to] = Link::to(half_face(HexId(base + hex_of(l.half_face()).idx()),
                                        local_face(l.half_face())));
    }
  r.hexes_removed = uint32_t(cav.size());
  r.hexes_added = uint32_t(cs.hex_nodes.size());
  STC_TRY(compact_stc(s, d));
  STC_TRY(check_stc(s, kCheckStrict, d));
  Mesh hm(s.alloc()), surf(s.alloc());
  STC_TRY(stc_to_mesh(s, nullptr, hm, d));
  if (!surf.xyz.copy_from(s.node_xyz) || !surf.quads.copy_from(s.quad_nodes))
    return d.fail(Status::out_of_memory, "out of memory");
  geom::MeshCheckReport mr;
  STC_TRY(geom::check_hex_mesh(hm, &surf, mr, d));
  if (!mr.valid)
    return d.fail(Status::invalid_stc, "the spliced mesh is not valid: %s", mr.message);
  return Status::ok;
}

}  // namespace

Status reweave_cavity(Stc& s, const CavityOptions& o, CavityReport& r, Diag& d) {
  r = CavityReport{};
  if (!s.dual_valid) STC_TRY(build_wedge_dual(s, d));
  Cavity cav(s);
  STC_TRY(cav.init(d));
  Vec<uint32_t> seed(s.alloc());
  for (HexId h : s.hex_nodes.ids())
    if ((s.hex_flags[h] & kHexAlive) && (s.hex_flags[h] & kHexWedge))
      if (!seed.push_back(h.idx())) return d.fail(Status::out_of_memory, "out of memory");
  r.wedges = uint32_t(seed.size());
  if (seed.empty()) return d.fail(Status::invalid_argument, "no wedge to re-weave a cavity around");
  StcSnapshot before(s.alloc());
  STC_TRY(before.save(s, d));
  const uint32_t rings = std::min(o.max_rings + 1, CavityReport::kMaxTries);
  for (uint32_t ring = 0; ring < rings; ++ring) {
    CavityOptions oi = o;
    if (o.total.set()) {
      const TimeLimit::Hit h = o.total.reached();
      if (h != TimeLimit::none) {
        char what[64];
        return d.fail(Status::limit_exceeded, "%s reached after %u tries of re-weaving a cavity",
                      o.total.describe(h, what, sizeof what), r.tries);
      }
      if (o.total.max_seconds() > 0) {
        const double left = o.total.wall_left();
        if (oi.max_seconds <= 0 || left < oi.max_seconds) oi.max_seconds = left;
      }
      if (o.total.max_cpu_seconds() > 0) {
        const double left = o.total.cpu_left();
        if (oi.max_cpu_seconds <= 0 || left < oi.max_cpu_seconds) oi.max_cpu_seconds = left;
      }
    }
    CavityTry& t = r.tried[r.tries++];
    t.ring = ring;
    cav.clear();
    for (uint32_t h : seed) STC_TRY(cav.add(h, d));
    for (uint32_t k = 0; k < ring && cav.size() <= o.max_hexes; ++k) STC_TRY(cav.add_ring(d));
    BoundaryCheck bc;
    for (;;) {
      STC_TRY(cav.collect_boundary(d));
      STC_TRY(cav.check_boundary(bc, d));
      t.hexes = uint32_t(cav.size());
      t.quads = bc.quads;
      t.doublets = bc.doublets;
      t.bad_nodes = uint32_t(cav.bad().size());
      if (ring == 0 && t.grows == 0) {
        r.seed_quads = bc.quads;
        r.seed_doublets = bc.doublets;
        r.seed_bad_nodes = t.bad_nodes;
      }
      if (bc.clean || cav.size() > o.max_hexes) break;
      const size_t n0 = cav.size();
      if (cav.bad().empty()) {
        STC_TRY(cav.add_ring(d));
      } else {
        // One node's star at a time, the one leaving the fewest offending nodes (then the
        // fewest hexes added): whole stars of every offending node took cube_coarse's cavity to
        // 203 of its 217 hexes at once, and the star adding fewest hexes grew a sponge.
        // Candidates: the star of each offending node, and the ring of each edge in other than
        // two quads (where the cavity touches itself along an edge).
        Vec<Pair> cands(s.alloc());
        for (uint32_t v : cav.bad())
          if (!cands.push_back(Pair{v, kNone})) return d.fail(Status::out_of_memory, "out of memory");
        for (const Pair& e : cav.bad_edges())
          if (!cands.push_back(e)) return d.fail(Status::out_of_memory, "out of memory");
        Pair best{kNone, kNone};
        uint64_t best_score = ~uint64_t(0);
        for (const Pair& c : cands) {
          const uint32_t k = cav.star_new(c.p, c.q);
          if (k == 0) continue;
          const size_t n1 = cav.size();
          STC_TRY(cav.add_edge_ring(c.p, c.q, d));
          BoundaryCheck tc;
          STC_TRY(cav.collect_boundary(d));
          STC_TRY(cav.check_boundary(tc, d));
          const uint64_t eu = uint64_t(tc.euler > 2 ? tc.euler - 2 : 2 - tc.euler);
          const uint64_t score =
              ((uint64_t(cav.bad().size()) * 4 + eu + (tc.components - 1) * 4) << 20) + k;
          cav.truncate(n1);
          if (score < best_score) {
            best_score = score;
            best = c;
          }
        }
        if (best.p != kNone) STC_TRY(cav.add_edge_ring(best.p, best.q, d));
      }
      ++t.grows;
      if (cav.size() == n0) break;
    }
    t.clean = bc.clean;
    if (!bc.clean) {
      snprintf(t.why, sizeof t.why, "ring %u: no clean boundary (%u hexes, %u quads: %.80s)",
               ring, t.hexes, t.quads, bc.why);
      continue;
    }
    Stc cs(s.alloc());
    Vec<uint32_t> qmap(s.alloc());
    Diag wd;
    const Status ws = weave_cavity(s, cav, oi, cs, qmap, t, wd);
    r.closings_tested += t.closings_tested;
    if (ws == Status::out_of_memory) return d.fail(ws, "%s", wd.message());
    if (ws != Status::ok) continue;
    const Status sp = splice(s, cav, cs, qmap, r, wd);
    if (sp != Status::ok) {
      snprintf(t.why, sizeof t.why, "splice: %s: %.100s", status_name(sp), wd.message());
      Diag scratch;
      if (before.restore(s, scratch) != Status::ok)
        return d.fail(Status::out_of_memory, "%s", scratch.message());
      if (sp == Status::out_of_memory) return d.fail(sp, "%s", wd.message());
      // The restore rebuilt s: the cavity's node stars still hold (ids are unchanged).
      continue;
    }
    t.accepted = true;
    r.ring = ring;
    r.boundary_quads = t.quads;
    r.surface_quads = 0;
    for (const BQuad& b : cav.boundary()) r.surface_quads += b.across.is_quad();
    return Status::ok;
  }
  // Every try failed: s is as it was (no splice was kept). The first reasons in the message.
  char buf[600];
  size_t n = 0;
  buf[0] = 0;
  for (uint32_t k = 0; k < r.tries && k < 4; ++k) {
    const int w = snprintf(buf + n, sizeof buf - n, "%s[%s]", k ? " " : "", r.tried[k].why);
    if (w < 0 || size_t(w) >= sizeof buf - n) break;
    n += size_t(w);
  }
  return d.fail(Status::unsupported, "no cavity around the %u wedges re-weaves (%u tries): %s",
                r.wedges, r.tries, buf);
}

}  // namespace stc
