// Garanzha-style global untangling of hex corners (untangle.h): the regularised energy, its
// gradient, L-BFGS over all free nodes and the eps continuation.
#include "stc/geom/untangle.h"

#include <cmath>

#include "stc/core/hex_table.h"

namespace stc {
namespace geom {

namespace {

inline void cross3(const double* a, const double* b, double* o) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dot3(const double* a, const double* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2, written without cancellation for D < 0.
inline double chi(double D, double eps, double* r_out) {
  const double r = std::sqrt(eps * eps + D * D);
  *r_out = r;
  return D >= 0 ? 0.5 * (D + r) : 0.5 * eps * eps / (r - D);
}

struct Untangler {
  Mesh& m;
  const UntangleOptions& o;
  Vec<int32_t> var;       // node -> index of its free variable block, or -1
  Vec<uint32_t> hexes;    // hexes with a free node
  Vec<double> scale;      // their mean edge length at the start
  Vec<uint8_t> movable;   // per corner of those hexes: some node of its frame is free
  Vec<double> x;          // free node positions, 3 per node

  Untangler(Mesh& mesh, const UntangleOptions& opt)
      : m(mesh), o(opt), var(mesh.xyz.raw().alloc()), hexes(mesh.xyz.raw().alloc()),
        scale(mesh.xyz.raw().alloc()), movable(mesh.xyz.raw().alloc()), x(mesh.xyz.raw().alloc()) {}

  void point(NodeId v, const double* xs, double* p) const {
    const int32_t k = var[v.idx()];
    if (k >= 0) {
      p[0] = xs[3 * k], p[1] = xs[3 * k + 1], p[2] = xs[3 * k + 2];
    } else {
      const Vec3& q = m.xyz[v];
      p[0] = q.x, p[1] = q.y, p[2] = q.z;
    }
  }

  // Energy at xs (gradient into g when non-null), min det J and the count of corners with
  // det J <= 0 over the movable corners. Sums in a fixed order: bit-for-bit reproducible.
  double energy(const double* xs, double eps, double* g, double* min_det, size_t* inverted) const {
    if (g)
      for (size_t i = 0; i < x.size(); ++i) g[i] = 0;
    double E = 0, lo = INFINITY;
    size_t inv = 0;
    const double th = o.theta;
    for (size_t k = 0; k < hexes.size(); ++k) {
      const Hex8& h = m.hexes[HexId(hexes[k])];
      double P[8][3];
      for (int c = 0; c < 8; ++c) point(h.n[c], xs, P[c]);
      const double is = 1.0 / scale[k];
      for (int c = 0; c < 8; ++c) {
        if (!movable[8 * k + c]) continue;
        double e[3][3];
        for (int i = 0; i < 3; ++i) {
          const double* q = P[hex::kCornerNeighbours[c][i]];
          for (int j = 0; j < 3; ++j) e[i][j] = (q[j] - P[c][j]) * is;
        }
        double C[3][3];  // gradients of det: e1 x e2, e2 x e0, e0 x e1
        cross3(e[1], e[2], C[0]);
        cross3(e[2], e[0], C[1]);
        cross3(e[0], e[1], C[2]);
        const double D = dot3(C[2], e[2]);
        const double F = dot3(e[0], e[0]) + dot3(e[1], e[1]) + dot3(e[2], e[2]);
        lo = D < lo ? D : lo;
        inv += !(D > 0);
        double r;
        const double X = chi(D, eps, &r);
        const double X23 = std::cbrt(X * X);
        E += (1 - th) * F / X23 + th * (D * D + 1) / X;
        if (!g) continue;
        const double dX = X / r;  // dchi / dD
        const double fF = (1 - th) / X23;
        const double fD = -(2.0 / 3.0) * (1 - th) * F / (X23 * X) * dX +
                          th * (2 * D / X - (D * D + 1) * dX / (X * X));
        for (int i = 0; i < 3; ++i) {
          double ge[3];
          for (int j = 0; j < 3; ++j) ge[j] = (2 * fF * e[i][j] + fD * C[i][j]) * is;
          const int32_t vi = var[h.n[hex::kCornerNeighbours[c][i]].idx()];
          const int32_t vc = var[h.n[c].idx()];
          for (int j = 0; j < 3; ++j) {
            if (vi >= 0) g[3 * vi + j] += ge[j];
            if (vc >= 0) g[3 * vc + j] -= ge[j];
          }
        }
      }
    }
    *min_det = hexes.empty() ? 1.0 : lo;
    *inverted = inv;
    return E;
  }
};

}  // namespace

Status untangle_mesh(Mesh& m, const Vec<uint8_t>& fixed, const UntangleOptions& o,
                     UntangleReport& r, Diag& d) {
  r = UntangleReport();
  if (fixed.size() != m.xyz.size())
    return d.fail(Status::invalid_argument, "fixed has %zu entries for %zu nodes", fixed.size(),
                  m.xyz.size());
  if (!(o.theta >= 0 && o.theta < 1) || !(o.eps_min > 0) || o.history == 0)
    return d.fail(Status::invalid_argument,
                  "untangling theta %g must be in [0, 1), eps_min %g > 0, history %u > 0", o.theta,
                  o.eps_min, o.history);
  Untangler u(m, o);
  const size_t nn = m.xyz.size();
  const auto oom = [&]() {
    return d.fail(Status::out_of_memory, "out of memory for the untangling of %zu hexes",
                  m.hexes.size());
  };
  if (!u.var.assign(nn, -1)) return oom();
  Vec<uint8_t> in_hex(m.xyz.raw().alloc());
  if (!in_hex.assign(nn, 0u)) return oom();
  for (HexId h : m.hexes.ids())
    for (int c = 0; c < 8; ++c) in_hex[m.hexes[h].n[c].idx()] = 1;
  int32_t nf = 0;
  for (size_t v = 0; v < nn; ++v)
    if (!fixed[v] && in_hex[v]) u.var[v] = nf++;
  r.free_nodes = static_cast<size_t>(nf);
  if (!nf) return Status::ok;
  static const int kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                    {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (HexId h : m.hexes.ids()) {
    const Hex8& e = m.hexes[h];
    bool any = false;
    for (int c = 0; c < 8; ++c) any |= u.var[e.n[c].idx()] >= 0;
    if (!any) continue;
    double sum = 0;
    for (const auto& ed : kEdges) {
      const Vec3 &p = m.xyz[e.n[ed[0]]], &q = m.xyz[e.n[ed[1]]];
      sum += std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) +
                       (p.z - q.z) * (p.z - q.z));
    }
    if (!(sum > 0)) continue;  // a hex with all nodes at one point has no scale: left out
    if (!u.hexes.push_back(h.idx()) || !u.scale.push_back(sum / 12)) return oom();
    for (int c = 0; c < 8; ++c) {
      bool mv = u.var[e.n[c].idx()] >= 0;
      for (int i = 0; i < 3; ++i) mv |= u.var[e.n[hex::kCornerNeighbours[c][i]].idx()] >= 0;
      if (!u.movable.push_back(mv ? 1 : 0)) return oom();
      r.corners += mv;
    }
  }
  // Inverted corners of hexes with no free node, or whose frame has no free node.
  for (HexId h : m.hexes.ids()) {
    Vec3 p[8];
    const Hex8& e = m.hexes[h];
    for (int c = 0; c < 8; ++c) p[c] = m.xyz[e.n[c]];
    for (int c = 0; c < 8; ++c) {
      bool mv = u.var[e.n[c].idx()] >= 0;
      for (int i = 0; i < 3; ++i) mv |= u.var[e.n[hex::kCornerNeighbours[c][i]].idx()] >= 0;
      if (mv) continue;
      double a[3][3], cr[3];
      for (int i = 0; i < 3; ++i) {
        const Vec3& q = p[hex::kCornerNeighbours[c][i]];
        a[i][0] = q.x - p[c].x, a[i][1] = q.y - p[c].y, a[i][2] = q.z - p[c].z;
      }
      cross3(a[0], a[1], cr);
      r.fixed_inverted += !(dot3(cr, a[2]) > 0);
    }
  }
  const size_t n = 3 * static_cast<size_t>(nf);
  Alloc& al = m.xyz.raw().alloc();
  Vec<double> g(al), xn(al), gn(al), dir(al), best(al), S(al), Y(al), rho(al), alpha(al);
  const uint32_t H = o.history;
  if (!u.x.resize(n) || !g.resize(n) || !xn.resize(n) || !gn.resize(n) || !dir.resize(n) ||
      !best.resize(n) || !S.resize(n * H) || !Y.resize(n * H) || !rho.resize(H) ||
      !alpha.resize(H))
    return oom();
  for (size_t v = 0; v < nn; ++v)
    if (u.var[v] >= 0) {
      const Vec3& p = m.xyz[NodeId(uint32_t(v))];
      double* q = &u.x[3 * size_t(u.var[v])];
      q[0] = p.x, q[1] = p.y, q[2] = p.z;
    }
  double mean_scale = 0;
  for (size_t k = 0; k < u.scale.size(); ++k) mean_scale += u.scale[k];
  mean_scale = u.scale.size() ? mean_scale / double(u.scale.size()) : 1.0;

  double min_det = 0;
  size_t inv = 0;
  (void)u.energy(u.x.data(), 1.0, nullptr, &min_det, &inv);
  r.min_det_before = min_det;
  r.inverted_before = inv;
  size_t best_inv = inv;
  double best_det = min_det;
  for (size_t i = 0; i < n; ++i) best[i] = u.x[i];
  // Garanzha's start: eps from the worst corner (tiny when nothing is badly inverted).
  double eps = std::sqrt(o.eps_min * o.eps_min + 0.04 * fmin(min_det, 0.0) * fmin(min_det, 0.0));
  const bool timed = o.limit && o.limit->set();
  for (uint32_t outer = 0; outer < o.outer_iterations && !r.timed_out; ++outer) {
    ++r.outer;
    double md = 0;
    size_t ni = 0;
    double E = u.energy(u.x.data(), eps, g.data(), &md, &ni);
    ++r.evaluations;
    const double E_prev = E;
    uint32_t hk = 0, hn = 0;  // next slot, pairs stored
    for (uint32_t it = 0; it < o.lbfgs_iterations; ++it) {
      if (timed && o.limit->reached() != TimeLimit::none) {
        r.timed_out = true;
        break;
      }
      double gmax = 0;
      for (size_t i = 0; i < n; ++i) gmax = fmax(gmax, fabs(g[i]));
      if (!(gmax * mean_scale > o.gtol)) break;
      // Two-loop recursion: dir = -H g.
      for (size_t i = 0; i < n; ++i) dir[i] = -g[i];
      for (uint32_t j = 0; j < hn; ++j) {
        const uint32_t s = (hk + H - 1 - j) % H;
        double a = 0;
        for (size_t i = 0; i < n; ++i) a += S[s * n + i] * dir[i];
        a *= rho[s];
        alpha[s] = a;
        for (size_t i = 0; i < n; ++i) dir[i] -= a * Y[s * n + i];
      }
      if (hn) {
        const uint32_t s = (hk + H - 1) % H;
        double sy = 0, yy = 0;
        for (size_t i = 0; i < n; ++i) sy += S[s * n + i] * Y[s * n + i], yy += Y[s * n + i] * Y[s * n + i];
        const double gamma = sy / yy;
        for (size_t i = 0; i < n; ++i) dir[i] *= gamma;
      } else {
        // First step: at most a tenth of the mean hex edge for the node with the largest slope.
        for (size_t i = 0; i < n; ++i) dir[i] *= 0.1 * mean_scale / gmax;
      }
      for (uint32_t j = hn; j-- > 0;) {
        const uint32_t s = (hk + H - 1 - j) % H;
        double b = 0;
        for (size_t i = 0; i < n; ++i) b += Y[s * n + i] * dir[i];
        b *= rho[s];
        for (size_t i = 0; i < n; ++i) dir[i] += S[s * n + i] * (alpha[s] - b);
      }
      double slope = 0;
      for (size_t i = 0; i < n; ++i) slope += g[i] * dir[i];
      if (!(slope < 0)) {  // not a descent direction: restart from the scaled gradient
        hn = 0;
        for (size_t i = 0; i < n; ++i) dir[i] = -g[i] * 0.1 * mean_scale / gmax;
        slope = 0;
        for (size_t i = 0; i < n; ++i) slope += g[i] * dir[i];
      }
      // No node moves more than one mean hex edge in a step.
      double dmax = 0;
      for (size_t i = 0; i < n; ++i) dmax = fmax(dmax, fabs(dir[i]));
      double step = dmax > mean_scale ? mean_scale / dmax : 1.0;
      bool ok = false;
      double En = 0;
      for (int ls = 0; ls < 40 && !ok; ++ls, step *= 0.5) {
        for (size_t i = 0; i < n; ++i) xn[i] = u.x[i] + step * dir[i];
        En = u.energy(xn.data(), eps, gn.data(), &md, &ni);
        ++r.evaluations;
        if (std::isfinite(En) && En <= E + 1e-4 * step * slope) ok = true;
      }
      if (!ok) break;
      step *= 2;  // the step taken
      double sy = 0;
      for (size_t i = 0; i < n; ++i) {
        S[hk * n + i] = xn[i] - u.x[i];
        Y[hk * n + i] = gn[i] - g[i];
        sy += S[hk * n + i] * Y[hk * n + i];
      }
      if (sy > 1e-300) {
        rho[hk] = 1.0 / sy;
        hk = (hk + 1) % H;
        hn = hn < H ? hn + 1 : H;
      }
      for (size_t i = 0; i < n; ++i) u.x[i] = xn[i], g[i] = gn[i];
      ++r.lbfgs_steps;
      const bool stalled = !(E - En > 1e-12 * fabs(E));
      E = En;
      if (stalled) break;
    }
    (void)u.energy(u.x.data(), eps, nullptr, &md, &ni);
    ++r.evaluations;
    if (ni < best_inv || (ni == best_inv && md > best_det)) {
      best_inv = ni;
      best_det = md;
      for (size_t i = 0; i < n; ++i) best[i] = u.x[i];
    }
    const double sigma = fmax(1.0 - E / E_prev, 0.1);
    double rr;
    const double mu = (1 - sigma) * chi(md, eps, &rr);
    eps = md < mu ? 2 * std::sqrt(mu * (mu - md)) : o.eps_min;
    if (!(eps > o.eps_min)) eps = o.eps_min;
    if (md > 0 && fabs(E_prev - E) <= 1e-6 * fabs(E)) break;
  }
  r.eps_last = eps;
  r.inverted_after = best_inv;
  r.min_det_after = best_det;
  for (size_t v = 0; v < nn; ++v)
    if (u.var[v] >= 0) {
      const double* q = &best[3 * size_t(u.var[v])];
      m.xyz[NodeId(uint32_t(v))] = Vec3{q[0], q[1], q[2]};
    }
  return Status::ok;
}

}  // namespace geom
}  // namespace stc
