// Driving (paper Section 5): two surface edges opened into a face (a new wedge), a wedge driven one
// hex forward by splitting its apex along two faces that hold the blade edges and share an edge
// (Figure 13), the blade opened into a surface quad at the end, and the direction policies.
#include <cmath>
#include <cstdio>

#include "stc/check/check.h"
#include "stc/core/union_find.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace {

inline bool alive(const Stc& s, HexId h) { return s.hex_flags[h] & kHexAlive; }

// One face crossed by a walk around a mesh edge: near is the side the walk leaves, far the side
// it enters.
struct ChainFace {
  HalfFaceId near, far;
};
constexpr uint32_t kMaxChain = 64;
struct Chain {
  uint32_t n = 0;
  ChainFace f[kMaxChain];
};

enum WalkEnd { kEndQuad, kEndOpen, kEndStop, kEndBroken };

// Position j in hex::kFaceEdges[f] of the edge of hex h's face f on nodes {u, v}, or -1.
int face_edge_with(const Stc& s, HexId h, uint32_t f, NodeId u, NodeId v) {
  const Hex8& hx = s.hex_nodes[h];
  for (int j = 0; j < 4; ++j) {
    const int e = hex::kFaceEdges[f][j];
    const NodeId a = hx.n[hex::kEdgeCorners[e][0]], b = hx.n[hex::kEdgeCorners[e][1]];
    if ((a == u && b == v) || (a == v && b == u)) return j;
  }
  return -1;
}

uint32_t other_face_of_edge(int e, uint32_t f) {
  return hex::kEdgeFaces[e][0] == int(f) ? hex::kEdgeFaces[e][1] : hex::kEdgeFaces[e][0];
}

// Leaves hex h through its face f (holding edge {u, v}) and rotates around the edge through the
// links, recording each face crossed, until a surface quad or an open link is met or hex `stop`
// is entered.
WalkEnd walk_around(const Stc& s, HexId h, uint32_t f, NodeId u, NodeId v, HexId stop, Chain& c) {
  c.n = 0;
  for (uint32_t guard = 0; guard < kMaxChain; ++guard) {
    const HalfFaceId hf = half_face(h, f);
    const Link l = s.link[hf];
    if (l.is_quad()) return kEndQuad;
    if (l.is_open()) return kEndOpen;
    const HalfFaceId o = l.half_face();
    c.f[c.n++] = ChainFace{hf, o};
    const HexId h2 = hex_of(o);
    if (h2 == stop) return kEndStop;
    const uint32_t f2 = local_face(o);
    const int j = face_edge_with(s, h2, f2, u, v);
    if (j < 0) return kEndBroken;
    h = h2;
    f = other_face_of_edge(hex::kFaceEdges[f2][j], f2);
  }
  return kEndBroken;
}

// The corners of face hf's hex on that face, as nodes in the face's cyclic order.
void face_nodes(const Stc& s, HalfFaceId hf, NodeId out[4]) {
  const Hex8& hx = s.hex_nodes[hex_of(hf)];
  for (int k = 0; k < 4; ++k) out[k] = hx.n[hex::kFaceCorners[local_face(hf)][k]];
}

// For a face holding edge apex-end: the apex's other neighbour in the face (x) and the fourth
// node (far). False if the face does not have that shape.
bool face_shape(const Stc& s, HalfFaceId hf, NodeId apex, NodeId end, NodeId* x, NodeId* far) {
  NodeId n[4];
  face_nodes(s, hf, n);
  int k = -1, count = 0;
  for (int i = 0; i < 4; ++i)
    if (n[i] == apex) {
      k = i;
      ++count;
    }
  if (count != 1) return false;
  const NodeId prev = n[(k + 3) & 3], next = n[(k + 1) & 3];
  if (prev == end) *x = next;
  else if (next == end) *x = prev;
  else return false;
  *far = n[(k + 2) & 3];
  return *x != end && *far != apex;
}

// The hex corners at the node being split, and their grouping through linked faces.
struct Apex {
  explicit Apex(Alloc& a) : corner(a), parent(a), label(a) {}
  NodeId node;
  Vec<uint32_t> corner;  // 8 * hex + local corner
  Vec<uint32_t> parent, label;
};

Status gather_corners(const Stc& s, NodeId a, Apex& ax, Diag& d) {
  ax.node = a;
  ax.corner.clear();
  for (HexId h : s.hex_nodes.ids()) {
    if (!alive(s, h)) continue;
    for (uint32_t c = 0; c < 8; ++c)
      if (s.hex_nodes[h].n[c] == a && !ax.corner.push_back(h.idx() * 8 + c))
        return d.fail(Status::out_of_memory, "out of memory gathering the corners of node %u", a.idx() + 1);
  }
  if (!ax.parent.resize(ax.corner.size()) || !ax.label.resize(ax.corner.size()))
    return d.fail(Status::out_of_memory, "out of memory");
  return Status::ok;
}

int corner_index(const Apex& ax, HexId h, uint32_t c) {
  for (size_t i = 0; i < ax.corner.size(); ++i)
    if (ax.corner[i] == h.idx() * 8 + c) return int(i);
  return -1;
}

// The local corner of hf's hex on face hf holding node a (-1 if none).
int corner_on_face(const Stc& s, HalfFaceId hf, NodeId a) {
  const Hex8& hx = s.hex_nodes[hex_of(hf)];
  for (int k = 0; k < 4; ++k) {
    const int c = hex::kFaceCorners[local_face(hf)][k];
    if (hx.n[c] == a) return c;
  }
  return -1;
}

int side_corner_index(const Stc& s, const Apex& ax, HalfFaceId hf) {
  const int c = corner_on_face(s, hf, ax.node);
  return c < 0 ? -1 : corner_index(ax, hex_of(hf), uint32_t(c));
}

// Groups the corners at the apex through linked faces, except the faces in `cut` (either side
// given). Labels are 0..n-1 in order of first corner; returns n.
uint32_t components(const Stc& s, Apex& ax, const HalfFaceId* cut, int ncut) {
  const uint32_t n = static_cast<uint32_t>(ax.corner.size());
  uint32_t* p = ax.parent.data();
  for (uint32_t i = 0; i < n; ++i) p[i] = i;
  for (uint32_t i = 0; i < n; ++i) {
    const HexId h(ax.corner[i] / 8);
    const uint32_t c = ax.corner[i] % 8;
    for (uint32_t f = 0; f < 6; ++f) {
      if (hex::face_position(int(f), int(c)) < 0) continue;
      const HalfFaceId hf = half_face(h, f);
      const Link l = s.link[hf];
      if (!l.is_half_face()) continue;
      bool is_cut = false;
      for (int k = 0; k < ncut; ++k) is_cut |= cut[k] == hf || cut[k] == l.half_face();
      if (is_cut) continue;
      const int j = side_corner_index(s, ax, l.half_face());
      if (j < 0) continue;
      const uint32_t ra = uf_find(p, i), rb = uf_find(p, uint32_t(j));
      if (ra != rb) p[ra < rb ? rb : ra] = ra < rb ? ra : rb;
    }
  }
  uint32_t count = 0;
  for (uint32_t i = 0; i < n; ++i) ax.label[i] = 0xffffffffu;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t r = uf_find(p, i);
    if (ax.label[r] == 0xffffffffu) ax.label[r] = count++;
    ax.label[i] = ax.label[r];
  }
  return count;
}

Vec3 add(Vec3 a, Vec3 b) { return Vec3{a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 scale(Vec3 a, double t) { return Vec3{a.x * t, a.y * t, a.z * t}; }
Vec3 sub(Vec3 a, Vec3 b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }

// How far the two copies of a split node move toward their sides (a fraction of the distance to
// the mean centre of their hexes, or of their surface quads for a surface node). Later smoothing
// places them properly; this only puts each copy on its own side of the cut.
constexpr double kSplitShift = 0.35;

// Splits the apex: corners labelled `moved` (and the quad corners on their hex sides) get
// node `fresh`. Positions of both copies are set by kSplitShift.
void apply_split(Stc& s, const Apex& ax, uint32_t moved, NodeId fresh, bool on_surface) {
  const NodeId a = ax.node;
  const Vec3 p = s.node_xyz[a];
  Vec3 sum[2] = {{0, 0, 0}, {0, 0, 0}};
  double cnt[2] = {0, 0};
  // Quads first, while the hex corners still name the apex.
  for (QuadId q : s.quad_nodes.ids()) {
    Quad4& qd = s.quad_nodes[q];
    int k = -1;
    for (int i = 0; i < 4; ++i)
      if (qd.n[i] == a) k = i;
    if (k < 0) continue;
    const int j = side_corner_index(s, ax, s.quad_link[q]);
    const uint32_t side = (j >= 0 && ax.label[uint32_t(j)] == moved) ? 1u : 0u;
    if (on_surface) {
      Vec3 c{0, 0, 0};
      for (int i = 0; i < 4; ++i) c = add(c, s.node_xyz[qd.n[i]]);
      sum[side] = add(sum[side], scale(c, 0.25));
      cnt[side] += 1;
    }
    if (side) qd.n[k] = fresh;
  }
  for (size_t i = 0; i < ax.corner.size(); ++i) {
    const HexId h(ax.corner[i] / 8);
    const uint32_t side = ax.label[i] == moved ? 1u : 0u;
    if (!on_surface) {
      Vec3 c{0, 0, 0};
      for (int k = 0; k < 8; ++k) c = add(c, s.node_xyz[s.hex_nodes[h].n[k]]);
      sum[side] = add(sum[side], scale(c, 0.125));
      cnt[side] += 1;
    }
  }
  for (size_t i = 0; i < ax.corner.size(); ++i)
    if (ax.label[i] == moved) s.hex_nodes[HexId(ax.corner[i] / 8)].n[ax.corner[i] % 8] = fresh;
  for (int k = 0; k < 2; ++k) {
    const NodeId v = k ? fresh : a;
    if (cnt[k] > 0) s.node_xyz[v] = add(p, scale(sub(scale(sum[k], 1.0 / cnt[k]), p), kSplitShift));
    else s.node_xyz[v] = p;
  }
}

// Interior faces around a blade edge, ordered from the z0 side: for a wedge, from face a (c for
// blade 2) to b (d); for an opening, from the surface quad on the kept side.
struct Blade {
  NodeId apex, end;
  uint32_t n = 0;
  ChainFace f[kMaxChain];
  NodeId x[kMaxChain], far[kMaxChain];
  bool ok[kMaxChain];
};

void shape_blade(const Stc& s, Blade& b) {
  for (uint32_t i = 0; i < b.n; ++i) b.ok[i] = face_shape(s, b.f[i].near, b.apex, b.end, &b.x[i], &b.far[i]);
}

bool wedge_blade(const Stc& s, const Wedge& w, int which, Blade& b) {
  b.apex = w.apex;
  b.end = w.blade_end[which];
  b.n = 0;
  const uint32_t first = w.sides[which == 0 ? 0 : 2], last = w.sides[which == 0 ? 1 : 3];
  Chain c1;
  const WalkEnd e1 = walk_around(s, w.hex, first, b.apex, b.end, w.hex, c1);
  if (e1 == kEndStop) {
    if (c1.n < 2 || c1.f[c1.n - 1].far != half_face(w.hex, last)) return false;
    for (uint32_t i = 1; i + 1 < c1.n; ++i) b.f[b.n++] = c1.f[i];
  } else if (e1 == kEndQuad || e1 == kEndOpen) {
    Chain c2;
    const WalkEnd e2 = walk_around(s, w.hex, last, b.apex, b.end, w.hex, c2);
    if (e2 != kEndQuad && e2 != kEndOpen) return false;
    for (uint32_t i = 1; i < c1.n; ++i) b.f[b.n++] = c1.f[i];
    for (uint32_t i = c2.n; i > 1; --i) b.f[b.n++] = ChainFace{c2.f[i - 1].far, c2.f[i - 1].near};
  } else {
    return false;
  }
  shape_blade(s, b);
  return true;
}

// The surface quad with consecutive corners (u, v), or invalid.
QuadId quad_with(const Stc& s, NodeId u, NodeId v) {
  for (QuadId q : s.quad_nodes.ids()) {
    const Quad4& qd = s.quad_nodes[q];
    for (int i = 0; i < 4; ++i)
      if (qd.n[i] == u && qd.n[(i + 1) & 3] == v) return q;
  }
  return QuadId();
}

// Interior faces around surface edge {apex, end} from quad q (holding the edge) to the other.
bool surface_blade(const Stc& s, QuadId q, NodeId apex, NodeId end, Blade& b) {
  b.apex = apex;
  b.end = end;
  b.n = 0;
  const HalfFaceId hf = s.quad_link[q];
  if (!hf.valid()) return false;
  const int j = face_edge_with(s, hex_of(hf), local_face(hf), apex, end);
  if (j < 0) return false;
  Chain c;
  const uint32_t g = other_face_of_edge(hex::kFaceEdges[local_face(hf)][j], local_face(hf));
  if (walk_around(s, hex_of(hf), g, apex, end, HexId(), c) != kEndQuad) return false;
  for (uint32_t i = 0; i < c.n; ++i) b.f[b.n++] = c.f[i];
  shape_blade(s, b);
  return true;
}

// Straight: nearest the middle of both 2-cells. Left: the extreme toward the z2 side (the left
// seen along the wedge's travel, walking from blade end 1 to blade end 2); right: toward z0.
void rank(DriveCandidates& out) {
  constexpr double kEps = 1e-9;
  out.straight = out.left = out.right = -1;
  bool clean = false;
  for (uint32_t k = 0; k < out.count; ++k) clean |= !out.c[k].doublet;
  double best = 2;
  for (uint32_t k = 0; k < out.count; ++k) {
    if (clean && out.c[k].doublet) continue;
    const double dev = std::fabs(out.c[k].side - 0.5);
    if (dev < best - kEps) {
      best = dev;
      out.straight = int32_t(k);
    }
  }
  for (uint32_t k = 0; k < out.count; ++k) {
    const double sd = out.c[k].side;
    if (int32_t(k) == out.straight || (clean && out.c[k].doublet)) continue;
    if (sd > 0.5 + kEps && (out.left < 0 || sd > out.c[out.left].side + kEps)) out.left = int32_t(k);
    if (sd < 0.5 - kEps && (out.right < 0 || sd < out.c[out.right].side - kEps)) out.right = int32_t(k);
  }
  for (uint32_t k = 0; k < out.count; ++k)
    out.c[k].direction = int32_t(k) == out.straight ? DriveDirection::straight
                         : out.c[k].side > 0.5      ? DriveDirection::left
                                                    : DriveDirection::right;
}

// The pairs of faces (one around each blade edge) sharing an edge at the apex whose cutting
// splits the apex's corners into exactly two groups, with the two sides of each face apart, the
// corners `keep` (side-of-the-hex half-faces whose corner at the apex is meant) on one side and
// `other` on the other.
void pair_candidates(const Stc& s, const Blade& b1, const Blade& b2, Apex& ax,
                     const HalfFaceId* keep, int nkeep, const HalfFaceId* other, int nother,
                     DriveCandidates& out) {
  for (uint32_t i = 0; i < b1.n; ++i) {
    if (!b1.ok[i]) continue;
    for (uint32_t j = 0; j < b2.n; ++j) {
      if (!b2.ok[j] || b1.x[i] != b2.x[j]) continue;
      const NodeId x = b1.x[i];
      if (x == b1.end || x == b2.end || x == b1.apex) continue;
      const HalfFaceId cut[2] = {b1.f[i].near, b2.f[j].near};
      if (components(s, ax, cut, 2) != 2) continue;
      const int n1 = side_corner_index(s, ax, b1.f[i].near), f1 = side_corner_index(s, ax, b1.f[i].far);
      const int n2 = side_corner_index(s, ax, b2.f[j].near), f2 = side_corner_index(s, ax, b2.f[j].far);
      if (n1 < 0 || f1 < 0 || n2 < 0 || f2 < 0) continue;
      if (ax.label[n1] == ax.label[f1] || ax.label[n2] == ax.label[f2]) continue;
      bool fits = true;
      int lk = -1, lo = -1;
      for (int k = 0; k < nkeep && fits; ++k) {
        const int c = side_corner_index(s, ax, keep[k]);
        fits = c >= 0 && (lk < 0 || int(ax.label[c]) == lk);
        if (fits) lk = int(ax.label[c]);
      }
      for (int k = 0; k < nother && fits; ++k) {
        const int c = side_corner_index(s, ax, other[k]);
        fits = c >= 0 && (lo < 0 || int(ax.label[c]) == lo);
        if (fits) lo = int(ax.label[c]);
      }
      if (!fits || (lk >= 0 && lk == lo) || out.count >= kMaxDriveCandidates) continue;
      // The halves on each side: the new hex gets one face from each; two from one hex is a
      // doublet.
      const uint32_t keep_label = lk >= 0 ? uint32_t(lk) : ax.label[n1];
      const HexId k1 = hex_of(ax.label[n1] == keep_label ? b1.f[i].near : b1.f[i].far);
      const HexId m1 = hex_of(ax.label[n1] == keep_label ? b1.f[i].far : b1.f[i].near);
      const HexId k2 = hex_of(ax.label[n2] == keep_label ? b2.f[j].near : b2.f[j].far);
      const HexId m2 = hex_of(ax.label[n2] == keep_label ? b2.f[j].far : b2.f[j].near);
      DriveCandidate& c = out.c[out.count++];
      c.doublet = k1 == k2 || m1 == m2;
      c.f1 = b1.f[i].near;
      c.f2 = b2.f[j].near;
      c.new_apex = x;
      c.new_end[0] = b1.far[i];
      c.new_end[1] = b2.far[j];
      c.pos1 = uint16_t(i + 1);
      c.len1 = uint16_t(b1.n);
      c.pos2 = uint16_t(j + 1);
      c.len2 = uint16_t(b2.n);
      c.side = 0.5 * (double(c.pos1) / (c.len1 + 1) + double(c.pos2) / (c.len2 + 1));
    }
  }
  rank(out);
}

bool same_face_nodes(const Stc& s, HalfFaceId hf, const Quad4& t) {
  NodeId n[4];
  face_nodes(s, hf, n);
  for (int i = 0; i < 4; ++i) {
    bool found = false;
    for (int j = 0; j < 4; ++j) found |= n[i] == t.n[j];
    if (!found) return false;
  }
  return true;
}

// Which side of a cut face is on the kept (z0) side: the half-face whose hex corner at the apex
// has label `keep_label`.
void sides_of(const Stc& s, const Apex& ax, HalfFaceId near, uint32_t keep_label, HalfFaceId* keep,
              HalfFaceId* moved) {
  const HalfFaceId far = s.link[near].half_face();
  const int j = side_corner_index(s, ax, near);
  if (j >= 0 && ax.label[uint32_t(j)] == keep_label) {
    *keep = near;
    *moved = far;
  } else {
    *keep = far;
    *moved = near;
  }
}

// The new hex between the two halves of the cut: corners [y0, e1, y2, e2, x, f1, x, f2] (the
// base ring under the folded top z+, which is the next wedge's face z). Its bottom z- faces the
// old wedge's z (or the new surface quad); y- and x+ take the two halves of face 1, x- and y+
// those of face 2.
Status insert_hex(Stc& s, NodeId y0, NodeId e1, NodeId y2, NodeId e2, NodeId x, NodeId f1,
                  NodeId f2, BlockId block, HalfFaceId f1_keep, HalfFaceId f1_moved,
                  HalfFaceId f2_keep, HalfFaceId f2_moved, HexId* out, Diag& d) {
  Hex8 h;
  const NodeId n[8] = {y0, e1, y2, e2, x, f1, x, f2};
  for (int i = 0; i < 8; ++i) h.n[i] = n[i];
  STC_TRY(append_hex(s, h, block, uint8_t(kHexAlive | kHexWedge), out, d));
  link_sides(s, half_face(*out, 2), Link::to(f1_keep));
  link_sides(s, half_face(*out, 1), Link::to(f1_moved));
  link_sides(s, half_face(*out, 3), Link::to(f2_moved));
  link_sides(s, half_face(*out, 0), Link::to(f2_keep));
  return Status::ok;
}

Status stuck(Diag& d, const Wedge& w, const DriveCandidates& c, const char* why) {
  return d.fail(Status::wedge_stuck,
                "the wedge at hex %u (apex node %u, blade edges %u-%u and %u-%u) cannot be "
                "driven: %s (%u way%s to drive it%s%s%s)",
                w.hex.idx() + 1, w.apex.idx() + 1, w.apex.idx() + 1, w.blade_end[0].idx() + 1,
                w.apex.idx() + 1, w.blade_end[1].idx() + 1, why, c.count, c.count == 1 ? "" : "s",
                c.straight >= 0 ? ", straight" : "", c.left >= 0 ? ", left" : "",
                c.right >= 0 ? ", right" : "");
}

}  // namespace

const char* drive_direction_name(DriveDirection d) {
  switch (d) {
    case DriveDirection::straight: return "straight";
    case DriveDirection::left: return "left";
    case DriveDirection::right: return "right";
    case DriveDirection::open: return "open";
  }
  return "?";
}

Status drive_candidates(const Stc& s, const Wedge& w0, DriveCandidates& out, Diag& d) {
  out = DriveCandidates{};
  Wedge w;
  STC_TRY(describe_wedge(s, w0.hex, w0.z_face, w, d));
  uint8_t zc[4], yc[4];
  wedge_corners(w, zc, yc);
  Apex ax(s.alloc());
  STC_TRY(gather_corners(s, w.apex, ax, d));
  const int k0 = corner_index(ax, w.hex, zc[0]), k2 = corner_index(ax, w.hex, zc[2]);
  if (k0 < 0 || k2 < 0) return d.fail(Status::invalid_stc, "wedge hex %u lost its apex", w.hex.idx() + 1);
  // The blade on the surface: the apex is pinched (its corners already in two groups).
  if (components(s, ax, nullptr, 0) == 2 && ax.label[k0] != ax.label[k2]) {
    out.can_open = true;
    // Each copy of the apex keeps the surface quads of its side and gets the new quad: a side
    // with a single quad makes a node of surface valence two.
    uint32_t quads[2] = {0, 0};
    for (QuadId q : s.quad_nodes.ids())
      for (int i = 0; i < 4; ++i)
        if (s.quad_nodes[q].n[i] == w.apex) {
          const int j = side_corner_index(s, ax, s.quad_link[q]);
          if (j >= 0 && ax.label[uint32_t(j)] < 2) ++quads[ax.label[uint32_t(j)]];
        }
    out.open_doublet = quads[0] < 2 || quads[1] < 2;
  }
  Blade b1, b2;
  if (!wedge_blade(s, w, 0, b1) || !wedge_blade(s, w, 1, b2))
    return d.fail(Status::invalid_stc, "the 2-cells around the blade of the wedge at hex %u do not close up",
                  w.hex.idx() + 1);
  // The kept side is that of corner z0: its faces a and c; the other that of z2 (b and d).
  const HalfFaceId keep[1] = {half_face(w.hex, w.sides[0])};
  const HalfFaceId other[1] = {half_face(w.hex, w.sides[1])};
  pair_candidates(s, b1, b2, ax, keep, 1, other, 1, out);
  return Status::ok;
}

int32_t choose_drive(const Stc& s, const Wedge& w, const DriveCandidates& c, const DrivePolicy& p,
                     uint32_t step) {
  if (p.choose) {
    const int k = p.choose(p.user, s, w, c);
    return (k >= 0 && uint32_t(k) < c.count) ? k : -1;
  }
  for (size_t t = 0; t < p.num_targets; ++t)
    for (uint32_t k = 0; k < c.count; ++k)
      if ((!c.c[k].doublet || p.allow_doublets) &&
          (same_face_nodes(s, c.c[k].f1, p.targets[t]) || same_face_nodes(s, c.c[k].f2, p.targets[t])))
        return int32_t(k);
  const DriveDirection dir = (p.sequence && step < p.sequence_len) ? p.sequence[step] : p.direction;
  int32_t k = -1;
  switch (dir) {
    case DriveDirection::straight: k = c.straight; break;
    case DriveDirection::left: k = c.left; break;
    case DriveDirection::right: k = c.right; break;
    case DriveDirection::open: k = -1; break;
  }
  if (k >= 0 && c.c[k].doublet && !p.allow_doublets) return -1;
  return k;
}

Status open_edges(Stc& s, NodeId n1, NodeId n2, NodeId n3, const DrivePolicy& p,
                  const WedgeOptions& o, WedgeStep& step, Diag& d) {
  const size_t nn = s.node_xyz.size();
  if (!n1.valid() || !n2.valid() || !n3.valid() || n1.idx() >= nn || n2.idx() >= nn ||
      n3.idx() >= nn || n1 == n2 || n2 == n3 || n1 == n3)
    return d.fail(Status::invalid_argument, "open_edges: nodes %u, %u, %u are not three distinct nodes",
                  n1.idx() + 1, n2.idx() + 1, n3.idx() + 1);
  // The kept side of n2 holds the quads running n2 -> n1 and n3 -> n2.
  const QuadId q1 = quad_with(s, n2, n1), q1o = quad_with(s, n1, n2);
  const QuadId q2 = quad_with(s, n3, n2), q2o = quad_with(s, n2, n3);
  if (!q1.valid() || !q1o.valid())
    return d.fail(Status::invalid_argument, "open_edges: %u-%u is not an edge of two surface quads",
                  n2.idx() + 1, n1.idx() + 1);
  if (!q2.valid() || !q2o.valid())
    return d.fail(Status::invalid_argument, "open_edges: %u-%u is not an edge of two surface quads",
                  n2.idx() + 1, n3.idx() + 1);
  Blade b1, b2;
  if (!surface_blade(s, q1, n2, n1, b1) || !surface_blade(s, q2, n2, n3, b2))
    return d.fail(Status::invalid_stc, "open_edges: the hexes around the surface edges at node %u do not close up",
                  n2.idx() + 1);
  Apex ax(s.alloc());
  STC_TRY(gather_corners(s, n2, ax, d));
  // The split must put the quads n2->n1 and n3->n2 on one side and the other two on the other
  // (so that the new quad fits the surface).
  DriveCandidates ranked;
  const HalfFaceId kept_sides[2] = {s.quad_link[q1], s.quad_link[q2]};
  const HalfFaceId moved_sides[2] = {s.quad_link[q1o], s.quad_link[q2o]};
  pair_candidates(s, b1, b2, ax, kept_sides, 2, moved_sides, 2, ranked);
  // A virtual wedge stands for the surface edges in the messages and the host's callback.
  Wedge virt;
  virt.apex = n2;
  virt.blade_end[0] = n1;
  virt.blade_end[1] = n3;
  // The opening follows the host's callback or targets; otherwise it takes the central pair (a
  // surface edge where the surface is flat or convex has a single interior face, so there is
  // usually one pair and the direction policy is for the drives that follow).
  int32_t pick = ranked.straight;
  if (p.choose || p.num_targets) {
    DrivePolicy q = p;
    q.sequence = nullptr;
    q.sequence_len = 0;
    q.direction = DriveDirection::straight;
    pick = choose_drive(s, virt, ranked, q, 0);
  }
  if (pick < 0)
    return d.fail(Status::wedge_stuck,
                  "open_edges: the surface edges %u-%u and %u-%u cannot be opened: %s (%u pair%s "
                  "of interior faces sharing an interior edge%s%s%s)",
                  n2.idx() + 1, n1.idx() + 1, n2.idx() + 1, n3.idx() + 1,
                  ranked.count ? "none fits the policy" : "no pair of interior faces fits",
                  ranked.count, ranked.count == 1 ? "" : "s",
                  ranked.straight >= 0 ? ", straight" : "", ranked.left >= 0 ? ", left" : "",
                  ranked.right >= 0 ? ", right" : "");
  const DriveCandidate c = ranked.c[pick];
  const HalfFaceId cut[2] = {c.f1, c.f2};
  components(s, ax, cut, 2);
  const uint32_t keep = ax.label[side_corner_index(s, ax, s.quad_link[q1])];
  // Each copy of n2 keeps the surface quads of its side and gets the new quad; a side with one
  // quad (n1, n2, n3 on one quad) would leave two quads sharing two edges, a node of surface
  // valence two that no hex mesh check accepts and that nothing here could remove.
  uint32_t quads[2] = {0, 0};
  for (QuadId q : s.quad_nodes.ids())
    for (int i = 0; i < 4; ++i)
      if (s.quad_nodes[q].n[i] == n2) {
        const int j = side_corner_index(s, ax, s.quad_link[q]);
        if (j >= 0) ++quads[ax.label[uint32_t(j)] == keep ? 0 : 1];
      }
  if ((quads[0] < 2 || quads[1] < 2) && !p.allow_doublets)
    return d.fail(Status::invalid_argument,
                  "open_edges: opening %u-%u and %u-%u would leave node %u with two surface quads "
                  "sharing two edges (the edges are two sides of one surface quad)",
                  n2.idx() + 1, n1.idx() + 1, n2.idx() + 1, n3.idx() + 1, n2.idx() + 1);
  HalfFaceId f1k, f1m, f2k, f2m;
  sides_of(s, ax, c.f1, keep, &f1k, &f1m);
  sides_of(s, ax, c.f2, keep, &f2k, &f2m);
  begin_step(step, WedgeOp::open_edges);
  step.direction = c.direction;
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  NodeId y2;
  STC_TRY(append_node(s, s.node_xyz[n2], &y2, d));
  apply_split(s, ax, 1u - keep, y2, true);
  HexId nh;
  Status st = insert_hex(s, n2, n1, y2, n3, c.new_apex, c.new_end[0], c.new_end[1],
                         s.hex_block[hex_of(c.f1)], f1k, f1m, f2k, f2m, &nh, d);
  if (st == Status::ok) {
    Quad4 q;
    const NodeId qn[4] = {n2, n3, y2, n1};  // the new hex's z- face: corners 0, 3, 2, 1
    for (int i = 0; i < 4; ++i) q.n[i] = qn[i];
    st = append_quad(s, q, half_face(nh, 4), &step.quad, d);
  }
  if (st == Status::ok) st = describe_wedge(s, nh, 5, step.next, d);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  step.hex = nh;
  step.node_a = n2;
  step.node_b = y2;
  st = predict_loop_case(s, step.quad, 0, &step.loop_case, d);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  return finish_wedge_step(s, snap, o, step, d);
}

Status drive_wedge(Stc& s, const Wedge& w0, const DriveCandidate& c0, const WedgeOptions& o,
                   WedgeStep& step, Diag& d) {
  Wedge w;
  STC_TRY(describe_wedge(s, w0.hex, w0.z_face, w, d));
  DriveCandidates cands;
  STC_TRY(drive_candidates(s, w, cands, d));
  int32_t pick = -1;
  for (uint32_t k = 0; k < cands.count && pick < 0; ++k) {
    const DriveCandidate& c = cands.c[k];
    const bool same1 = c.f1 == c0.f1 || s.link[c.f1] == Link::to(c0.f1);
    const bool same2 = c.f2 == c0.f2 || s.link[c.f2] == Link::to(c0.f2);
    if (same1 && same2) pick = int32_t(k);
  }
  if (pick < 0)
    return d.fail(Status::invalid_argument,
                  "drive_wedge: half-faces %u and %u are not a way to drive the wedge at hex %u",
                  c0.f1.idx() + 1, c0.f2.idx() + 1, w.hex.idx() + 1);
  const DriveCandidate c = cands.c[pick];
  uint8_t zc[4], yc[4];
  wedge_corners(w, zc, yc);
  Apex ax(s.alloc());
  STC_TRY(gather_corners(s, w.apex, ax, d));
  const HalfFaceId cut[2] = {c.f1, c.f2};
  components(s, ax, cut, 2);
  const uint32_t keep = ax.label[corner_index(ax, w.hex, zc[0])];
  HalfFaceId f1k, f1m, f2k, f2m;
  sides_of(s, ax, c.f1, keep, &f1k, &f1m);
  sides_of(s, ax, c.f2, keep, &f2k, &f2m);
  Vec<uint8_t> surf(s.alloc());
  STC_TRY(surface_node_mask(s, surf, d));
  begin_step(step, WedgeOp::drive);
  step.direction = c.direction;
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  const NodeId a = w.apex;
  NodeId y2;
  STC_TRY(append_node(s, s.node_xyz[a], &y2, d));
  apply_split(s, ax, 1u - keep, y2, surf[a.idx()] != 0);
  HexId nh;
  Status st = insert_hex(s, a, w.blade_end[0], y2, w.blade_end[1], c.new_apex, c.new_end[0],
                         c.new_end[1], s.hex_block[w.hex], f1k, f1m, f2k, f2m, &nh, d);
  if (st == Status::ok) {
    link_sides(s, half_face(nh, 4), Link::to(half_face(w.hex, w.z_face)));
    s.hex_flags[w.hex] &= uint8_t(~kHexWedge);
    st = describe_wedge(s, nh, 5, step.next, d);
  }
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  step.hex = nh;
  step.node_a = a;
  step.node_b = y2;
  return finish_wedge_step(s, snap, o, step, d);
}

Status open_face(Stc& s, const Wedge& w0, const WedgeOptions& o, WedgeStep& step, Diag& d) {
  Wedge w;
  STC_TRY(describe_wedge(s, w0.hex, w0.z_face, w, d));
  uint8_t zc[4], yc[4];
  wedge_corners(w, zc, yc);
  Apex ax(s.alloc());
  STC_TRY(gather_corners(s, w.apex, ax, d));
  const int k0 = corner_index(ax, w.hex, zc[0]), k2 = corner_index(ax, w.hex, zc[2]);
  if (k0 < 0 || k2 < 0 || components(s, ax, nullptr, 0) != 2 || ax.label[k0] == ax.label[k2])
    return d.fail(Status::invalid_argument,
                  "open_face: the apex %u of the wedge at hex %u is not pinched on the surface",
                  w.apex.idx() + 1, w.hex.idx() + 1);
  begin_step(step, WedgeOp::open_face);
  step.direction = DriveDirection::open;
  step.resolved = true;
  StcSnapshot snap(s.alloc());
  STC_TRY(snap.save(s, d));
  NodeId y2;
  STC_TRY(append_node(s, s.node_xyz[w.apex], &y2, d));
  apply_split(s, ax, 1u - ax.label[k0], y2, true);
  s.hex_flags[w.hex] &= uint8_t(~kHexWedge);
  Quad4 q;
  for (int k = 0; k < 4; ++k) q.n[k] = s.hex_nodes[w.hex].n[hex::kFaceCorners[w.z_face][k]];
  Status st = append_quad(s, q, half_face(w.hex, w.z_face), &step.quad, d);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  step.hex = w.hex;
  step.node_a = w.apex;
  step.node_b = y2;
  // The loops of a state the opening broke (one running off the surface) undo it too.
  st = predict_loop_case(s, step.quad, w.z0 & 1u, &step.loop_case, d);
  if (st != Status::ok) {
    Diag scratch;
    (void)snap.restore(s, scratch);
    return st;
  }
  return finish_wedge_step(s, snap, o, step, d);
}

Status drive_to_surface(Stc& s, const Wedge& w, const DrivePolicy& p, uint32_t first_step,
                        const WedgeOptions& o, ResolveReport& r, Diag& d) {
  r = ResolveReport{};
  r.last = w;
  const uint32_t max_steps = o.max_steps ? o.max_steps : count_live_hexes(s) + 16;
  for (uint32_t i = 0; i < max_steps; ++i) {
    DriveCandidates c;
    STC_TRY(drive_candidates(s, r.last, c, d));
    WedgeStep step;
    step.index = first_step + i;
    const int32_t k = choose_drive(s, r.last, c, p, r.steps);
    // At the surface: open, unless that leaves a node of surface valence two and the policy can
    // drive on instead.
    if (c.can_open && c.open_doublet && !p.allow_doublets && k < 0)
      return stuck(d, r.last, c, "its blade reached the surface around a quad corner (opening it "
                                 "would leave a node of surface valence two) and no way on fits");
    if (c.can_open && (!c.open_doublet || p.allow_doublets || k < 0)) {
      STC_TRY(open_face(s, r.last, o, step, d));
      ++r.steps;
      r.last_case = step.loop_case;
      r.resolved = true;
      r.degree2_final = step.degree2;
      if (step.degree2 > r.degree2_max) r.degree2_max = step.degree2;
      return Status::ok;
    }
    if (k < 0) {
      bool doublets = c.count > 0;
      for (uint32_t j = 0; j < c.count; ++j) doublets &= c.c[j].doublet;
      return stuck(d, r.last, c,
                   c.count == 0  ? "no two faces share an edge and each hold a blade edge"
                   : doublets && !p.allow_doublets
                       ? "every way would make a degree-2 2-cell (the blade wraps a hex corner)"
                       : "no way fits the policy");
    }
    STC_TRY(drive_wedge(s, r.last, c.c[k], o, step, d));
    ++r.steps;
    ++r.hexes_delta;
    r.degree2_final = step.degree2;
    if (step.degree2 > r.degree2_max) r.degree2_max = step.degree2;
    r.last = step.next;
  }
  return d.fail(Status::limit_exceeded, "drive_to_surface: no surface after %u steps", max_steps);
}

}  // namespace stc
