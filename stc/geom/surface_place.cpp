// Placement of the nodes of a changed boundary on the input surface (see surface_place.h).
#include "stc/geom/surface_place.h"

#include <algorithm>
#include <cmath>

#include "stc/dual/node_hexes.h"
#include "stc/geom/quality.h"

namespace stc {
namespace geom {

namespace {

inline Vec3 sub(const Vec3& a, const Vec3& b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 add_scaled(const Vec3& a, const Vec3& b, double t) {
  return Vec3{a.x + t * b.x, a.y + t * b.y, a.z + t * b.z};
}
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double dist2(const Vec3& a, const Vec3& b) {
  const Vec3 e = sub(a, b);
  return dot(e, e);
}

}  // namespace

Status SurfaceProjector::build(const IdVec<NodeId, Vec3>& xyz, const IdVec<QuadId, Quad4>& quads,
                               Diag& d) {
  tris_.clear();
  for (QuadId q : quads.ids())
    for (int i = 0; i < 4; ++i)
      if (!quads[q].n[i].valid() || quads[q].n[i].idx() >= xyz.size())
        return d.fail(Status::index_out_of_range, "surface quad %u: node %d is outside 1..%zu",
                      q.idx() + 1, i + 1, xyz.size());
  if (!tris_.reserve(4 * quads.size()))
    return d.fail(Status::out_of_memory, "out of memory for %zu surface triangles",
                  4 * quads.size());
  for (QuadId q : quads.ids()) {
    const Quad4& qd = quads[q];
    Vec3 c{0, 0, 0};
    for (int i = 0; i < 4; ++i) c = add_scaled(c, xyz[qd.n[i]], 0.25);
    for (int i = 0; i < 4; ++i) {
      const Vec3 &a = xyz[qd.n[i]], &b = xyz[qd.n[(i + 1) % 4]];
      (void)tris_.push_back(
          Tri{a, b, c, Vec3{fmin(a.x, fmin(b.x, c.x)), fmin(a.y, fmin(b.y, c.y)), fmin(a.z, fmin(b.z, c.z))},
              Vec3{fmax(a.x, fmax(b.x, c.x)), fmax(a.y, fmax(b.y, c.y)), fmax(a.z, fmax(b.z, c.z))}});
    }
  }
  return Status::ok;
}

Vec3 SurfaceProjector::project(const Vec3& p, Vec3* normal, double* corner) const {
  Vec3 best = p;
  double bd = INFINITY;
  const Tri* bt = nullptr;
  for (const Tri& t : tris_) {
    // A triangle cannot be closer than its bounding box.
    const double dx = fmax(0.0, fmax(t.lo.x - p.x, p.x - t.hi.x));
    const double dy = fmax(0.0, fmax(t.lo.y - p.y, p.y - t.hi.y));
    const double dz = fmax(0.0, fmax(t.lo.z - p.z, p.z - t.hi.z));
    if (dx * dx + dy * dy + dz * dz >= bd) continue;
    const Vec3 q = closest_point_on_triangle(p, t.a, t.b, t.c);
    const double dq = dist2(p, q);
    if (dq < bd) {
      bd = dq;
      best = q;
      bt = &t;
    }
  }
  if (corner) *corner = bt ? std::sqrt(fmin(dist2(best, bt->a), dist2(best, bt->b))) : INFINITY;
  if (normal) {
    *normal = Vec3{0, 0, 0};
    if (bt) {
      const Vec3 u = sub(bt->b, bt->a), v = sub(bt->c, bt->a);
      const Vec3 n{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
      const double l = std::sqrt(dot(n, n));
      if (l > 0) *normal = Vec3{n.x / l, n.y / l, n.z / l};
    }
  }
  return best;
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return add_scaled(a, ab, d1 / (d1 - d3));
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return add_scaled(a, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return add_scaled(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (!(denom > 0)) return a;  // degenerate triangle: any of its points
  const double v = vb / denom, w = vc / denom;
  return add_scaled(add_scaled(a, ab, v), ac, w);
}

Status place_on_input_surface(IdVec<NodeId, Vec3>& xyz, const IdVec<QuadId, Quad4>& boundary,
                              const Vec<Hex8>* hexes, uint32_t input_nodes,
                              const IdVec<NodeId, Vec3>& input_xyz,
                              const IdVec<QuadId, Quad4>& input_quads,
                              const SurfacePlaceOptions& o, SurfacePlaceReport& r, Diag& d) {
  r = SurfacePlaceReport();
  const size_t nn = xyz.size(), ni = input_xyz.size();
  if (input_nodes > ni || input_nodes > nn)
    return d.fail(Status::invalid_argument,
                  "%u input nodes, but %zu input positions and %zu result nodes", input_nodes,
                  ni, nn);
  for (QuadId q : boundary.ids())
    for (int i = 0; i < 4; ++i)
      if (!boundary[q].n[i].valid() || boundary[q].n[i].idx() >= nn)
        return d.fail(Status::index_out_of_range, "boundary quad %u: node %d is outside 1..%zu",
                      q.idx() + 1, i + 1, nn);
  for (QuadId q : input_quads.ids())
    for (int i = 0; i < 4; ++i)
      if (!input_quads[q].n[i].valid() || input_quads[q].n[i].idx() >= ni)
        return d.fail(Status::index_out_of_range, "input quad %u: node %d is outside 1..%zu",
                      q.idx() + 1, i + 1, ni);
  Alloc& al = xyz.raw().alloc();
  // role: 0 not on the boundary, 1 restored input node, 2 node to place.
  Vec<uint8_t> on_input(al), role(al);
  if (!on_input.assign(ni, 0) || !role.assign(nn, 0))
    return d.fail(Status::out_of_memory, "out of memory for the flags of %zu nodes", nn);
  for (QuadId q : input_quads.ids())
    for (int i = 0; i < 4; ++i) on_input[input_quads[q].n[i].idx()] = 1;
  for (QuadId q : boundary.ids())
    for (int i = 0; i < 4; ++i) {
      const uint32_t v = boundary[q].n[i].idx();
      role[v] = v < input_nodes && on_input[v] ? 1 : 2;
    }
  uint32_t to_place = 0;
  for (uint32_t v = 0; v < nn; ++v) {
    if (role[v] == 1) {
      const Vec3 p = input_xyz[NodeId(v)];
      if (memcmp(&xyz[NodeId(v)], &p, sizeof p) != 0) {
        xyz[NodeId(v)] = p;
        ++r.restored;
      }
    } else if (role[v] == 2) {
      ++to_place;
    }
  }
  if (!to_place) return Status::ok;

  SurfaceProjector surf(al);
  STC_TRY(surf.build(input_xyz, input_quads, d));
  // Boundary-edge neighbours of the nodes to place (CSR; an edge is in two quads, so each
  // neighbour appears twice: duplicates are removed per node).
  Vec<uint32_t> start(al), nbr(al);
  if (!start.assign(nn + 1, 0))
    return d.fail(Status::out_of_memory, "out of memory for node neighbours");
  for (QuadId q : boundary.ids())
    for (int i = 0; i < 4; ++i) {
      const uint32_t a = boundary[q].n[i].idx(), b = boundary[q].n[(i + 1) % 4].idx();
      if (role[a] == 2) ++start[a + 1];
      if (role[b] == 2) ++start[b + 1];
    }
  for (size_t v = 0; v < nn; ++v) start[v + 1] += start[v];
  if (!nbr.resize(start[nn])) return d.fail(Status::out_of_memory, "out of memory for node neighbours");
  {
    Vec<uint32_t> fill(al);
    if (!fill.copy_from(start)) return d.fail(Status::out_of_memory, "out of memory for node neighbours");
    for (QuadId q : boundary.ids())
      for (int i = 0; i < 4; ++i) {
        const uint32_t a = boundary[q].n[i].idx(), b = boundary[q].n[(i + 1) % 4].idx();
        if (role[a] == 2) nbr[fill[a]++] = b;
        if (role[b] == 2) nbr[fill[b]++] = a;
      }
  }
  Vec<uint32_t> count(al);  // distinct neighbours, first in each node's range
  if (!count.assign(nn, 0)) return d.fail(Status::out_of_memory, "out of memory for node neighbours");
  for (uint32_t v = 0; v < nn; ++v) {
    if (role[v] != 2) continue;
    uint32_t* b = nbr.data() + start[v];
    uint32_t* e = nbr.data() + start[v + 1];
    std::sort(b, e);
    count[v] = static_cast<uint32_t>(std::unique(b, e) - b);
  }

  for (uint32_t v = 0; v < nn; ++v) {
    if (role[v] != 2) continue;
    const Vec3 q = surf.project(xyz[NodeId(v)]);
    r.max_offset = fmax(r.max_offset, std::sqrt(dist2(q, xyz[NodeId(v)])));
    xyz[NodeId(v)] = q;
    ++r.placed;
  }
  // Hexes at each node (for the guard).
  NodeHexes hexes_at;
  hexes_at.set_alloc(al);
  if (hexes) {  // a hex node outside 1..nn is index_out_of_range, naming the hex
    STC_TRY(build_node_hexes(hex_span(hexes->data(), hexes->size(), nn), hexes_at, d));
  }
  const auto worst_at = [&](uint32_t v) {
    double lo = INFINITY;
    for (HexId h : hexes_at.span(NodeId(v))) {
      const Hex8& hx = (*hexes)[h.idx()];
      Vec3 p[8];
      for (int i = 0; i < 8; ++i) p[i] = xyz[hx.n[i]];
      lo = fmin(lo, hex_scaled_jacobian(p));
    }
    return lo;
  };
  for (uint32_t it = 0; it < o.sweeps; ++it) {
    ++r.sweeps;
    for (uint32_t v = 0; v < nn; ++v) {
      if (role[v] != 2 || !count[v]) continue;
      Vec3 m{0, 0, 0};
      for (uint32_t k = 0; k < count[v]; ++k)
        m = add_scaled(m, xyz[NodeId(nbr[start[v] + k])], 1.0 / count[v]);
      const Vec3 was = xyz[NodeId(v)];
      const double before = hexes ? worst_at(v) : 0.0;
      xyz[NodeId(v)] = surf.project(m);
      if (hexes && worst_at(v) < before) {
        xyz[NodeId(v)] = was;
        ++r.rejected;
      }
    }
  }
  return Status::ok;
}

}  // namespace geom
}  // namespace stc
