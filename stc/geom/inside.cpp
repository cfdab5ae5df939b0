// InsideTest: ray parity over a closed quad surface's triangles, bucketed on an (x, y) grid.
#include "stc/geom/inside.h"

#include <cmath>

namespace stc {
namespace geom {

Status InsideTest::build(const Mesh& m, const uint32_t* quads, size_t nq, Diag& d) {
  const auto oom = [&]() { return d.fail(Status::out_of_memory, "out of memory (inside test of %zu quads)", nq); };
  tri_.clear();
  cell_first_.clear();
  cell_tris_.clear();
  if (nq == 0) return Status::ok;
  if (!tri_.reserve(2 * nq)) return oom();
  bool firstp = true;
  for (size_t k = 0; k < nq; ++k) {
    const Quad4& q = m.quads[QuadId(quads[k])];
    Vec3 p[4];
    for (int i = 0; i < 4; ++i) {
      p[i] = m.xyz[q.n[i]];
      if (firstp) {
        x0_ = x1_ = p[i].x;
        y0_ = y1_ = p[i].y;
        z0_ = z1_ = p[i].z;
        firstp = false;
      }
      x0_ = std::fmin(x0_, p[i].x), x1_ = std::fmax(x1_, p[i].x);
      y0_ = std::fmin(y0_, p[i].y), y1_ = std::fmax(y1_, p[i].y);
      z0_ = std::fmin(z0_, p[i].z), z1_ = std::fmax(z1_, p[i].z);
    }
    if (!tri_.push_back(Tri{p[0], p[1], p[2]}) || !tri_.push_back(Tri{p[0], p[2], p[3]})) return oom();
  }
  // About two triangles per cell on a surface spread over its box's (x, y) face.
  const double w = x1_ - x0_, h = y1_ - y0_;
  const double area = w * h > 0 ? w * h : 1;
  const double cell = std::sqrt(2.0 * area / double(tri_.size()));
  inv_ = cell > 0 ? 1.0 / cell : 1;
  nx_ = static_cast<uint32_t>(std::fmin(4096.0, std::floor(w * inv_) + 1));
  ny_ = static_cast<uint32_t>(std::fmin(4096.0, std::floor(h * inv_) + 1));
  const size_t ncells = size_t(nx_) * ny_;
  if (!cell_first_.assign(ncells + 1, 0u)) return oom();
  const auto cell_range = [&](const Tri& t, uint32_t* i0, uint32_t* i1, uint32_t* j0, uint32_t* j1) {
    const auto ci = [&](double x) {
      const double f = std::floor((x - x0_) * inv_);
      return static_cast<uint32_t>(f < 0 ? 0 : f >= nx_ ? nx_ - 1 : f);
    };
    const auto cj = [&](double y) {
      const double f = std::floor((y - y0_) * inv_);
      return static_cast<uint32_t>(f < 0 ? 0 : f >= ny_ ? ny_ - 1 : f);
    };
    *i0 = ci(std::fmin(t.a.x, std::fmin(t.b.x, t.c.x)));
    *i1 = ci(std::fmax(t.a.x, std::fmax(t.b.x, t.c.x)));
    *j0 = cj(std::fmin(t.a.y, std::fmin(t.b.y, t.c.y)));
    *j1 = cj(std::fmax(t.a.y, std::fmax(t.b.y, t.c.y)));
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (uint32_t t = 0; t < tri_.size(); ++t) {
      uint32_t i0, i1, j0, j1;
      cell_range(tri_[t], &i0, &i1, &j0, &j1);
      for (uint32_t j = j0; j <= j1; ++j)
        for (uint32_t i = i0; i <= i1; ++i) {
          const size_t k = size_t(j) * nx_ + i;
          if (pass == 0) ++cell_first_[k + 1];
          else cell_tris_[cell_first_[k]++] = t;
        }
    }
    if (pass == 0) {
      for (size_t k = 0; k < ncells; ++k) cell_first_[k + 1] += cell_first_[k];
      if (!cell_tris_.resize(cell_first_[ncells])) return oom();
    } else {
      // The fill pass advanced each start to the next cell's: shift them back.
      for (size_t k = ncells; k > 0; --k) cell_first_[k] = cell_first_[k - 1];
      cell_first_[0] = 0;
    }
  }
  return Status::ok;
}

bool InsideTest::inside(const Vec3& p) const {
  if (tri_.empty() || !(p.x >= x0_ && p.x <= x1_ && p.y >= y0_ && p.y <= y1_ && p.z >= z0_ && p.z <= z1_))
    return false;
  const uint32_t i = static_cast<uint32_t>(std::fmin(double(nx_ - 1), std::floor((p.x - x0_) * inv_)));
  const uint32_t j = static_cast<uint32_t>(std::fmin(double(ny_ - 1), std::floor((p.y - y0_) * inv_)));
  const size_t k = size_t(j) * nx_ + i;
  uint32_t crossings = 0;
  for (uint32_t s = cell_first_[k]; s < cell_first_[k + 1]; ++s) {
    const Tri& t = tri_[cell_tris_[s]];
    // Signs of p against the projected edges (b c, c a, a b): p is in the projection when all
    // three agree. On an edge's line the sign is the edge's direction's (up, or right when
    // level): the two triangles of a shared edge run it both ways, so one of them takes p.
    const double ax = t.a.x - p.x, ay = t.a.y - p.y, bx = t.b.x - p.x, by = t.b.y - p.y;
    const double cx = t.c.x - p.x, cy = t.c.y - p.y;
    const double wa = bx * cy - by * cx, wb = cx * ay - cy * ax, wc = ax * by - ay * bx;
    const auto sign = [](double w, double dx, double dy) {
      return w > 0 || (w == 0 && (dy > 0 || (dy == 0 && dx > 0)));
    };
    const bool sa = sign(wa, cx - bx, cy - by), sb = sign(wb, ax - cx, ay - cy);
    const bool sc = sign(wc, bx - ax, by - ay);
    if (sa != sb || sb != sc) continue;
    const double sum = wa + wb + wc;
    if (sum == 0) continue;  // a vertical triangle
    const double z = (wa * t.a.z + wb * t.b.z + wc * t.c.z) / sum;
    crossings += z > p.z;
  }
  return crossings & 1u;
}

}  // namespace geom
}  // namespace stc
