// The boundary pillow of a finished STC (pillow_hexes on the whole volume) with its inner nodes
// placed along the vertex normals, and the corners the surface fixes.
#include "stc/geom/pillow.h"

#include <cmath>

#include "stc/core/hex_table.h"
#include "stc/geom/quality.h"

namespace stc {
namespace geom {
namespace {

inline bool alive(const Stc& s, HexId h) { return s.hex_flags[h] & kHexAlive; }

Status boundary_nodes(const Stc& s, Vec<uint8_t>& on, Diag& d) {
  if (!on.assign(s.node_xyz.size(), uint8_t(0))) return d.fail(Status::out_of_memory, "out of memory");
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    for (uint32_t f = 0; f < 6; ++f)
      if (s.link[half_face(h, f)].is_quad())
        for (int k = 0; k < 4; ++k) on[s.hex_nodes[h].n[hex::kFaceCorners[f][k]].idx()] = 1;
  }
  return Status::ok;
}

uint32_t boundary_faces(const Stc& s, HexId h) {
  uint32_t n = 0;
  for (uint32_t f = 0; f < 6; ++f) n += s.link[half_face(h, f)].is_quad();
  return n;
}

inline Vec3 sub(const Vec3& a, const Vec3& b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

// The inner copies of the pillow hexes [first, end): at depth x (the mean length of the outer
// node's edges on the top rings) along the mean unit normal of the top rings at the outer node,
// inward. The top ring (corners 4..7) of a pillow hex is the face it took over, facing out of
// the pillowed set; corner k is the inner copy of corner 4 + k.
Status place_layer(Stc& s, uint32_t first, double depth, Diag& d) {
  const size_t nn = s.node_xyz.size();
  Vec<Vec3> nsum(s.alloc());
  Vec<double> len(s.alloc());
  Vec<uint32_t> cnt(s.alloc());
  if (!nsum.assign(nn, Vec3{0, 0, 0}) || !len.assign(nn, 0.0) || !cnt.assign(nn, 0u))
    return d.fail(Status::out_of_memory, "out of memory placing a pillow layer");
  for (uint32_t i = first; i < s.hex_nodes.size(); ++i) {
    const Hex8& ph = s.hex_nodes[HexId(i)];
    Vec3 p[4];
    for (int k = 0; k < 4; ++k) p[k] = s.node_xyz[ph.n[4 + k]];
    const Vec3 c = cross(sub(p[2], p[0]), sub(p[3], p[1]));
    const double a = norm(c);
    for (int k = 0; k < 4; ++k) {
      const uint32_t v = ph.n[4 + k].idx();
      if (a > 0) nsum[v] = Vec3{nsum[v].x + c.x / a, nsum[v].y + c.y / a, nsum[v].z + c.z / a};
      len[v] += norm(sub(p[(k + 1) & 3], p[k])) + norm(sub(p[(k + 3) & 3], p[k]));
      cnt[v] += 2;
    }
  }
  for (uint32_t i = first; i < s.hex_nodes.size(); ++i) {
    const Hex8& ph = s.hex_nodes[HexId(i)];
    for (int k = 0; k < 4; ++k) {
      const uint32_t v = ph.n[4 + k].idx();
      const double l = norm(nsum[v]);
      if (!(l > 0) || cnt[v] == 0) continue;  // keep pillow_hexes' position
      const double t = depth * len[v] / cnt[v] / l;
      const Vec3 q = s.node_xyz[ph.n[4 + k]];
      s.node_xyz[ph.n[k]] = Vec3{q.x - t * nsum[v].x, q.y - t * nsum[v].y, q.z - t * nsum[v].z};
    }
  }
  return Status::ok;
}

}  // namespace

Status boundary_shape(const Stc& s, double threshold, BoundaryShape& out, Diag& d) {
  out = BoundaryShape{};
  Vec<uint8_t> on(s.alloc());
  STC_TRY(boundary_nodes(s, on, d));
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    ++out.hexes;
    out.two_boundary_faces += boundary_faces(s, h) >= 2;
    const Hex8& hx = s.hex_nodes[h];
    Vec3 p[8];
    for (int k = 0; k < 8; ++k) p[k] = s.node_xyz[hx.n[k]];
    bool bad = false;
    for (int c = 0; c < 8; ++c) {
      bool fixed = on[hx.n[c].idx()] != 0;
      for (int j = 0; j < 3 && fixed; ++j) fixed = on[hx.n[hex::kCornerNeighbours[c][j]].idx()] != 0;
      if (!fixed) continue;
      const double sj = corner_scaled_jacobian(p, c);
      if (sj < out.min_fixed_corner) out.min_fixed_corner = sj;
      bad |= sj < threshold;
    }
    out.fixed_bad += bad;
  }
  return Status::ok;
}

Status pillow_boundary(Stc& s, const BoundaryPillowOptions& o, const WedgeOptions& wo,
                       BoundaryPillowReport& r, Diag& d) {
  r = BoundaryPillowReport{};
  r.hexes_before = r.hexes_after = count_live_hexes(s);
  const uint32_t nn_start = static_cast<uint32_t>(s.node_xyz.size());
  double depth = o.depth;
  for (uint32_t layer = 0; layer < o.layers; ++layer) {
    Vec<HexId> set(s.alloc());
    for (HexId h : s.hex_nodes.ids()) {
      if (!alive(s, h)) continue;
      if (!set.push_back(h)) return d.fail(Status::out_of_memory, "out of memory");
    }
    if (set.empty()) break;
    const uint32_t first = static_cast<uint32_t>(s.hex_nodes.size());
    WedgeStep step;
    STC_TRY(pillow_hexes(s, set.data(), set.size(), wo, step, d));
    if (depth > 0) STC_TRY(place_layer(s, first, depth, d));
    depth *= 0.5;
    ++r.layers;
  }
  r.hexes_after = count_live_hexes(s);
  r.nodes_added = static_cast<uint32_t>(s.node_xyz.size()) - nn_start;
  return Status::ok;
}

}  // namespace geom
}  // namespace stc
