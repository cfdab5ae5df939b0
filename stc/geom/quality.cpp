// Scaled Jacobian, mean ratio and condition number of hex corners, and their statistics.
#include "stc/geom/quality.h"

#include <cmath>

#include "stc/core/hex_table.h"

namespace stc {
namespace geom {

namespace {

struct Frame {
  double e[3][3];  // e[i] = neighbour i - corner
};

inline Frame corner_frame(const Vec3 p[8], int c) {
  Frame f;
  for (int i = 0; i < 3; ++i) {
    const Vec3& q = p[hex::kCornerNeighbours[c][i]];
    f.e[i][0] = q.x - p[c].x;
    f.e[i][1] = q.y - p[c].y;
    f.e[i][2] = q.z - p[c].z;
  }
  return f;
}

// (e1 x e2) . e3, with the products in numpy's order (np.cross then einsum) so that the value
// matches hexcheck.py bit for bit on the same coordinates.
inline double triple(const Frame& f) {
  const double* a = f.e[0];
  const double* b = f.e[1];
  const double* c = f.e[2];
  const double x = a[1] * b[2] - a[2] * b[1];
  const double y = a[2] * b[0] - a[0] * b[2];
  const double z = a[0] * b[1] - a[1] * b[0];
  return x * c[0] + y * c[1] + z * c[2];
}

inline double norm(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

inline double frob2(const Frame& f) {
  double s = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) s += f.e[i][k] * f.e[i][k];
  return s;
}

}  // namespace

double corner_scaled_jacobian(const Vec3 p[8], int corner) {
  const Frame f = corner_frame(p, corner);
  const double det = triple(f);
  const double n = norm(f.e[0]) * norm(f.e[1]) * norm(f.e[2]);
  return n > 0 ? det / n : -1.0;
}

double hex_scaled_jacobian(const Vec3 p[8]) {
  double worst = INFINITY;
  for (int c = 0; c < 8; ++c) worst = fmin(worst, corner_scaled_jacobian(p, c));
  return worst;
}

double corner_mean_ratio(const Vec3 p[8], int corner) {
  const Frame f = corner_frame(p, corner);
  const double det = triple(f);
  const double fr = frob2(f);
  if (!(det > 0) || !(fr > 0)) return 0.0;
  return 3.0 * std::cbrt(det * det) / fr;
}

double corner_condition_number(const Vec3 p[8], int corner) {
  const Frame f = corner_frame(p, corner);
  const double det = triple(f);
  if (!(det > 0)) return INFINITY;
  // |A^-1|_F = |adj A|_F / det, and the rows of adj A are the pairwise cross products.
  double adj2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double* a = f.e[(i + 1) % 3];
    const double* b = f.e[(i + 2) % 3];
    const double x = a[1] * b[2] - a[2] * b[1];
    const double y = a[2] * b[0] - a[0] * b[2];
    const double z = a[0] * b[1] - a[1] * b[0];
    adj2 += x * x + y * y + z * z;
  }
  return std::sqrt(frob2(f) * adj2) / (3.0 * det);
}

void hex_points(const Mesh& m, HexId h, Vec3 out[8]) {
  const Hex8& e = m.hexes[h];
  for (int i = 0; i < 8; ++i) out[i] = m.xyz[e.n[i]];
}

int histogram_bin(double sj) {
  if (!(sj > -1.0)) return 0;  // also NaN
  if (!(sj < 1.0)) return kHistogramBins - 1;  // also +infinity, which no int holds
  // (sj + 1) * 5 is exact at sj = -1, 0 and 1, so 0 (inverted) starts bin 5 exactly.
  const int k = static_cast<int>(std::floor((sj + 1.0) * 5.0));
  return k < 0 ? 0 : (k >= kHistogramBins ? kHistogramBins - 1 : k);
}

namespace {

// One accumulation rule for quality_stats and mesh_quality, so both give identical figures.
inline void begin_stats(QualityStats& s, size_t n) {
  s = QualityStats();
  s.count = n;
  s.min = n ? INFINITY : 0.0;
  s.max = n ? -INFINITY : 0.0;
}

inline void add_stat(QualityStats& s, double& sum, uint32_t i, double v) {
  if (s.worst_hex == HexId::kInvalid || v < s.min) {
    s.min = v;
    s.worst_hex = i;
  }
  if (v > s.max) s.max = v;
  sum += v;
  if (!(v > 0)) ++s.inverted;
  if (!(v >= 0.2)) ++s.below_0_2;
  ++s.histogram[histogram_bin(v)];
}

}  // namespace

void quality_stats(const double* sj, size_t n, QualityStats& s) {
  begin_stats(s, n);
  double sum = 0;
  for (size_t i = 0; i < n; ++i) add_stat(s, sum, static_cast<uint32_t>(i), sj[i]);
  if (n) s.mean = sum / static_cast<double>(n);
}

Status hex_scaled_jacobians(const Mesh& m, Vec<double>& out, Diag& d) {
  if (!out.resize(m.hexes.size()))
    return d.fail(Status::out_of_memory, "out of memory for the scaled Jacobians of %zu hexes",
                  m.hexes.size());
  Vec3 p[8];
  for (HexId h : m.hexes.ids()) {
    hex_points(m, h, p);
    out[h.idx()] = hex_scaled_jacobian(p);
  }
  return Status::ok;
}

void mesh_quality(const Mesh& m, QualityStats& s) {
  begin_stats(s, m.hexes.size());
  double sum = 0;
  Vec3 p[8];
  for (HexId h : m.hexes.ids()) {
    hex_points(m, h, p);
    add_stat(s, sum, h.idx(), hex_scaled_jacobian(p));
  }
  if (s.count) s.mean = sum / static_cast<double>(s.count);
}

namespace {

// Whether corner c's scaled Jacobian is <= 0 (NaN is not). Its square roots and division are
// skipped when the frame is well inside the range of doubles: squared edge lengths in
// [1e-180, 1e180] put the product of the lengths in [1e-270, 1e270], and a triple product of
// at least 1e-30 divided by it is positive (nothing overflows or underflows). Otherwise the
// value itself decides.
inline bool corner_not_positive(const Vec3 p[8], int c) {
  const Frame f = corner_frame(p, c);
  const double det = triple(f);
  if (det >= 1e-30) {
    bool in_range = true;
    for (int i = 0; i < 3; ++i) {
      const double* v = f.e[i];
      const double l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      in_range = in_range && l2 >= 1e-180 && l2 <= 1e180;
    }
    if (in_range) return false;
  }
  return corner_scaled_jacobian(p, c) <= 0;
}

}  // namespace

// mesh_quality counts hex h when !(hex_scaled_jacobian > 0): its fmin over the corners ignores
// NaN corners (all NaN gives +infinity), so a hex counts exactly when a corner is <= 0.
bool has_inverted_hex(const Mesh& m) {
  Vec3 p[8];
  for (HexId h : m.hexes.ids()) {
    hex_points(m, h, p);
    for (int c = 0; c < 8; ++c)
      if (corner_not_positive(p, c)) return true;
  }
  return false;
}

}  // namespace geom
}  // namespace stc
