// Hex quality metrics: the scaled Jacobian (min over the 8 corners, computed exactly as
// ../shared/tools/hexcheck.py does), corner mean ratio / condition number, and summary statistics.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/mesh/mesh.h"

namespace stc {
namespace geom {

// The corner frame of corner c: e_i = p[kCornerNeighbours[c][i]] - p[c], right-handed for a
// positively oriented hex. All metrics below are functions of this 3x3 matrix A = [e1 e2 e3].

// det(A) / (|e1| |e2| |e3|), in [-1, 1]; -1 when an edge has zero length (hexcheck.py's rule, so a
// collapsed corner counts as inverted).
double corner_scaled_jacobian(const Vec3 p[8], int corner);
// Min over the 8 corners: the figure hexcheck.py reports per hex. Inverted means <= 0.
double hex_scaled_jacobian(const Vec3 p[8]);
// Mean ratio of the corner against the unit-cube corner: 3 det(A)^(2/3) / |A|_F^2, in (0, 1],
// 1 exactly for a corner of a cube (any size); 0 when det(A) <= 0.
double corner_mean_ratio(const Vec3 p[8], int corner);
// Condition number |A|_F |A^-1|_F / 3, in [1, inf), 1 for a cube corner; +inf when det(A) <= 0.
double corner_condition_number(const Vec3 p[8], int corner);

// The 8 corner positions of hex h (indices must be valid).
void hex_points(const Mesh& m, HexId h, Vec3 out[8]);

constexpr int kHistogramBins = 10;
// Bin of a scaled Jacobian in 10 equal bins over [-1, 1]: bin k holds [-1 + 0.2k, -0.8 + 0.2k),
// computed as floor((sj + 1) * 5) in double arithmetic (so a value within rounding of an inner
// edge may fall either side); the last bin also holds 1.0; 0.0 is the first value of bin 5.
// Values outside [-1, 1] (or NaN) go to the nearest end bin.
int histogram_bin(double sj);
// Lower edge of bin k.
inline double histogram_bin_lo(int k) { return -1.0 + 0.2 * k; }

struct QualityStats {
  size_t count = 0;        // hexes measured
  double min = 0, max = 0, mean = 0;
  uint32_t worst_hex = HexId::kInvalid;  // 0-based index of the (first) hex with the min
  size_t inverted = 0;     // scaled Jacobian <= 0
  size_t below_0_2 = 0;    // scaled Jacobian < 0.2 (hexcheck.py's "hexes_below_0.2")
  size_t histogram[kHistogramBins] = {};
};

// Statistics of per-hex values (hex i has sj[i]); sums in index order so results are
// reproducible bit for bit.
void quality_stats(const double* sj, size_t n, QualityStats& s);

// Scaled Jacobian of every hex into out (resized to the hex count). Node indices must have been
// checked (check_mesh_input or check_hex_mesh); fails only with out_of_memory.
Status hex_scaled_jacobians(const Mesh& m, Vec<double>& out, Diag& d);
// Statistics of the scaled Jacobian of all hexes, without allocating.
void mesh_quality(const Mesh& m, QualityStats& s);
// Whether mesh_quality would count an inverted hex (scaled Jacobian <= 0), stopping at the
// first: the weave's test of whether the boundary pillow is needed.
bool has_inverted_hex(const Mesh& m);

}  // namespace geom
}  // namespace stc
