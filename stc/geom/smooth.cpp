// Laplacian smoothing and the per-node Newton optimiser of the regularised inverse mean ratio of
// hex corners (see smooth.h for the objective and its safeguards).
#include "stc/geom/smooth.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "stc/core/clock.h"
#include "stc/core/hex_table.h"
#include "stc/dual/node_hexes.h"
#include "stc/geom/untangle.h"

namespace stc {
namespace geom {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The corners (c, i) whose neighbour i is corner j: moving corner j's node moves column i of
// corner c's frame. Every corner is a neighbour of exactly three corners.
struct Affected {
  uint8_t c[3], i[3];
};

void make_affected(Affected aff[8]) {
  uint8_t k[8] = {};
  for (int c = 0; c < 8; ++c)
    for (int i = 0; i < 3; ++i) {
      const int j = hex::kCornerNeighbours[c][i];
      aff[j].c[k[j]] = static_cast<uint8_t>(c);
      aff[j].i[k[j]] = static_cast<uint8_t>(i);
      ++k[j];
    }
}

// A corner frame depending on the free node x (in patch coordinates: origin at the node's
// position, unit = its mean edge length): A(x) = A0 + x s^T, where s = (-1,-1,-1) if the node is
// the corner and the unit vector e_role if it is the corner's neighbour `role`.
struct Tet {
  double c[3][3];  // columns of A0
  int8_t role;     // -1: the node is the corner; 0..2: the node is neighbour `role`
};

// A corner determinant as a function of one of its nodes: det(x) = d0 + b . x.
struct Affine {
  double d0;
  double b[3];
};

struct Eval {
  double f = 0;          // objective
  double g[3] = {};      // gradient
  double h[6] = {};      // Hessian xx, xy, xz, yy, yz, zz
  double min_sj = 0;     // min corner scaled Jacobian over the patch
  double min_det = 0;    // min corner determinant over the patch
  bool finite = true;    // false when delta = 0 and some corner has det <= 0
};

inline void cross(const double* a, const double* b, double* o) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Scaled Jacobian of the corner spanned by the rows of A (-1 when an edge has no length).
inline double corner_sj(const double A[3][3]) {
  double C[3];
  cross(A[0], A[1], C);
  const double det = dot(C, A[2]);
  const double nn = std::sqrt(dot(A[0], A[0]) * dot(A[1], A[1]) * dot(A[2], A[2]));
  return nn > 0 ? det / nn : -1.0;
}

// The next value of splitmix64 from state st, as a double in [-1, 1): the restarts' and the
// joint max-min's deterministic directions.
inline double splitmix_signed(uint64_t& st) {
  uint64_t z = (st += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return 2.0 * (double(z >> 11) * 0x1.0p-53) - 1.0;
}

// Min corner determinant of the patch at x = 0 (decides between untangling and optimising).
double min_det_at_origin(const Tet* tets, size_t n) {
  double lo = INFINITY;
  for (size_t t = 0; t < n; ++t) {
    double c[3];
    cross(tets[t].c[0], tets[t].c[1], c);
    const double det = dot(c, tets[t].c[2]);
    lo = det < lo ? det : lo;
  }
  return n ? lo : 1.0;
}

// Evaluates the patch objective at x; derivatives only with `derivs`, the min corner scaled
// Jacobian only with `want_sj` (it costs a square root per corner).
template <bool derivs, bool want_sj>
void evaluate_t(const Tet* tets, size_t n, const double x[3], double delta, uint32_t q, Eval& e) {
  e = Eval();
  e.min_sj = INFINITY;
  e.min_det = INFINITY;
  const double d2 = 4.0 * delta * delta;
  for (size_t t = 0; t < n; ++t) {
    const Tet& T = tets[t];
    double A[3][3];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) A[i][k] = T.c[i][k];
    if (T.role < 0) {
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) A[i][k] -= x[k];
    } else {
      for (int k = 0; k < 3; ++k) A[T.role][k] += x[k];
    }
    double C2[3];
    cross(A[0], A[1], C2);
    const double det = dot(C2, A[2]);
    const double q0 = dot(A[0], A[0]), q1 = dot(A[1], A[1]), q2 = dot(A[2], A[2]);
    e.min_det = det < e.min_det ? det : e.min_det;
    if (want_sj) {  // compile-time
      const double nn = std::sqrt(q0 * q1 * q2);
      const double sj = nn > 0 ? det / nn : -1.0;
      e.min_sj = sj < e.min_sj ? sj : e.min_sj;
    }
    const double fr = q0 + q1 + q2;
    double hv, hp, hpp;
    if (delta > 0) {
      const double r = std::sqrt(det * det + d2), ir = 1.0 / r;
      hv = 0.5 * (det + r);
      hp = hv * ir;
      hpp = 0.5 * d2 * ir * ir * ir;
    } else {
      if (!(det > 0)) {
        e.finite = false;
        continue;
      }
      hv = det;
      hp = 1.0;
      hpp = 0.0;
    }
    // g = eta^3 = |A|^6 / (27 h^2): no roots. phi = g^q = eta^(3q).
    const double ih = 1.0 / hv;
    const double g = fr * fr * fr * ih * ih * (1.0 / 27.0);
    double gq2 = 1.0, gq1 = 1.0;  // g^(q-2) (for q >= 2), g^(q-1)
    for (uint32_t k = 1; k < q; ++k) {
      gq2 = gq1;
      gq1 *= g;
    }
    e.f += gq1 * g;
    if (!derivs || !(fr > 0)) continue;  // derivs: compile-time
    // Derivatives of g in |A|^2 (f) and det (s), then the chain rule for g^q.
    const double ifr = 1.0 / fr;
    const double gf = 3.0 * g * ifr, gff = 6.0 * g * ifr * ifr;
    const double gs = -2.0 * g * hp * ih;
    const double gss = g * (6.0 * hp * hp * ih * ih - 2.0 * hpp * ih);
    const double gfs = -2.0 * gf * hp * ih;
    const double c1 = q * gq1;                              // d phi / dg
    const double c2 = q > 1 ? q * (q - 1.0) * gq2 : 0.0;   // d2 phi / dg2
    const double pf = c1 * gf, ps = c1 * gs;
    const double pff = c1 * gff + c2 * gf * gf;
    const double pss = c1 * gss + c2 * gs * gs;
    const double pfs = c1 * gfs + c2 * gf * gs;
    // a = A s (gradient of |A|^2 is 2a), b = cof(A) s (gradient of det A; constant in x).
    double a[3], b[3];
    if (T.role < 0) {
      double C0[3], C1[3];
      cross(A[1], A[2], C0);
      cross(A[2], A[0], C1);
      for (int k = 0; k < 3; ++k) {
        a[k] = -(A[0][k] + A[1][k] + A[2][k]);
        b[k] = -(C0[k] + C1[k] + C2[k]);
      }
    } else {
      const int r0 = T.role;
      for (int k = 0; k < 3; ++k) a[k] = A[r0][k];
      if (r0 == 2) {
        for (int k = 0; k < 3; ++k) b[k] = C2[k];
      } else {
        cross(A[(r0 + 1) % 3], A[(r0 + 2) % 3], b);
      }
    }
    const double ss = T.role < 0 ? 3.0 : 1.0;
    for (int k = 0; k < 3; ++k) e.g[k] += 2.0 * pf * a[k] + ps * b[k];
    int hi = 0;  // packed upper triangle
    for (int k = 0; k < 3; ++k)
      for (int l = k; l < 3; ++l, ++hi)
        e.h[hi] += (k == l ? 2.0 * pf * ss : 0.0) + 4.0 * pff * a[k] * a[l] +
                  2.0 * pfs * (a[k] * b[l] + b[k] * a[l]) + pss * b[k] * b[l];
  }
  if (n == 0) e.min_sj = e.min_det = 1.0;
}

// The flags are loop invariants: one instantiation each, so the per-corner loop has no tests.
void evaluate(const Tet* tets, size_t n, const double x[3], double delta, uint32_t q,
              bool derivs, bool want_sj, Eval& e) {
  if (derivs)
    want_sj ? evaluate_t<true, true>(tets, n, x, delta, q, e)
            : evaluate_t<true, false>(tets, n, x, delta, q, e);
  else
    want_sj ? evaluate_t<false, true>(tets, n, x, delta, q, e)
            : evaluate_t<false, false>(tets, n, x, delta, q, e);
}

// Solves (H + mu I) d = -g with the smallest mu (0 or growing) that makes the matrix positive
// definite, by Cholesky.
void newton_direction(const double h[6], const double g[3], double d[3]) {
  const double tr = fabs(h[0]) + fabs(h[3]) + fabs(h[5]);
  double mu = 0;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const double a00 = h[0] + mu, a01 = h[1], a02 = h[2], a11 = h[3] + mu, a12 = h[4],
                 a22 = h[5] + mu;
    const double l00s = a00;
    if (l00s > 0) {
      const double l00 = std::sqrt(l00s), l10 = a01 / l00, l20 = a02 / l00;
      const double l11s = a11 - l10 * l10;
      if (l11s > 0) {
        const double l11 = std::sqrt(l11s), l21 = (a12 - l20 * l10) / l11;
        const double l22s = a22 - l20 * l20 - l21 * l21;
        if (l22s > 1e-14 * (tr + mu)) {
          const double l22 = std::sqrt(l22s);
          const double y0 = -g[0] / l00, y1 = (-g[1] - l10 * y0) / l11,
                       y2 = (-g[2] - l20 * y0 - l21 * y1) / l22;
          d[2] = y2 / l22;
          d[1] = (y1 - l21 * d[2]) / l11;
          d[0] = (y0 - l10 * d[1] - l20 * d[2]) / l00;
          return;
        }
      }
    }
    mu = mu == 0 ? 1e-6 * (tr > 0 ? tr : 1.0) : mu * 10.0;
  }
  for (int k = 0; k < 3; ++k) d[k] = -g[k];
}

struct Smoother {
  Mesh& m;
  const Vec<uint8_t>& fixed;
  const SmoothOptions& o;
  NodeCorners inc;  // node -> its hex corners, ascending
  Vec<Tet> tets;
  Vec<Affine> dets;  // the patch's corner determinants as affine functions of the node
  Vec<uint32_t> nbrs;
  Affected aff[8];
  uint32_t qpow;  // the objective is eta^(3 qpow) in valid patches

  Smoother(Mesh& mesh, const Vec<uint8_t>& f, const SmoothOptions& opt)
      : m(mesh), fixed(f), o(opt), tets(mesh.xyz.raw().alloc()), dets(mesh.xyz.raw().alloc()),
        nbrs(mesh.xyz.raw().alloc()), qpow(opt.power / 3) {
    inc.set_alloc(mesh.xyz.raw().alloc());
    make_affected(aff);
  }

  bool sliding(uint32_t v) const { return fixed[v] == 2 && o.slide_surface; }
  bool free_node(uint32_t v) const {
    return (!fixed[v] || sliding(v)) && inc.row_size(NodeId(v)) > 0;
  }

  // The unit normal of the slide surface at v (v is on it).
  Vec3 slide_normal(uint32_t v) const {
    Vec3 n;
    (void)o.slide_surface->project(m.xyz[NodeId(v)], &n);
    return n;
  }
  static void tangential(const Vec3& n, double* x) {
    const double t = x[0] * n.x + x[1] * n.y + x[2] * n.z;
    x[0] -= t * n.x;
    x[1] -= t * n.y;
    x[2] -= t * n.z;
  }
  // The move x (in units of L) of a sliding node v, projected back onto the surface. False when
  // the projection lands within a twentieth of L of a surface quad's corner: the corners are
  // the input nodes, and a node on top of one is a degenerate mesh the objective may not see.
  bool onto_surface(uint32_t v, double L, double* x) const {
    const Vec3& p = m.xyz[NodeId(v)];
    double corner = 0;
    const Vec3 q =
        o.slide_surface->project(Vec3{p.x + L * x[0], p.y + L * x[1], p.z + L * x[2]}, nullptr, &corner);
    x[0] = (q.x - p.x) / L;
    x[1] = (q.y - p.y) / L;
    x[2] = (q.z - p.z) / L;
    return corner > 0.05 * L;
  }

  Status build(Diag& d) {
    STC_TRY(build_node_corners(hex_span(m), inc, d));
    const uint32_t max_inc = inc.max_row_size();
    if (!tets.reserve(4u * max_inc) || !dets.reserve(4u * max_inc) || !nbrs.reserve(3u * max_inc))
      return d.fail(Status::out_of_memory, "out of memory for a node patch of %u hex corners",
                    max_inc);
    return Status::ok;
  }

  const Vec3& P(uint32_t h, int c) const { return m.xyz[m.hexes[HexId(h)].n[c]]; }

  // Mean length of the edges at v (each counted once per hex corner).
  double edge_scale(uint32_t v) const {
    const Vec3& x = m.xyz[NodeId(v)];
    double sum = 0;
    uint32_t cnt = 0;
    for (CornerId k : inc.span(NodeId(v))) {
      const uint32_t h = hex_of(k).idx(), j = local_corner(k);
      for (int i = 0; i < 3; ++i) {
        const Vec3& q = P(h, hex::kCornerNeighbours[j][i]);
        sum += std::sqrt((q.x - x.x) * (q.x - x.x) + (q.y - x.y) * (q.y - x.y) +
                         (q.z - x.z) * (q.z - x.z));
        ++cnt;
      }
    }
    return cnt ? sum / cnt : 0.0;
  }

  // The 4 corner frames per incident hex that depend on v, in patch coordinates.
  void gather(uint32_t v, double L) {
    const Vec3 x0 = m.xyz[NodeId(v)];
    const double inv = 1.0 / L;
    auto rel = [&](const Vec3& p, double* o3) {
      o3[0] = (p.x - x0.x) * inv;
      o3[1] = (p.y - x0.y) * inv;
      o3[2] = (p.z - x0.z) * inv;
    };
    tets.clear();
    for (CornerId k : inc.span(NodeId(v))) {
      const uint32_t h = hex_of(k).idx(), j = local_corner(k);
      Tet t;
      t.role = -1;
      for (int i = 0; i < 3; ++i) rel(P(h, hex::kCornerNeighbours[j][i]), t.c[i]);
      (void)tets.push_back(t);  // capacity reserved in build()
      const Affected& af = aff[j];
      for (int a3 = 0; a3 < 3; ++a3) {
        const int c = af.c[a3], role = af.i[a3];
        double pc[3];
        rel(P(h, c), pc);
        Tet u;
        u.role = static_cast<int8_t>(role);
        for (int i = 0; i < 3; ++i) {
          if (i == role) {
            for (int k3 = 0; k3 < 3; ++k3) u.c[i][k3] = -pc[k3];
          } else {
            double pn[3];
            rel(P(h, hex::kCornerNeighbours[c][i]), pn);
            for (int k3 = 0; k3 < 3; ++k3) u.c[i][k3] = pn[k3] - pc[k3];
          }
        }
        (void)tets.push_back(u);
      }
    }
  }

  // Moves every free node that does not slide within `rings` hex rings of an inverted hex by a
  // pseudo-random offset of up to `amplitude` times its mean edge length per coordinate
  // (splitmix64 of the restart and the node index: the same offsets every run).
  void shake(uint32_t restart, double amplitude, uint32_t rings) {
    const uint32_t nn = static_cast<uint32_t>(m.xyz.size());
    Vec<uint8_t> near(m.xyz.raw().alloc());
    size_t inverted = 0;
    if (!mark_near(near, rings, [](double sj) { return sj <= 0; }, &inverted))
      return;  // no memory: no restart, not an error
    for (uint32_t v = 0; v < nn; ++v) {
      if (!near[v] || !free_node(v) || sliding(v)) continue;
      const double L = edge_scale(v);
      if (!(L > 0)) continue;
      uint64_t st = (uint64_t(restart) << 32) ^ v;
      double x[3];
      for (int k = 0; k < 3; ++k) x[k] = amplitude * splitmix_signed(st);
      place(v, L, x);
    }
  }

  // mark[v] = 1 for the nodes of the hexes whose scaled Jacobian satisfies bad, and of `rings`
  // rings of hexes around them, else 0; *nbad counts those hexes. False when mark cannot be
  // sized (no memory).
  template <class Bad>
  bool mark_near(Vec<uint8_t>& mark, uint32_t rings, Bad bad, size_t* nbad) const {
    const uint32_t nn = static_cast<uint32_t>(m.xyz.size());
    *nbad = 0;
    if (!mark.assign(nn, 0u)) return false;
    for (HexId h : m.hexes.ids()) {
      Vec3 p[8];
      hex_points(m, h, p);
      if (!bad(hex_scaled_jacobian(p))) continue;
      ++*nbad;
      for (int c = 0; c < 8; ++c) mark[m.hexes[h].n[c].idx()] = 1;
    }
    for (uint32_t ring = 0; ring < rings; ++ring) {
      for (HexId h : m.hexes.ids()) {
        bool any = false;
        for (int c = 0; c < 8; ++c) any |= mark[m.hexes[h].n[c].idx()] == 1;
        if (any)
          for (int c = 0; c < 8; ++c)
            if (!mark[m.hexes[h].n[c].idx()]) mark[m.hexes[h].n[c].idx()] = 2;
      }
      for (uint32_t v = 0; v < nn; ++v) mark[v] = mark[v] ? 1 : 0;
    }
    return true;
  }

  void place(uint32_t v, double L, const double x[3]) {
    Vec3& p = m.xyz[NodeId(v)];
    p = Vec3{p.x + L * x[0], p.y + L * x[1], p.z + L * x[2]};
  }

  // One Gauss-Seidel Laplacian sweep; returns the largest relative move.
  double laplacian_sweep() {
    double worst = 0;
    const uint32_t nn = static_cast<uint32_t>(m.xyz.size());
    for (uint32_t v = 0; v < nn; ++v) {
      if (!free_node(v) || sliding(v)) continue;  // sliding nodes: placed on their surface
      nbrs.clear();
      for (CornerId k : inc.span(NodeId(v))) {
        const uint32_t h = hex_of(k).idx(), j = local_corner(k);
        for (int i = 0; i < 3; ++i)
          (void)nbrs.push_back(m.hexes[HexId(h)].n[hex::kCornerNeighbours[j][i]].idx());
      }
      std::sort(nbrs.begin(), nbrs.end());
      const size_t nu = static_cast<size_t>(std::unique(nbrs.begin(), nbrs.end()) - nbrs.begin());
      double c[3] = {0, 0, 0};
      for (size_t i = 0; i < nu; ++i) {
        const Vec3& q = m.xyz[NodeId(nbrs[i])];
        c[0] += q.x;
        c[1] += q.y;
        c[2] += q.z;
      }
      const Vec3 p = m.xyz[NodeId(v)];
      const double L = edge_scale(v);
      if (!(L > 0)) continue;
      double x[3] = {(c[0] / nu - p.x) / L, (c[1] / nu - p.y) / L, (c[2] / nu - p.z) / L};
      if (o.laplacian_guarded) {
        gather(v, L);
        Eval e0, e1;
        const double zero[3] = {0, 0, 0};
        evaluate(tets.data(), tets.size(), zero, 0.0, qpow, false, true, e0);
        evaluate(tets.data(), tets.size(), x, 0.0, qpow, false, true, e1);
        if (e1.min_sj < e0.min_sj) continue;
      }
      place(v, L, x);
      worst = fmax(worst, std::sqrt(dot(x, x)));
    }
    return worst;
  }

  // One untangling sweep (smooth.h: Knupp's sum_c max(0, beta - det_c), smoothed by mu = beta)
  // over the free nodes whose patch has a corner determinant below beta; returns the largest
  // relative move. det_c(x) = det_c(0) + b_c . x exactly, so each node is a small convex problem:
  // up to 8 safeguarded Newton steps, each at most one edge length.
  double untangle_sweep(double beta, size_t* moves, size_t* slide_moves) {
    double worst = 0;
    const uint32_t nn = static_cast<uint32_t>(m.xyz.size());
    const double mu2 = beta * beta;
    for (uint32_t v = 0; v < nn; ++v) {
      if (!free_node(v)) continue;
      const double L = edge_scale(v);
      if (!(L > 0)) continue;
      gather(v, L);
      const size_t nt = tets.size();
      if (!(min_det_at_origin(tets.data(), nt) < beta)) continue;
      dets.clear();
      for (size_t t = 0; t < nt; ++t) {
        const Tet& T = tets[t];
        double C0[3], C1[3], C2[3];
        cross(T.c[1], T.c[2], C0);
        cross(T.c[2], T.c[0], C1);
        cross(T.c[0], T.c[1], C2);
        Affine a;
        a.d0 = dot(C2, T.c[2]);
        const double* b = T.role == 0 ? C0 : T.role == 1 ? C1 : C2;
        for (int k = 0; k < 3; ++k) a.b[k] = T.role < 0 ? -(C0[k] + C1[k] + C2[k]) : b[k];
        (void)dets.push_back(a);  // capacity reserved in build()
      }
      auto value = [&](const double x[3]) {
        double f = 0;
        for (const Affine& a : dets) {
          const double t = beta - a.d0 - dot(a.b, x);
          f += 0.5 * (t + std::sqrt(t * t + mu2));
        }
        return f;
      };
      // Stop as soon as every corner reaches beta: beyond it the smoothed function still
      // falls a little, and following it would fling the node away.
      auto min_det = [&](const double x[3]) {
        double lo = INFINITY;
        for (const Affine& a : dets) lo = fmin(lo, a.d0 + dot(a.b, x));
        return lo;
      };
      double x[3] = {0, 0, 0};
      double f = value(x);
      const double f0 = f;
      const bool slides = sliding(v);
      const Vec3 nrm = slides ? slide_normal(v) : Vec3{0, 0, 0};
      for (int step = 0; step < 8 && min_det(x) < beta; ++step) {
        double g[3] = {0, 0, 0}, h[6] = {0, 0, 0, 0, 0, 0};
        for (const Affine& a : dets) {
          const double t = beta - a.d0 - dot(a.b, x);
          const double r = std::sqrt(t * t + mu2);
          const double p1 = 0.5 * (1.0 + t / r), p2 = 0.5 * mu2 / (r * r * r);
          int hi = 0;
          for (int k = 0; k < 3; ++k) {
            g[k] -= p1 * a.b[k];
            for (int l = k; l < 3; ++l, ++hi) h[hi] += p2 * a.b[k] * a.b[l];
          }
        }
        if (slides) tangential(nrm, g);
        const double gn = std::sqrt(dot(g, g));
        if (!(gn > 1e-12)) break;
        double dir[3];
        newton_direction(h, g, dir);
        if (slides) tangential(nrm, dir);
        double slope = dot(g, dir);
        if (!(slope < 0)) {
          for (int k = 0; k < 3; ++k) dir[k] = -g[k] / gn;
          slope = dot(g, dir);
        }
        const double dn = std::sqrt(dot(dir, dir));
        const double limit = 1.0 - std::sqrt(dot(x, x));  // at most one edge length in all
        if (!(limit > 1e-9)) break;
        double alpha = dn > limit ? limit / dn : 1.0;
        bool ok = false;
        double y[3];
        for (int ls = 0; ls < 30 && !ok; ++ls, alpha *= 0.5) {
          for (int k = 0; k < 3; ++k) y[k] = x[k] + alpha * dir[k];
          const double fy = value(y);
          if (fy <= f + 1e-4 * alpha * slope) {
            f = fy;
            ok = true;
          }
        }
        if (!ok) break;
        const double moved = std::sqrt((y[0] - x[0]) * (y[0] - x[0]) + (y[1] - x[1]) * (y[1] - x[1]) +
                                       (y[2] - x[2]) * (y[2] - x[2]));
        for (int k = 0; k < 3; ++k) x[k] = y[k];
        if (moved < 1e-6) break;
      }
      if (slides) {
        // Back onto the surface; shorter moves while the projected one gains nothing.
        bool ok = false;
        for (int k = 0; k < 10 && !ok; ++k) {
          double y[3] = {x[0], x[1], x[2]};
          if (onto_surface(v, L, y) && value(y) < f0) {
            for (int i = 0; i < 3; ++i) x[i] = y[i];
            ok = true;
          } else {
            for (int i = 0; i < 3; ++i) x[i] *= 0.5;
          }
        }
        if (!ok) continue;
      }
      const double moved = std::sqrt(dot(x, x));
      if (!(moved > 0)) continue;
      place(v, L, x);
      ++*moves;
      if (slides) ++*slide_moves;
      worst = fmax(worst, moved);
    }
    return worst;
  }

  // Min scaled Jacobian over the patch's corners at x, and whether a corner that is positive at
  // x = 0 (pos0[t]) is not positive at x.
  double star_min_sj(const double x[3], const uint8_t* pos0, bool* lost) const {
    double lo = INFINITY;
    *lost = false;
    for (size_t t = 0; t < tets.size(); ++t) {
      const Tet& T = tets[t];
      double A[3][3];
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) A[i][k] = T.c[i][k] + (T.role < 0 ? -x[k] : (i == T.role ? x[k] : 0.0));
      const double sj = corner_sj(A);
      if (pos0 && pos0[t] && !(sj > 0)) *lost = true;
      lo = sj < lo ? sj : lo;
    }
    return tets.empty() ? 1.0 : lo;
  }

  // One max-min sweep (smooth.h) over the nodes flagged in `cand`: each free node moves, by a
  // compass search over 14 directions (the axes and the cube diagonals, in the tangent plane for
  // sliding nodes) with a step halved from a quarter of its mean edge length, to raise the min
  // scaled Jacobian of the corners that depend on it. A move is taken only when that min rises
  // strictly and no corner that was positive becomes inverted: the mesh's min never decreases
  // and no hex becomes inverted. Returns the number of nodes moved.
  size_t maxmin_sweep(const Vec<uint8_t>& cand, Vec<uint8_t>& pos0, size_t* evals,
                      size_t budget, size_t* slide_moves) {
    static const double kDirs[14][3] = {
        {1, 0, 0},  {-1, 0, 0}, {0, 1, 0},   {0, -1, 0},  {0, 0, 1},   {0, 0, -1},  {1, 1, 1},
        {1, 1, -1}, {1, -1, 1}, {1, -1, -1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, 1}, {-1, -1, -1}};
    size_t moved_nodes = 0;
    const uint32_t nn = static_cast<uint32_t>(m.xyz.size());
    const double zero[3] = {0, 0, 0};
    for (uint32_t v = 0; v < nn; ++v) {
      if (*evals >= budget) break;
      if (!cand[v] || !free_node(v)) continue;
      const double L = edge_scale(v);
      if (!(L > 0)) continue;
      gather(v, L);
      if (!pos0.resize(tets.size())) return moved_nodes;  // no memory: no pass, not an error
      bool lost = false;
      // pos0 is filled by a first pass with no reference.
      double best = star_min_sj(zero, nullptr, &lost);
      for (size_t t = 0; t < tets.size(); ++t) pos0[t] = corner_sj(tets[t].c) > 0;
      const bool slides = sliding(v);
      double dirs[14][3];
      int nd = 0;
      const Vec3 nrm = slides ? slide_normal(v) : Vec3{0, 0, 0};
      for (int k = 0; k < 14; ++k) {
        double d3[3] = {kDirs[k][0], kDirs[k][1], kDirs[k][2]};
        if (slides) tangential(nrm, d3);
        const double len = std::sqrt(dot(d3, d3));
        if (!(len > 1e-6)) continue;
        for (int i = 0; i < 3; ++i) dirs[nd][i] = d3[i] / len;
        ++nd;
      }
      double x[3] = {0, 0, 0};
      double step = 0.25;
      for (int it = 0; it < 200 && step > 1e-5; ++it) {
        int pick = -1;
        double pick_val = best, y_pick[3] = {0, 0, 0};
        for (int k = 0; k < nd; ++k) {
          double y[3];
          for (int i = 0; i < 3; ++i) y[i] = x[i] + step * dirs[k][i];
          if (slides && !onto_surface(v, L, y)) continue;
          *evals += tets.size();
          const double val = star_min_sj(y, pos0.data(), &lost);
          if (!lost && val > pick_val) {
            pick = k;
            pick_val = val;
            for (int i = 0; i < 3; ++i) y_pick[i] = y[i];
          }
        }
        if (pick < 0) {
          step *= 0.5;
          continue;
        }
        best = pick_val;
        for (int i = 0; i < 3; ++i) x[i] = y_pick[i];
      }
      if (!(dot(x, x) > 0)) continue;
      place(v, L, x);
      ++moved_nodes;
      if (slides) ++*slide_moves;
    }
    return moved_nodes;
  }

  // Joint max-min on the free nodes of hex h (smooth.h): a search along deterministic
  // pseudo-random directions in the space of all their positions, to raise the min scaled
  // Jacobian over the corners of the hexes they are in. Where one node alone is stuck (its
  // worst corner balanced against another of its corners), moving several at once is not.
  // Same acceptance as maxmin_sweep. Returns whether the nodes moved; false also when out of
  // memory (no search, not an error).
  bool joint_maxmin(HexId h0, uint32_t seed, size_t* evals, size_t budget) {
    uint32_t R[8];
    double Ls[8];
    int nr = 0;
    for (int c = 0; c < 8; ++c) {
      const uint32_t v = m.hexes[h0].n[c].idx();
      if (!free_node(v) || sliding(v)) continue;
      const double L = edge_scale(v);
      if (!(L > 0)) continue;
      R[nr] = v;
      Ls[nr++] = L;
    }
    if (!nr) return false;
    Vec<uint32_t> hs(m.xyz.raw().alloc());
    for (int i = 0; i < nr; ++i)
      for (CornerId k : inc.span(NodeId(R[i])))
        if (!hs.push_back(hex_of(k).idx())) return false;
    std::sort(hs.begin(), hs.end());
    const size_t nh = static_cast<size_t>(std::unique(hs.begin(), hs.end()) - hs.begin());
    Vec<uint8_t> pos0(m.xyz.raw().alloc());
    if (!pos0.resize(nh * 8)) return false;
    const auto measure = [&](bool ref, bool* lost) {
      double lo = INFINITY;
      *lost = false;
      for (size_t i = 0; i < nh; ++i) {
        Vec3 p[8];
        hex_points(m, HexId(hs[i]), p);
        for (int c = 0; c < 8; ++c) {
          const double sj = corner_scaled_jacobian(p, c);
          if (ref) pos0[8 * i + c] = sj > 0;
          else if (pos0[8 * i + c] && !(sj > 0)) *lost = true;
          lo = fmin(lo, sj);
        }
      }
      return lo;
    };
    bool lost = false;
    double best = measure(true, &lost);
    Vec3 x0[8], xb[8];
    for (int i = 0; i < nr; ++i) x0[i] = xb[i] = m.xyz[NodeId(R[i])];
    double step = 0.1;
    uint64_t st = (uint64_t(seed) << 32) ^ h0.idx();
    bool moved = false;
    for (int it = 0; it < 400 && step > 1e-5 && *evals < budget; ++it) {
      bool improved = false;
      for (int k = 0; k < 24 && !improved; ++k) {
        double dir[8][3];
        for (int i = 0; i < nr; ++i)
          for (int j = 0; j < 3; ++j) dir[i][j] = splitmix_signed(st);
        for (int sg = -1; sg <= 1 && !improved; sg += 2) {
          for (int i = 0; i < nr; ++i) {
            const double a = sg * step * Ls[i];
            m.xyz[NodeId(R[i])] =
                Vec3{xb[i].x + a * dir[i][0], xb[i].y + a * dir[i][1], xb[i].z + a * dir[i][2]};
          }
          *evals += 8 * nh;
          const double val = measure(false, &lost);
          if (!lost && val > best) {
            best = val;
            for (int i = 0; i < nr; ++i) xb[i] = m.xyz[NodeId(R[i])];
            improved = moved = true;
          }
        }
      }
      if (!improved) step *= 0.5;
    }
    for (int i = 0; i < nr; ++i) m.xyz[NodeId(R[i])] = moved ? xb[i] : x0[i];
    return moved;
  }

  // One optimiser sweep over the active nodes; returns the largest relative move and counts
  // accepted moves and node visits. A node stays active while it or a node of one of its hexes
  // moves by more than the tolerance, so converged regions cost nothing in later sweeps.
  double optimise_sweep(Vec<uint8_t>& active, double floor_sj, size_t* moves, size_t* visits,
                        size_t* slide_moves) {
    double worst = 0;
    const uint32_t nn = static_cast<uint32_t>(m.xyz.size());
    const double zero[3] = {0, 0, 0};
    for (uint32_t v = 0; v < nn; ++v) {
      if (!active[v]) continue;
      active[v] = 0;
      ++*visits;
      const double L = edge_scale(v);
      if (!(L > 0)) continue;
      gather(v, L);
      const Tet* T = tets.data();
      const size_t nt = tets.size();
      const double det0 = min_det_at_origin(T, nt);
      const bool tangled = !(det0 > 0);
      // Tangled patches: a large eps smooths the objective strongly (delta >= eps), which is what
      // lets a badly tangled patch find its way out. Valid patches with a nearly flat corner: a
      // small one, so the objective is the true one except within eps of det = 0, where a barrier
      // Newton step would gain only a fraction of the det per sweep. Positivity is then enforced
      // by the acceptance test instead of by the barrier.
      const double eps = tangled ? o.untangle_epsilon : o.flat_epsilon;
      const double delta = det0 < eps ? std::sqrt(eps * (eps - det0)) : 0.0;
      const bool guard = !tangled && o.keep_min_quality;
      // Untangling uses eta^3 whatever the power: it only has to pull corners positive, and a
      // high power of the regularised eta of a badly inverted corner could overflow.
      const uint32_t qv = tangled ? 1u : qpow;
      Eval e0;
      evaluate(T, nt, zero, delta, qv, true, guard, e0);
      const bool slides = sliding(v);
      const Vec3 nrm = slides ? slide_normal(v) : Vec3{0, 0, 0};
      if (slides) tangential(nrm, e0.g);
      const double gn = std::sqrt(dot(e0.g, e0.g));
      // At a stationary point (e.g. a node of a uniform grid) there is nothing to gain.
      if (!(gn > 1e-12 * static_cast<double>(nt))) continue;
      double dir[3];
      newton_direction(e0.h, e0.g, dir);
      if (slides) tangential(nrm, dir);
      double slope = dot(e0.g, dir);
      if (!(slope < 0)) {
        for (int k = 0; k < 3; ++k) dir[k] = -e0.g[k] / gn;
        slope = dot(e0.g, dir);
      }
      // Never try to move more than one edge length at once.
      const double dn = std::sqrt(dot(dir, dir));
      double alpha = dn > 1.0 ? 1.0 / dn : 1.0;
      bool ok = false;
      double x[3];
      // Halve until accepted or until the move would be below a tenth of the tolerance.
      const double min_alpha = fmax(0.1 * o.tolerance, 1e-12) / fmax(dn, 1e-300);
      for (int ls = 0; ls < 40 && !ok && alpha >= min_alpha; ++ls, alpha *= 0.5) {
        for (int k = 0; k < 3; ++k) x[k] = alpha * dir[k];
        if (slides && !onto_surface(v, L, x)) continue;
        Eval e1;
        evaluate(T, nt, x, delta, qv, false, guard, e1);
        if (!e1.finite || !(e1.f <= e0.f + 1e-4 * alpha * slope)) continue;
        if (!tangled && !(e1.min_det > 0)) continue;
        if (guard && e1.min_sj < fmin(e0.min_sj, floor_sj)) continue;
        ok = true;
      }
      if (!ok) continue;
      place(v, L, x);
      ++*moves;
      if (slides) ++*slide_moves;
      const double moved = std::sqrt(dot(x, x));
      worst = fmax(worst, moved);
      if (moved > o.tolerance)
        for (CornerId k : inc.span(NodeId(v))) {
          const Hex8& hx = m.hexes[hex_of(k)];
          for (int c = 0; c < 8; ++c)
            if (free_node(hx.n[c].idx())) active[hx.n[c].idx()] = 1;
        }
    }
    return worst;
  }
};

Status check_input(const Mesh& m, const Vec<uint8_t>& fixed, Diag& d) {
  if (fixed.size() != m.xyz.size())
    return d.fail(Status::invalid_argument, "fixed has %zu entries for %zu nodes", fixed.size(),
                  m.xyz.size());
  if (m.hexes.size() > 0xffffffffu / 8u)
    return d.fail(Status::limit_exceeded, "%zu hexes: smoothing handles at most %u",
                  m.hexes.size(), 0xffffffffu / 8u);
  const size_t nn = m.xyz.size();
  for (HexId h : m.hexes.ids()) {
    const Hex8& e = m.hexes[h];
    for (int i = 0; i < 8; ++i) {
      if (!e.n[i].valid() || e.n[i].idx() >= nn)
        return d.fail(Status::index_out_of_range, "hex %u: node %d is %lld, outside 1..%zu",
                      h.idx() + 1, i + 1, e.n[i].valid() ? (long long)e.n[i].idx() + 1 : -1LL,
                      nn);
      for (int j = 0; j < i; ++j)
        if (e.n[j] == e.n[i])
          return d.fail(Status::repeated_node,
                        "hex %u repeats node %u (corners %d and %d): smoothing needs 8 distinct "
                        "nodes per hex",
                        h.idx() + 1, e.n[i].idx() + 1, j + 1, i + 1);
      const Vec3& p = m.xyz[e.n[i]];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return d.fail(Status::nonfinite_coordinate,
                      "node %u (of hex %u) has a non-finite coordinate (%g, %g, %g)",
                      e.n[i].idx() + 1, h.idx() + 1, p.x, p.y, p.z);
    }
  }
  return Status::ok;
}

}  // namespace

Status smooth_mesh(Mesh& m, const Vec<uint8_t>& fixed, const SmoothOptions& o, SmoothReport& r,
                   Diag& d) {
  const Clock::time_point t0 = Clock::now();
  r = SmoothReport();
  STC_TRY(check_input(m, fixed, d));
  if (!(o.max_seconds >= 0))
    return d.fail(Status::invalid_argument, "smoothing max_seconds %g must be >= 0", o.max_seconds);
  if (!(o.max_cpu_seconds >= 0))
    return d.fail(Status::invalid_argument, "smoothing max_cpu_seconds %g must be >= 0",
                  o.max_cpu_seconds);
  // SmoothOptions::max_seconds and max_cpu_seconds: every loop stops once one is past; the
  // call then fails.
  const TimeLimit limit(o.max_seconds, o.max_cpu_seconds);
  TimeLimit::Hit timed_out = TimeLimit::none;
  const auto over = [&]() {
    if (timed_out == TimeLimit::none && limit.set()) timed_out = limit.reached();
    return timed_out != TimeLimit::none;
  };
  if (!(o.tolerance >= 0) || !(o.untangle_epsilon > 0) || !(o.flat_epsilon >= 0))
    return d.fail(Status::invalid_argument,
                  "smoothing tolerance %g must be >= 0, untangle epsilon %g > 0, flat epsilon %g "
                  ">= 0",
                  o.tolerance, o.untangle_epsilon, o.flat_epsilon);
  if (o.untangle_iterations && !(o.untangle_beta > 0 && o.untangle_beta <= 1))
    return d.fail(Status::invalid_argument, "untangling beta %g must be in (0, 1]",
                  o.untangle_beta);
  if (o.power < 3 || o.power > 12 || o.power % 3 != 0)
    return d.fail(Status::invalid_argument, "smoothing power %u must be 3, 6, 9 or 12", o.power);
  mesh_quality(m, r.before);
  r.min_sj_before = r.before.min;
  r.inverted_before = r.before.inverted;

  Smoother s(m, fixed, o);
  STC_TRY(s.build(d));
  for (uint32_t v = 0; v < m.xyz.size(); ++v) {
    r.free_nodes += s.free_node(v);
    r.slide_nodes += s.free_node(v) && s.sliding(v);
  }

  // The best state so far (smooth.h): fewest inverted hexes, then the highest min.
  IdVec<NodeId, Vec3> best(m.xyz.raw().alloc());
  if (!best.copy_from(m.xyz))
    return d.fail(Status::out_of_memory, "out of memory for a copy of %zu node positions",
                  m.xyz.size());
  size_t best_inverted = r.before.inverted;
  double best_min = r.before.min;
  double best_mean = r.before.mean;
  uint8_t best_kept = 0;
  bool best_is_current = true;
  uint32_t best_updates = 0;
  // A state whose nodes left the input's bounding box grown by its diagonal on every side is
  // no candidate: the untangling function is scale-free per node, and sweep after sweep of
  // moves of up to an edge length can blow a patch up until the scaled Jacobians overflow (to
  // inf or NaN, which the counts of inverted hexes do not see).
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (NodeId v : m.xyz.ids()) {
    const Vec3& p = m.xyz[v];
    lo[0] = fmin(lo[0], p.x), lo[1] = fmin(lo[1], p.y), lo[2] = fmin(lo[2], p.z);
    hi[0] = fmax(hi[0], p.x), hi[1] = fmax(hi[1], p.y), hi[2] = fmax(hi[2], p.z);
  }
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  const auto contained = [&]() {
    for (NodeId v : m.xyz.ids()) {
      const Vec3& p = m.xyz[v];
      if (!(p.x >= lo[0] - diag && p.x <= hi[0] + diag && p.y >= lo[1] - diag &&
            p.y <= hi[1] + diag && p.z >= lo[2] - diag && p.z <= hi[2] + diag))
        return false;
    }
    return true;
  };
  const auto consider = [&](uint8_t stage, const QualityStats& q, bool strict = false) {
    if (!std::isfinite(q.mean) || !std::isfinite(q.min) || !contained()) {
      best_is_current = false;
      return true;
    }
    // Ties go to the later state (the optimiser improves more than the min), except in the
    // restarts (strict): a shaken state that ties, e.g. on a min fixed by the boundary, must
    // have a higher mean.
    if (q.inverted < best_inverted ||
        (q.inverted == best_inverted &&
         (strict ? q.min > best_min || (q.min == best_min && q.mean > best_mean)
                 : q.min >= best_min))) {
      best_inverted = q.inverted;
      best_min = q.min;
      best_mean = q.mean;
      best_kept = stage;
      best_is_current = true;
      ++best_updates;
      return best.copy_from(m.xyz);
    }
    best_is_current = false;
    return true;
  };

  const Clock::time_point tl = Clock::now();
  for (uint32_t it = 0; it < o.laplacian_iterations && r.free_nodes && !over(); ++it) {
    ++r.laplacian_iterations;
    if (s.laplacian_sweep() <= o.tolerance) {
      r.laplacian_converged = true;
      break;
    }
  }
  r.laplacian_seconds = seconds_since(tl);
  if (r.laplacian_iterations) {
    QualityStats q;
    mesh_quality(m, q);
    if (!consider(1, q)) return d.fail(Status::out_of_memory, "out of memory for node positions");
  }

  Vec<uint8_t> active(m.xyz.raw().alloc());
  if (!active.resize(m.xyz.size()))
    return d.fail(Status::out_of_memory, "out of memory for the flags of %zu nodes", m.xyz.size());
  const auto optimise = [&]() {
    const Clock::time_point topt = Clock::now();
    for (uint32_t v = 0; v < m.xyz.size(); ++v) active[v] = s.free_node(v) ? 1 : 0;
    r.converged = false;
    for (uint32_t it = 0; it < o.max_iterations && r.free_nodes && !over(); ++it) {
      ++r.iterations;
      // The floor is the mesh's min scaled Jacobian at the start of the sweep: a move may lower
      // the min of its own patch, but never below the floor, so the mesh's min never decreases.
      double floor_sj = -INFINITY;
      if (o.keep_min_quality) {
        QualityStats qs;
        mesh_quality(m, qs);
        floor_sj = qs.min;
      }
      r.last_max_move =
          s.optimise_sweep(active, floor_sj, &r.moves, &r.node_visits, &r.slide_moves);
      if (r.last_max_move <= o.tolerance) {
        r.converged = true;
        break;
      }
    }
    if (!r.free_nodes) r.converged = true;
    r.optimise_seconds += seconds_since(topt);
  };
  optimise();
  mesh_quality(m, r.after);
  if (!consider(3, r.after)) return d.fail(Status::out_of_memory, "out of memory for node positions");

  // The global untangler (smooth.h) from the best state, then the optimiser from its result
  // when that is the best state. Sliding nodes are fixed for it.
  Vec<uint8_t> held(m.xyz.raw().alloc());
  uint32_t untangled_at = 0;  // best_updates after the last run: the same start gives the same end
  const auto untangle_globally = [&]() -> Status {
    if (!o.global_untangle || !r.free_nodes || !best_inverted || over()) return Status::ok;
    if (r.global_untangles && untangled_at == best_updates) return Status::ok;
    if (!best_is_current) (void)m.xyz.copy_from(best);
    if (held.empty()) {
      if (!held.resize(m.xyz.size()))
        return d.fail(Status::out_of_memory, "out of memory for the flags of %zu nodes", m.xyz.size());
      for (uint32_t v = 0; v < m.xyz.size(); ++v) held[v] = s.free_node(v) && !s.sliding(v) ? 0 : 1;
    }
    const Clock::time_point tg = Clock::now();
    UntangleReport ur;
    UntangleOptions uo = o.untangle;
    uo.limit = &limit;  // stopped by it, the call fails at the next check (over())
    STC_TRY(untangle_mesh(m, held, uo, ur, d));
    ++r.global_untangles;
    r.global_steps += ur.lbfgs_steps;
    r.global_fixed_inverted = ur.fixed_inverted;
    QualityStats q;
    mesh_quality(m, q);
    if (!consider(2, q)) return d.fail(Status::out_of_memory, "out of memory for node positions");
    r.global_seconds += seconds_since(tg);
    if (best_kept == 2 && best_is_current) {
      optimise();
      mesh_quality(m, r.after);
      if (!consider(4, r.after))
        return d.fail(Status::out_of_memory, "out of memory for node positions");
    }
    untangled_at = best_updates;
    return Status::ok;
  };
  STC_TRY(untangle_globally());

  // Inverted hexes left: rounds of untangling sweeps, then the optimiser once more from the
  // best sweep of the round. Each round starts from the best state so far with a fifth of the
  // previous round's beta (see smooth.h).
  if (o.untangle_iterations && r.free_nodes && best_inverted) {
    double beta = o.untangle_beta;
    for (uint32_t round = 0; round < o.untangle_rounds && best_inverted && !over(); ++round, beta /= 5) {
      if (!best_is_current) (void)m.xyz.copy_from(best);  // same size: no allocation
      const Clock::time_point tu = Clock::now();
      QualityStats q;
      q.inverted = best_inverted;  // of the state the sweeps start from
      for (uint32_t it = 0; it < o.untangle_iterations && q.inverted && !over(); ++it) {
        ++r.untangle_iterations;
        const double moved = s.untangle_sweep(beta, &r.untangle_moves, &r.slide_moves);
        mesh_quality(m, q);
        if (!consider(2, q)) return d.fail(Status::out_of_memory, "out of memory for node positions");
        if (moved <= o.tolerance) break;
      }
      r.untangle_seconds += seconds_since(tu);
      if (best_kept == 2) {
        // The optimiser goes on from the round's best untangling sweep.
        if (!best_is_current) (void)m.xyz.copy_from(best);
        optimise();
        mesh_quality(m, r.after);
        if (!consider(4, r.after))
          return d.fail(Status::out_of_memory, "out of memory for node positions");
      }
    }
  }
  // Restarts (smooth.h): the nodes near the inverted hexes of the best state are shaken, then
  // untangled and optimised again; any state better than the best is kept.
  for (uint32_t rs = 0; rs < o.untangle_restarts && o.untangle_iterations && r.free_nodes &&
                        best_inverted && !over();
       ++rs) {
    if (!best_is_current) (void)m.xyz.copy_from(best);
    ++r.restarts;
    const Clock::time_point tu = Clock::now();
    s.shake(rs, o.restart_amplitude, o.restart_rings);
    QualityStats q;
    mesh_quality(m, q);
    if (!consider(2, q, true)) return d.fail(Status::out_of_memory, "out of memory for node positions");
    double beta = o.untangle_beta;
    for (uint32_t round = 0; round < o.restart_rounds && q.inverted && !over(); ++round, beta /= 5) {
      for (uint32_t it = 0; it < o.untangle_iterations && q.inverted && !over(); ++it) {
        ++r.untangle_iterations;
        const double moved = s.untangle_sweep(beta, &r.untangle_moves, &r.slide_moves);
        mesh_quality(m, q);
        if (!consider(2, q, true)) return d.fail(Status::out_of_memory, "out of memory for node positions");
        if (moved <= o.tolerance) break;
      }
    }
    r.untangle_seconds += seconds_since(tu);
    optimise();
    mesh_quality(m, r.after);
    if (!consider(4, r.after, true)) return d.fail(Status::out_of_memory, "out of memory for node positions");
  }
  STC_TRY(untangle_globally());  // what the rounds and restarts left, if they changed the best
  // Local max-min (smooth.h) on the best state: the nodes of the hexes below maxmin_threshold
  // and their ring, one at a time. Its moves never lower the mesh's min nor invert a hex, so
  // the state replaces the best when strictly better and keeps the best's stage.
  if (o.maxmin_sweeps && r.free_nodes) {
    if (!best_is_current) (void)m.xyz.copy_from(best);
    const Clock::time_point tm = Clock::now();
    Vec<uint8_t> cand(m.xyz.raw().alloc()), pos0(m.xyz.raw().alloc());
    const double below = o.maxmin_threshold;
    if (pos0.reserve(4u * 64u)) {
      for (uint32_t sw = 0; sw < o.maxmin_sweeps && !over(); ++sw) {
        size_t any = 0;
        if (!s.mark_near(cand, o.maxmin_rings, [below](double sj) { return sj < below; }, &any) ||
            !any)
          break;
        ++r.maxmin_sweeps;
        if (r.maxmin_evals >= o.maxmin_budget) break;
        size_t moved = s.maxmin_sweep(cand, pos0, &r.maxmin_evals, o.maxmin_budget, &r.slide_moves);
        // Then the joint search on each hex still inverted or nearly flat.
        for (HexId h : m.hexes.ids()) {
          if (over()) break;
          Vec3 p[8];
          hex_points(m, h, p);
          if (hex_scaled_jacobian(p) < o.maxmin_joint_threshold)
            moved += s.joint_maxmin(h, sw, &r.maxmin_evals, o.maxmin_budget);
        }
        r.maxmin_moves += moved;
        if (!moved) break;
      }
    }
    QualityStats q;
    mesh_quality(m, q);
    const uint8_t stage = best_kept;
    if (!consider(stage, q, true)) return d.fail(Status::out_of_memory, "out of memory for node positions");
    r.maxmin_seconds = seconds_since(tm);
  }
  // The best state is the last one considered or an earlier one.
  if (!best_is_current) (void)m.xyz.copy_from(best);
  mesh_quality(m, r.after);
  r.kept = best_kept;
  r.min_sj_after = r.after.min;
  r.inverted_after = r.after.inverted;
  r.seconds = seconds_since(t0);
  if (timed_out != TimeLimit::none) {
    char what[64];
    return d.fail(Status::limit_exceeded,
                  "smoothing stopped at its %s",
                  limit.describe(timed_out, what, sizeof what));
  }
  return Status::ok;
}

}  // namespace geom
}  // namespace stc
