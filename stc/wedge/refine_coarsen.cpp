// Wedges for refinement (paper Section 5, issue 7): coarsen (collapse a surface face, then the
// wedge to the surface) and refine (open two surface edges, drive the wedge to the surface) on a
// completed mesh, with node placement on the old surface and smoothing of the affected region;
// plus compaction, conversion to a Mesh and the Exodus face lookup the commands need.
#include <cmath>
#include <cstdio>

#include "stc/check/check.h"
#include "stc/dual/node_hexes.h"
#include "stc/geom/mesh_check.h"
#include "stc/geom/quality.h"
#include "stc/geom/smooth.h"
#include "stc/geom/surface_place.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace {

inline bool alive(const Stc& s, HexId h) { return s.hex_flags[h] & kHexAlive; }

Vec3 add(Vec3 a, Vec3 b) { return Vec3{a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 sub(Vec3 a, Vec3 b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 mul(Vec3 a, double t) { return Vec3{a.x * t, a.y * t, a.z * t}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return Vec3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

// Closest point to p on triangle abc: stc/geom/surface_place.h.
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  return geom::closest_point_on_triangle(p, a, b, c);
}

// The surface before an operation, as triangles (four per quad, around its centre): the place
// moved and new boundary nodes are projected back to.
struct OldSurface {
  explicit OldSurface(Alloc& a) : tri(a) {}
  struct Tri {
    Vec3 a, b, c, lo, hi;
  };
  Vec<Tri> tri;
  double scale = 1;

  Status build(const Stc& s, Diag& d) {
    tri.clear();
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (QuadId q : s.quad_nodes.ids()) {
      Vec3 p[4], c{0, 0, 0};
      for (int i = 0; i < 4; ++i) {
        p[i] = s.node_xyz[s.quad_nodes[q].n[i]];
        c = add(c, mul(p[i], 0.25));
        lo = Vec3{std::fmin(lo.x, p[i].x), std::fmin(lo.y, p[i].y), std::fmin(lo.z, p[i].z)};
        hi = Vec3{std::fmax(hi.x, p[i].x), std::fmax(hi.y, p[i].y), std::fmax(hi.z, p[i].z)};
      }
      for (int i = 0; i < 4; ++i) {
        Tri t{p[i], p[(i + 1) & 3], c, {}, {}};
        t.lo = Vec3{std::fmin(t.a.x, std::fmin(t.b.x, t.c.x)), std::fmin(t.a.y, std::fmin(t.b.y, t.c.y)),
                    std::fmin(t.a.z, std::fmin(t.b.z, t.c.z))};
        t.hi = Vec3{std::fmax(t.a.x, std::fmax(t.b.x, t.c.x)), std::fmax(t.a.y, std::fmax(t.b.y, t.c.y)),
                    std::fmax(t.a.z, std::fmax(t.b.z, t.c.z))};
        if (!tri.push_back(t)) return d.fail(Status::out_of_memory, "out of memory copying the surface");
      }
    }
    scale = norm(sub(hi, lo));
    if (!(scale > 0)) scale = 1;
    return Status::ok;
  }

  // Closest point; *dist gets the distance.
  Vec3 project(Vec3 p, double* dist) const {
    double best = 1e300;
    Vec3 out = p;
    for (const Tri& t : tri) {
      // A box test first: the triangle cannot be closer than its bounding box.
      const double dx = std::fmax(0.0, std::fmax(t.lo.x - p.x, p.x - t.hi.x));
      const double dy = std::fmax(0.0, std::fmax(t.lo.y - p.y, p.y - t.hi.y));
      const double dz = std::fmax(0.0, std::fmax(t.lo.z - p.z, p.z - t.hi.z));
      if (dx * dx + dy * dy + dz * dz >= best) continue;
      const Vec3 q = closest_on_triangle(p, t.a, t.b, t.c);
      const double dd = dot(sub(q, p), sub(q, p));
      if (dd < best) {
        best = dd;
        out = q;
      }
    }
    if (dist) *dist = std::sqrt(best);
    return out;
  }
};

// The live hexes as a Mesh on the Stc's own node ids (for the quality and smoothing code).
Status live_mesh(const Stc& s, Mesh& m, Vec<HexId>& ids, Diag& d) {
  m.clear();
  ids.clear();
  if (!m.xyz.copy_from(s.node_xyz)) return d.fail(Status::out_of_memory, "out of memory");
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    if (!m.hexes.push_back(s.hex_nodes[h]) || !ids.push_back(h))
      return d.fail(Status::out_of_memory, "out of memory");
  }
  return Status::ok;
}

double min_sj_of(const Stc& s, uint32_t* inverted) {
  double mn = 2;
  uint32_t inv = 0;
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h) || (s.hex_flags[h] & kHexWedge)) continue;
    Vec3 p[8];
    for (int i = 0; i < 8; ++i) p[i] = s.node_xyz[s.hex_nodes[h].n[i]];
    const double sj = geom::hex_scaled_jacobian(p);
    if (sj < mn) mn = sj;
    inv += sj <= 0;
  }
  if (inverted) *inverted = inv;
  return mn > 1.5 ? 0 : mn;
}

// Tracks what the steps touch (for the smoothing region) and the report's counts, then calls
// the host's own observer.
struct Tracker {
  const WedgeOptions* host = nullptr;
  EditReport* rep = nullptr;
  Vec<NodeId>* touched = nullptr;
  bool failed = false;

  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Tracker* t = static_cast<Tracker*>(u);
    EditReport& r = *t->rep;
    ++r.steps;
    if (st.degree2 > r.degree2_max) r.degree2_max = st.degree2;
    if (st.sheets > r.sheets_max) r.sheets_max = st.sheets;
    if (r.sheets_min == 0 || st.sheets < r.sheets_min) r.sheets_min = st.sheets;
    if (st.op == WedgeOp::collapse_surface_face || st.op == WedgeOp::collapse_interior_face ||
        st.op == WedgeOp::open_edges)
      r.wedges_formed += st.op == WedgeOp::collapse_interior_face ? 2 : 1;
    if (st.loop_case != LoopCase::none) {
      if (r.first_case == LoopCase::none) r.first_case = st.loop_case;
      else r.last_case = st.loop_case;
    }
    const NodeId ns[2] = {st.node_a, st.node_b};
    for (NodeId v : ns)
      if (v.valid() && !t->touched->push_back(v)) t->failed = true;
    if (st.hex.valid() && st.hex.idx() < s.hex_nodes.size() && alive(s, st.hex))
      for (int i = 0; i < 8; ++i)
        if (!t->touched->push_back(s.hex_nodes[st.hex].n[i])) t->failed = true;
    if (t->host->on_step) t->host->on_step(t->host->user, s, st);
  }
};

// Nodes within `rings` hex rings of the touched nodes.
Status region_of(const Stc& s, const Vec<NodeId>& touched, uint32_t rings, Vec<uint8_t>& in, Diag& d) {
  if (!in.assign(s.node_xyz.size(), uint8_t(0))) return d.fail(Status::out_of_memory, "out of memory");
  for (NodeId v : touched)
    if (v.idx() < in.size()) in[v.idx()] = 1;
  for (uint32_t r = 0; r < rings; ++r) {
    Vec<uint8_t> next(s.alloc());
    if (!next.copy_from(in)) return d.fail(Status::out_of_memory, "out of memory");
    for (HexId h : s.hex_nodes.ids()) {
      if (!alive(s, h)) continue;
      bool hit = false;
      for (int i = 0; i < 8; ++i) hit |= in[s.hex_nodes[h].n[i].idx()] != 0;
      if (hit)
        for (int i = 0; i < 8; ++i) next[s.hex_nodes[h].n[i].idx()] = 1;
    }
    in.swap(next);
  }
  return Status::ok;
}

// Surface nodes where the quads around meet at an angle above the feature angle (cube edges and
// corners): they keep their place.
Status feature_nodes(const Stc& s, double angle_deg, Vec<uint8_t>& feat, Diag& d) {
  const size_t nn = s.node_xyz.size();
  Vec<Vec3> first(s.alloc());
  Vec<uint8_t> has(s.alloc());
  if (!feat.assign(nn, uint8_t(0)) || !first.resize(nn) || !has.assign(nn, uint8_t(0)))
    return d.fail(Status::out_of_memory, "out of memory");
  const double c = std::cos(angle_deg * M_PI / 180.0);
  // Two passes: a reference normal per node, then any quad normal far from it marks a feature;
  // a second reference (the farthest) would be more exact, this is enough for the corners of
  // boxes and for smooth surfaces.
  for (int pass = 0; pass < 2; ++pass)
    for (QuadId q : s.quad_nodes.ids()) {
      const Quad4& qd = s.quad_nodes[q];
      const Vec3 p0 = s.node_xyz[qd.n[0]], p1 = s.node_xyz[qd.n[1]], p2 = s.node_xyz[qd.n[2]],
                 p3 = s.node_xyz[qd.n[3]];
      Vec3 nrm = cross(sub(p2, p0), sub(p3, p1));
      const double l = norm(nrm);
      if (!(l > 0)) continue;
      nrm = mul(nrm, 1.0 / l);
      for (int i = 0; i < 4; ++i) {
        const uint32_t v = qd.n[i].idx();
        if (pass == 0) {
          if (!has[v]) {
            first[v] = nrm;
            has[v] = 1;
          }
        } else if (dot(first[v], nrm) < c) {
          feat[v] = 1;
        }
      }
    }
  return Status::ok;
}

// Relaxes the surface nodes of the region (not features) toward the mean of their surface edge
// neighbours, projected on the old surface; a move is kept only if the worst hex at the node does
// not get worse.
void relax_boundary(Stc& s, const OldSurface& old, const Vec<uint8_t>& region,
                    const Vec<uint8_t>& surf, const Vec<uint8_t>& feat, uint32_t iterations,
                    Alloc& a) {
  const size_t nn = s.node_xyz.size();
  // Node -> live hexes, and node -> surface neighbours for the region's surface nodes only.
  auto wanted = [&](uint32_t v) { return region[v] && surf[v] && !feat[v]; };
  NodeHexes hexes_at;
  hexes_at.set_alloc(a);
  Diag why;
  if (build_node_hexes(live_hexes(s), hexes_at, why) != Status::ok) return;
  Vec<uint32_t> nstart(a), nitems(a);
  if (!nstart.assign(nn + 1, 0u)) return;
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i)
      if (wanted(s.quad_nodes[q].n[i].idx())) nstart[s.quad_nodes[q].n[i].idx() + 1] += 2;
  for (size_t v = 0; v < nn; ++v) nstart[v + 1] += nstart[v];
  if (!nitems.resize(nstart[nn])) return;
  Vec<uint32_t> nc(a);
  if (!nc.copy_from(nstart)) return;
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i) {
      const uint32_t v = s.quad_nodes[q].n[i].idx();
      if (!wanted(v)) continue;
      nitems[nc[v]++] = s.quad_nodes[q].n[(i + 1) & 3].idx();
      nitems[nc[v]++] = s.quad_nodes[q].n[(i + 3) & 3].idx();
    }
  auto worst = [&](uint32_t v) {
    double mn = 2;
    for (HexId h : hexes_at.span(NodeId(v))) {
      Vec3 p[8];
      const Hex8& hx = s.hex_nodes[h];
      for (int i = 0; i < 8; ++i) p[i] = s.node_xyz[hx.n[i]];
      mn = std::fmin(mn, geom::hex_scaled_jacobian(p));
    }
    return mn;
  };
  for (uint32_t it = 0; it < iterations; ++it) {
    double moved = 0;
    for (uint32_t v = 0; v < nn; ++v) {
      if (!wanted(v) || nc[v] == nstart[v]) continue;
      Vec3 m{0, 0, 0};
      // Each neighbour appears twice (once per quad side); the mean is unaffected.
      for (uint32_t k = nstart[v]; k < nc[v]; ++k) m = add(m, s.node_xyz[NodeId(nitems[k])]);
      m = mul(m, 1.0 / double(nc[v] - nstart[v]));
      const Vec3 target = old.project(m, nullptr);
      const Vec3 keep = s.node_xyz[NodeId(v)];
      const double before = worst(v);
      s.node_xyz[NodeId(v)] = target;
      const double after = worst(v);
      if (after < before) s.node_xyz[NodeId(v)] = keep;
      else moved = std::fmax(moved, norm(sub(target, keep)));
    }
    if (moved < 1e-6 * old.scale) break;
  }
}

// Node placement after an edit: surface nodes back on the old surface, boundary relaxation, then
// smooth_mesh on the interior nodes of the region.
Status place_nodes(Stc& s, const OldSurface& old, const Vec<NodeId>& touched, const EditOptions& o,
                   EditReport& r, Diag& d) {
  Vec<uint8_t> surf(s.alloc()), feat(s.alloc()), region(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  STC_TRY(feature_nodes(s, o.feature_angle, feat, d));
  STC_TRY(region_of(s, touched, o.rings, region, d));
  for (NodeId v : s.node_xyz.ids())
    if (surf[v.idx()] && region[v.idx()] && !feat[v.idx()]) s.node_xyz[v] = old.project(s.node_xyz[v], nullptr);
  relax_boundary(s, old, region, surf, feat, o.boundary_relax_iterations, s.alloc());
  Mesh m(s.alloc());
  Vec<HexId> ids(s.alloc());
  STC_TRY(live_mesh(s, m, ids, d));
  Vec<uint8_t> fixed(s.alloc());
  if (!fixed.assign(s.node_xyz.size(), uint8_t(1))) return d.fail(Status::out_of_memory, "out of memory");
  uint32_t free_nodes = 0;
  for (NodeId v : s.node_xyz.ids())
    if (region[v.idx()] && !surf[v.idx()]) {
      fixed[v.idx()] = 0;
      ++free_nodes;
    }
  r.region_nodes = free_nodes;
  if (free_nodes) {
    geom::SmoothReport sr;
    STC_TRY(geom::smooth_mesh(m, fixed, o.smooth, sr, d));
    for (NodeId v : s.node_xyz.ids())
      if (!fixed[v.idx()]) s.node_xyz[v] = m.xyz[v];
  }
  return Status::ok;
}

void stats_before(const Stc& s, EditReport& r) {
  r.hexes_before = count_live_hexes(s);
  r.quads_before = static_cast<uint32_t>(s.quad_nodes.size());
  r.sheets_before = static_cast<uint32_t>(s.dual.num_sheets());
  r.loops_before = static_cast<uint32_t>(s.dual.num_loops());
  r.min_sj_before = min_sj_of(s, nullptr);
}

Status finish_edit(Stc& s, const OldSurface& old, const Vec<NodeId>& touched, const EditOptions& o,
                   EditReport& r, Diag& d) {
  if (o.remove_degree2) {
    Degree2Count dc;
    STC_TRY(count_degree2(s, dc, d));
    r.degree2_found = dc.two_cells;
    STC_TRY(remove_degree2(s, o.wedge, &r.degree2_found, &r.pillows, d));
    Degree2Count after;
    STC_TRY(count_degree2(s, after, d));
    r.degree2_removed = r.degree2_found - after.two_cells;
  }
  if (o.place_nodes) STC_TRY(place_nodes(s, old, touched, o, r, d));
  STC_TRY(build_dual(s, d));
  STC_TRY(check_stc(s, o.remove_degree2 ? uint32_t(kCheckStrict) : 0u, d));
  {
    // The checks hexcheck.py makes (check_stc accepts a node of surface valence two; a vertex
    // link by node pairs, as hexcheck builds it, cannot tell its two quads apart), and no
    // inverted hex.
    Mesh m(s.alloc());
    Vec<HexId> ids(s.alloc());
    STC_TRY(live_mesh(s, m, ids, d));
    geom::MeshCheckReport mr;
    STC_TRY(geom::check_hex_mesh(m, nullptr, mr, d));
    if (!mr.valid && (o.remove_degree2 || mr.first_failure != geom::MeshCheckFailure::hexes_share_2plus_faces))
      return d.fail(Status::invalid_stc, "the result is not a valid hex mesh: %s", mr.message);
    if (o.place_nodes && mr.quality.inverted)
      return d.fail(Status::degenerate_element,
                    "%zu hexes are inverted after node placement (worst: hex %u, scaled Jacobian %.3f)",
                    mr.quality.inverted,
                    mr.quality.worst_hex < ids.size() ? ids[mr.quality.worst_hex].idx() + 1 : 0u,
                    mr.quality.min);
  }
  r.hexes_after = count_live_hexes(s);
  r.quads_after = static_cast<uint32_t>(s.quad_nodes.size());
  r.sheets_after = static_cast<uint32_t>(s.dual.num_sheets());
  r.loops_after = static_cast<uint32_t>(s.dual.num_loops());
  r.min_sj_after = min_sj_of(s, &r.inverted_after);
  r.max_surface_distance = 0;
  Vec<uint8_t> surf(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  for (NodeId v : s.node_xyz.ids()) {
    if (!surf[v.idx()]) continue;
    double dist = 0;
    old.project(s.node_xyz[v], &dist);
    r.max_surface_distance = std::fmax(r.max_surface_distance, dist);
  }
  if (o.compact) STC_TRY(compact_stc(s, d));
  return Status::ok;
}

}  // namespace

Status coarsen(Stc& s, HalfFaceId side, const EditOptions& o, EditReport& r, Diag& d) {
  r = EditReport{};
  if (!s.dual_valid) STC_TRY(build_dual(s, d));
  if (!side.valid() || side.idx() >= s.link.size() || !alive(s, hex_of(side)) || s.link[side].is_open())
    return d.fail(Status::invalid_argument, "coarsen: hex %u face %u is not a face of the mesh",
                  side.idx() / 6 + 1, side.idx() % 6 + 1);
  if (count_wedge_hexes(s))
    return d.fail(Status::invalid_argument, "coarsen: the mesh holds wedges; resolve them first");
  stats_before(s, r);
  OldSurface old(s.alloc());
  STC_TRY(old.build(s, d));
  StcSnapshot start(s.alloc());
  STC_TRY(start.save(s, d));
  Vec<NodeId> touched(s.alloc());
  Tracker tr;
  tr.host = &o.wedge;
  tr.rep = &r;
  tr.touched = &touched;
  WedgeOptions wo = o.wedge;
  wo.on_step = &Tracker::on_step;
  wo.user = &tr;
  EditOptions eo = o;
  eo.wedge = wo;
  const int first = o.diagonal < 0 ? 0 : o.diagonal, last = o.diagonal < 0 ? 1 : o.diagonal;
  Status st = Status::invalid_argument;
  char first_error[Diag::kCapacity] = "";
  for (int diag = first; diag <= last; ++diag) {
    EditReport keep = r;
    touched.clear();
    WedgeStep step;
    st = collapse_face(s, side, uint32_t(diag), wo, step, d);
    if (st == Status::ok) {
      ResolveReport rr;
      const bool two = step.op == WedgeOp::collapse_interior_face;
      const Wedge second = step.second;
      st = collapse_to_surface(s, step.next, wo, rr, d);
      // On a blind chord the first wedge comes round to the second and both go; otherwise the
      // second's hex and z face are as they were (the first went the other way).
      if (st == Status::ok && two && count_wedge_hexes(s)) {
        Wedge w2;
        st = describe_wedge(s, second.hex, second.z_face, w2, d);
        if (st == Status::ok) st = collapse_to_surface(s, w2, wo, rr, d);
      }
    }
    if (st == Status::ok) st = tr.failed ? d.fail(Status::out_of_memory, "out of memory") : Status::ok;
    if (st == Status::ok) st = finish_edit(s, old, touched, eo, r, d);
    if (st == Status::ok) {
      r.diagonal = uint32_t(diag);
      return Status::ok;
    }
    if (!first_error[0]) snprintf(first_error, sizeof first_error, "%s", d.message());
    Diag scratch;
    if (start.restore(s, scratch) != Status::ok)
      return d.fail(Status::out_of_memory, "coarsen failed and restoring failed: %s", scratch.message());
    r = keep;
  }
  if (last > first) d.fail(st, "coarsen: neither diagonal of hex %u face %u collapses: %s",
                           side.idx() / 6 + 1, side.idx() % 6 + 1, first_error);
  return st;
}

Status refine(Stc& s, NodeId n1, NodeId n2, NodeId n3, const EditOptions& o, EditReport& r,
              Diag& d) {
  r = EditReport{};
  if (!s.dual_valid) STC_TRY(build_dual(s, d));
  if (count_wedge_hexes(s))
    return d.fail(Status::invalid_argument, "refine: the mesh holds wedges; resolve them first");
  stats_before(s, r);
  OldSurface old(s.alloc());
  STC_TRY(old.build(s, d));
  StcSnapshot start(s.alloc());
  STC_TRY(start.save(s, d));
  Vec<NodeId> touched(s.alloc());
  Tracker tr;
  tr.host = &o.wedge;
  tr.rep = &r;
  tr.touched = &touched;
  WedgeOptions wo = o.wedge;
  wo.on_step = &Tracker::on_step;
  wo.user = &tr;
  EditOptions eo = o;
  eo.wedge = wo;
  WedgeStep step;
  Status st = open_edges(s, n1, n2, n3, o.policy, wo, step, d);
  ResolveReport rr;
  if (st == Status::ok) st = drive_to_surface(s, step.next, o.policy, 1, wo, rr, d);
  if (st == Status::ok) st = tr.failed ? d.fail(Status::out_of_memory, "out of memory") : Status::ok;
  if (st == Status::ok) st = finish_edit(s, old, touched, eo, r, d);
  if (st == Status::ok) return Status::ok;
  if (st == Status::wedge_stuck) {
    r.stuck_hex = rr.last.hex;
    r.stuck_apex = rr.last.apex.valid() ? rr.last.apex : n2;
    r.stuck_step = rr.steps;
    d.prefix("refine: nothing changed: after %u drive step%s, ", rr.steps, rr.steps == 1 ? "" : "s");
  }
  Diag scratch;
  if (start.restore(s, scratch) != Status::ok)
    return d.fail(Status::out_of_memory, "refine failed and restoring failed: %s", scratch.message());
  return st;
}

Status face_from_exodus(const Stc& s, uint32_t elem, uint32_t side, HalfFaceId* out, Diag& d) {
  if (elem == 0 || elem > s.hex_nodes.size())
    return d.fail(Status::index_out_of_range, "element %u: the mesh has %zu hexes", elem, s.hex_nodes.size());
  if (side < 1 || side > 6) return d.fail(Status::index_out_of_range, "side %u: Exodus sides are 1..6", side);
  const HexId h(elem - 1);
  if (!alive(s, h)) return d.fail(Status::invalid_argument, "element %u is removed", elem);
  *out = half_face(h, hex::kExodusSideToFace[side]);
  return Status::ok;
}

Status compact_stc(Stc& s, Diag& d) {
  const uint32_t nh = static_cast<uint32_t>(s.hex_nodes.size());
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  Vec<uint32_t> hmap(s.alloc()), nmap(s.alloc());
  if (!hmap.assign(nh, 0xffffffffu) || !nmap.assign(nn, 0xffffffffu))
    return d.fail(Status::out_of_memory, "out of memory compacting the STC");
  uint32_t nh2 = 0;
  for (uint32_t h = 0; h < nh; ++h)
    if (alive(s, HexId(h))) hmap[h] = nh2++;
  for (uint32_t h = 0; h < nh; ++h)
    if (hmap[h] != 0xffffffffu)
      for (int i = 0; i < 8; ++i) nmap[s.hex_nodes[HexId(h)].n[i].idx()] = 1;
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i) nmap[s.quad_nodes[q].n[i].idx()] = 1;
  uint32_t nn2 = 0;
  for (uint32_t v = 0; v < nn; ++v)
    if (nmap[v] != 0xffffffffu) nmap[v] = nn2++;
  // In place: new ids never exceed old ones, so walking upward never overwrites unread data.
  for (uint32_t v = 0; v < nn; ++v)
    if (nmap[v] != 0xffffffffu) s.node_xyz[NodeId(nmap[v])] = s.node_xyz[NodeId(v)];
  for (uint32_t h = 0; h < nh; ++h) {
    if (hmap[h] == 0xffffffffu) continue;
    const HexId to(hmap[h]);
    Hex8 hx = s.hex_nodes[HexId(h)];
    for (int i = 0; i < 8; ++i) hx.n[i] = NodeId(nmap[hx.n[i].idx()]);
    s.hex_nodes[to] = hx;
    s.hex_flags[to] = s.hex_flags[HexId(h)];
    s.hex_block[to] = s.hex_block[HexId(h)];
    for (uint32_t f = 0; f < 6; ++f) {
      Link l = s.link[half_face(HexId(h), f)];
      if (l.is_half_face()) l = Link::to(half_face(HexId(hmap[hex_of(l.half_face()).idx()]), local_face(l.half_face())));
      s.link[half_face(to, f)] = l;
    }
  }
  for (QuadId q : s.quad_nodes.ids()) {
    for (int i = 0; i < 4; ++i) s.quad_nodes[q].n[i] = NodeId(nmap[s.quad_nodes[q].n[i].idx()]);
    const HalfFaceId hf = s.quad_link[q];
    if (hf.valid()) s.quad_link[q] = half_face(HexId(hmap[hex_of(hf).idx()]), local_face(hf));
  }
  (void)s.node_xyz.resize(nn2);
  (void)s.hex_nodes.resize(nh2);
  (void)s.hex_flags.resize(nh2);
  (void)s.hex_block.resize(nh2);
  (void)s.link.resize(size_t(nh2) * 6);
  return build_dual(s, d);
}

Status stc_to_mesh(const Stc& s, const Mesh* blocks_from, Mesh& out, Diag& d) {
  out.clear();
  const uint32_t nn = static_cast<uint32_t>(s.node_xyz.size());
  Vec<uint32_t> nmap(s.alloc());
  if (!nmap.assign(nn, 0xffffffffu)) return d.fail(Status::out_of_memory, "out of memory");
  for (HexId h : s.hex_nodes.ids())
    if (alive(s, h))
      for (int i = 0; i < 8; ++i) nmap[s.hex_nodes[h].n[i].idx()] = 1;
  uint32_t next = 0;
  for (uint32_t v = 0; v < nn; ++v)
    if (nmap[v] != 0xffffffffu) {
      nmap[v] = next++;
      if (!out.xyz.push_back(s.node_xyz[NodeId(v)])) return d.fail(Status::out_of_memory, "out of memory");
    }
  // Blocks: those of the source mesh that hold hexes, in their order, then one for hexes of no
  // known block.
  const size_t nb = blocks_from ? blocks_from->blocks.size() : 0;
  int64_t max_id = 0;
  for (size_t b = 0; b < nb; ++b)
    if (blocks_from->blocks[b].exodus_id > max_id) max_id = blocks_from->blocks[b].exodus_id;
  for (size_t b = 0; b <= nb; ++b) {
    const bool rest = b == nb;
    if (!rest && blocks_from->blocks[b].kind != ElemKind::hex8) continue;
    const uint32_t first = static_cast<uint32_t>(out.hexes.size());
    for (HexId h : s.hex_nodes.ids()) {
      if (!alive(s, h)) continue;
      const BlockId blk = s.hex_block[h];
      const bool known = blk.valid() && blk.idx() < nb && blocks_from->blocks[blk.idx()].kind == ElemKind::hex8;
      if (rest ? known : (!known || blk.idx() != b)) continue;
      Hex8 hx = s.hex_nodes[h];
      for (int i = 0; i < 8; ++i) hx.n[i] = NodeId(nmap[hx.n[i].idx()]);
      if (!out.hexes.push_back(hx)) return d.fail(Status::out_of_memory, "out of memory");
    }
    const uint32_t count = static_cast<uint32_t>(out.hexes.size()) - first;
    if (!count) continue;
    BlockInfo bi{};
    if (!rest) {
      bi = blocks_from->blocks[b];
    } else {
      bi.exodus_id = max_id + 1;
      bi.kind = ElemKind::hex8;
      snprintf(bi.source_type, sizeof bi.source_type, "HEX8");
    }
    bi.first = first;
    bi.count = count;
    if (!out.blocks.push_back(bi)) return d.fail(Status::out_of_memory, "out of memory");
  }
  if (out.hexes.empty()) return d.fail(Status::empty_mesh, "the STC has no live hexes");
  return Status::ok;
}

}  // namespace stc
