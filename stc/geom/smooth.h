// Interior node placement for hex meshes with the boundary fixed (or sliding on a surface):
// Gauss-Seidel Laplacian smoothing, then simultaneous untangling and shape optimisation.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/geom/quality.h"
#include "stc/geom/surface_place.h"
#include "stc/geom/untangle.h"
#include "stc/mesh/mesh.h"

namespace stc {
namespace geom {

// The optimiser minimises, node by node in index order (Gauss-Seidel), the sum over the hex
// corners that depend on the node of a power of the inverse mean ratio of the corner against the
// cube corner (Mesquite's IdealWeightInverseMeanRatio in an L^p template):
//   eta(A) = |A|_F^2 / (3 h(det A)^(2/3)) >= 1,   objective sum eta^power,
// A = [e1 e2 e3] the corner frame (the same frame as the scaled Jacobian). A power that is a
// multiple of 3 needs no roots (eta^3 = |A|^6 / (27 h^2)); higher powers weigh the worst corners
// more (better min scaled Jacobian, more sweeps). One safeguarded Newton step per node and sweep
// (exact 3x3 Hessian, shifted until positive definite, backtracking Armijo line search).
// Where a corner of the node's patch is inverted, or nearly flat (det below eps, in units of the
// node's mean edge length cubed), h(s) = (s + sqrt(s^2 + 4 delta^2)) / 2 regularises the
// determinant (Escobar et al., "Simultaneous untangling and smoothing", 2003), with
// delta^2 = eps (eps - s_min) from the patch's worst corner: the objective is finite and smooth
// across det = 0. Tangled patches use a large eps (untangle_epsilon: a strongly smoothed
// objective that finds its way out of bad tangles), nearly flat valid ones a small eps
// (flat_epsilon: the true objective except near det = 0, where barrier Newton steps would crawl).
// Elsewhere h(s) = s makes the objective a barrier. A step from a patch with no inverted corner
// is accepted only if every corner stays positive and (keep_min_quality) the patch's min corner
// scaled Jacobian stays at or above min(its value before, the mesh's min at the start of the
// sweep), so the mesh's min scaled Jacobian never decreases from sweep to sweep once the mesh is
// valid. Tangled patches use eta^3 whatever the power (a high power of a regularised, badly
// inverted corner could overflow) and accept any step that lowers their objective.
// Whatever the phases do, the result is the best state seen (fewest inverted hexes, then the
// highest min scaled Jacobian) among the input, the end of each phase and each untangling
// sweep: smoothing never returns a mesh worse than it was given. Where the first optimiser run
// leaves inverted hexes, a global untangler (untangle.h, global_untangle below) moves all the
// free nodes at once, and the optimiser follows. Last, a local max-min pass
// (maxmin_* below) lifts the worst corners of the best state where the mean-ratio objective and
// the untangling function, which both stop at or near det = 0, leave them just below zero.
struct SmoothOptions {
  // Gauss-Seidel Laplacian sweeps before the optimiser (node to the mean of its edge
  // neighbours). Plain Laplacian can fold hexes near concave boundaries; the optimiser follows.
  uint32_t laplacian_iterations = 0;
  // Keep a Laplacian move only if the patch's min corner scaled Jacobian does not drop.
  bool laplacian_guarded = false;
  uint32_t max_iterations = 200;  // optimiser sweeps; 0 skips the optimiser
  // Bound on wall-clock seconds (0: none): past it every phase stops, the best state so far is
  // left in the mesh and the call fails limit_exceeded (stc_weave passes what is left of its
  // max_seconds, so a time limit bounds the pillow trials' smoothing too).
  double max_seconds = 0;
  // The same bound in the calling thread's CPU seconds (stc/core/clock.h; 0: none); both may
  // be set, the first reached stops the call and its message says which.
  double max_cpu_seconds = 0;
  // Stop a phase when no node moved more than tolerance times its mean edge length in a sweep.
  double tolerance = 1e-3;
  bool keep_min_quality = true;
  double untangle_epsilon = 1.0;  // eps of tangled patches (see above), > 0
  double flat_epsilon = 1e-2;     // eps of valid patches with a nearly flat corner, >= 0
  // Exponent of eta in valid patches: 3, 6, 9 or 12 (tangled patches always use 3).
  uint32_t power = 6;
  // Untangling sweeps, run only when the optimiser leaves inverted hexes (a mesh it untangles
  // never sees them), from the best state so far; when a sweep beats that state the optimiser
  // runs once more from the best sweep. Each free node of a patch with a corner determinant
  // below beta (in units of the node's mean edge length cubed; the unit cube corner has 1) moves
  // to the minimum of Knupp's untangling function sum_c max(0, beta - det_c), smoothed as
  // (t + sqrt(t^2 + mu^2)) / 2. A corner determinant is affine in the position of any one of
  // the hex's nodes (a rank-one change of the corner frame), so the function is convex per node
  // and a few Newton steps reach its minimum: unlike the mean-ratio objective it has no shape
  // term that can prefer a folded corner. 0 sweeps skips the phase.
  uint32_t untangle_iterations = 100;
  double untangle_beta = 0.05;
  // Rounds of untangling sweeps (each up to untangle_iterations, each followed by the optimiser
  // when one of its sweeps is the best state so far), each from the best state so far with a
  // fifth of the previous round's beta. A large beta pulls every corner of a tangled patch up
  // and can trade one inverted hex for another; a small one only lifts the corners below it.
  // On 14 unsmoothed plantri meshes (boundary fixed) 1 round left 129 inverted hexes, 2 left
  // 93, 4 left 77, 6 left 72, 8 left 71.
  uint32_t untangle_rounds = 6;
  // Restarts when inverted hexes are left after the rounds: from the best state so far, the
  // free nodes (not the sliding ones) within restart_rings hex rings of an inverted hex move by
  // a deterministic pseudo-random offset of up to restart_amplitude times their mean edge length
  // per coordinate, then restart_rounds untangling rounds (from the shaken state, without going back to the
  // best between rounds) and the optimiser run again. A tangle the sweeps settle into is often
  // a local minimum of the untangling function the shaking gets out of. A restart's states
  // replace the best only when strictly better (fewer inverted, a higher min, or the same min
  // and a higher mean). On the 55 trial smoothings of the 18 plantri meshes stc weave left
  // inverted hexes in (the best trial of each, as the pillow trial picks it): no restarts 42
  // inverted hexes, 1 mesh without; 8 restarts 38, 3 meshes without; 11 s -> 37 s of smoothing
  // in all. Measured before the containment rule below (so partly on blown-up states): 4
  // restarts 36, 8 restarts 33 of 41; amplitude 0.6 or 2 rings did worse than 0.3 and 1 ring
  // (37, 38 with 4 restarts), 1 or 2 rounds per restart much worse (41, 40 with 8).
  // Every phase: a state with a node outside the input's bounding box grown by its diagonal,
  // or a non-finite scaled Jacobian, is never kept (the per-node untangling function is
  // scale-free, and sweeps could blow a patch up until its scaled Jacobians overflowed; before
  // this rule such states were kept as the best on 7 of those 55 smoothings).
  uint32_t untangle_restarts = 8;
  double restart_amplitude = 0.3;
  uint32_t restart_rings = 1;
  uint32_t restart_rounds = 6;  // untangling rounds of a restart (beta, beta / 5, ...)
  // Local max-min, last, on the best state: sweeps over the free nodes of the hexes whose
  // scaled Jacobian is below maxmin_threshold and of their maxmin_rings hex rings; each node
  // moves alone to raise the min scaled Jacobian of the corners that depend on it (compass
  // search, strict improvement, no positive corner may become inverted). The untangling
  // function stops at its margin and leaves corners just above or below zero that no single
  // node's untangling or mean-ratio step lifts; a max-min step does. 0 sweeps skips it.
  uint32_t maxmin_sweeps = 200;
  double maxmin_threshold = 0.1;
  uint32_t maxmin_rings = 1;
  // Then, in each sweep, the free nodes (not the sliding ones) of each hex below
  // maxmin_joint_threshold move together along deterministic pseudo-random directions
  // (splitmix64), same acceptance: where the node-by-node search is stuck at a kink (the worst
  // corner balanced against another corner of the same node), moving several nodes at once is
  // not. The pass stops after maxmin_budget corner evaluations (a count of work, not seconds).
  // Plantri survey (bench/survey.py, 74 surfaces, stc weave with pillow trials), before -> after
  // the pass: 59 -> 62 meshes without an inverted hex, 38 -> 30 inverted hexes, median min
  // scaled Jacobian 0.1275 -> 0.1295, worst -0.808 -> -0.735, pillow-trial smoothing 52.8 s ->
  // 57.6 s in all (different machine loads). On the 15 surfaces still tangled, a budget of 2e8
  // left 28 inverted instead of 30 for 85 s of trial smoothing instead of 37 s. What it cannot
  // lift: c3_F14_00036's inverted corner has four input nodes (nothing may move), and the worst
  // corners of c3_F12_00010, c3_F14_00012 and c3_F14_00037 tend to zero from below (-1e-6 to
  // -1e-8) and stop there, which both searches, and the untangling function, reach but not cross.
  double maxmin_joint_threshold = 0.01;
  size_t maxmin_budget = 40000000;
  // Global untangling (untangle.h: Garanzha's foldover-free energy, L-BFGS over all free nodes
  // at once; sliding nodes stay put), run from the best state when the first optimiser run
  // leaves inverted hexes, and again before the max-min pass when the rounds and restarts
  // changed the best state and inverted hexes are left; each time the optimiser follows from
  // its result when that is the best state. Plantri survey (74 surfaces, stc weave): 62 -> 67
  // meshes without an inverted hex, 30 -> 14 inverted hexes, worst min scaled Jacobian -0.735 ->
  // -0.502, median 0.1295 -> 0.1264. Run after the rounds instead (a mesh they untangle keeps
  // their result): 66 meshes, 18 inverted, median 0.1283; 200 minimisations instead of 40
  // (untangle.h): 67, 13, median 0.1198, more time.
  bool global_untangle = true;
  UntangleOptions untangle;
  // Nodes with fixed[i] == 2 slide on this surface: each move the untangling and optimiser
  // sweeps make for them is taken in the surface's tangent plane, projected onto the surface,
  // and kept only when the projected position still improves the node's objective; the
  // Laplacian leaves them where they are. For the new nodes of a boundary that wedge resolution
  // changed: they must stay on the input surface, but not at any one point of it. Null: they
  // stay put like fixed[i] == 1 nodes. Read during the call only.
  const SurfaceProjector* slide_surface = nullptr;
};

struct SmoothReport {
  double min_sj_before = 0, min_sj_after = 0;  // min scaled Jacobian over hexes
  size_t inverted_before = 0, inverted_after = 0;  // hexes with scaled Jacobian <= 0
  QualityStats before, after;
  size_t free_nodes = 0;                // nodes that may move (not fixed, in some hex)
  uint32_t laplacian_iterations = 0;    // sweeps done
  size_t slide_nodes = 0;               // free nodes that slide on slide_surface
  size_t slide_moves = 0;               // accepted moves of sliding nodes, all phases
  uint32_t untangle_iterations = 0;     // untangling sweeps done (with the restarts')
  uint32_t restarts = 0;                // restarts done
  size_t untangle_moves = 0;            // node moves of the untangling sweeps
  uint32_t iterations = 0;              // optimiser sweeps done (both runs)
  size_t moves = 0;                     // accepted optimiser node moves, all sweeps
  size_t node_visits = 0;               // optimiser node visits, all sweeps (converged nodes
                                        // are not revisited until a neighbour moves)
  double last_max_move = 0;             // largest relative move of the last optimiser sweep
  bool laplacian_converged = false;     // the Laplacian stopped by the tolerance
  bool converged = false;               // the optimiser stopped by the tolerance
  // Which state was kept: 0 the input, 1 after the Laplacian, 2 after an untangling sweep or
  // the global untangler, 3 the end of the optimiser (the usual case), 4 the optimiser's second run, after untangling.
  // The max-min pass refines the state kept and leaves this as it was.
  uint8_t kept = 3;
  uint32_t global_untangles = 0;          // runs of the global untangler
  size_t global_steps = 0;                // their L-BFGS steps
  size_t global_fixed_inverted = 0;       // inverted corners with no free node (last run)
  double global_seconds = 0;
  uint32_t maxmin_sweeps = 0;            // max-min sweeps done
  size_t maxmin_moves = 0, maxmin_evals = 0;  // moves, corner evaluations
  double maxmin_seconds = 0;
  double seconds = 0, laplacian_seconds = 0, untangle_seconds = 0, optimise_seconds = 0;
};

// Moves the nodes with fixed[i] == 0, and those with fixed[i] == 2 on o.slide_surface (fixed has
// one entry per node; any other value fixes the node; nodes in no hex never move).
// Errors: invalid_argument (fixed of the wrong size, bad options), index_out_of_range,
// repeated_node (a hex with a repeated node), nonfinite_coordinate, out_of_memory. An inverted
// hex left over is not an error: r.inverted_after says so.
Status smooth_mesh(Mesh& m, const Vec<uint8_t>& fixed, const SmoothOptions& o, SmoothReport& r,
                   Diag& d);

}  // namespace geom
}  // namespace stc
