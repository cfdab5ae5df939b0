// Global untangling of a hex mesh with its boundary fixed: Garanzha et al.'s foldover-free
// energy ("Foldover-free maps in 50 lines of code", 2021) on the hex corners, by L-BFGS.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/clock.h"
#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/mesh/mesh.h"

namespace stc {
namespace geom {

// Every corner c of every hex that has a free node is a map J = A / s (A the corner frame of
// quality.h, s the hex's mean edge length at the start: an ideal corner has det J = 1). The
// energy is the sum over those corners of
//   (1 - theta) |J|_F^2 / chi(D, eps)^(2/3) + theta (D^2 + 1) / chi(D, eps),   D = det J,
//   chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2,
// smooth and finite for every placement while eps > 0 (inverted corners cost a lot but not
// infinitely, so the minimiser can pass through det = 0), and a barrier against det = 0 as
// eps -> 0. All free nodes move together (L-BFGS, Armijo backtracking), not one at a time: a
// tangle whose every single-node move is a local minimum of its patch moves as a whole.
// eps follows Garanzha's continuation: after each minimisation, with the relative energy
// decrease sigma = max(1 - E / E_prev, 0.1) and the min corner det D- over the corners with a
// free node, mu = (1 - sigma) chi(D-, eps); eps = 2 sqrt(mu (mu - D-)) when D- < mu, else
// eps_min (the true barrier once everything is positive).
struct UntangleOptions {
  // eps updates (minimisations). On the tangled weave of c3_F12_00000 alone (boundary fixed,
  // tests/data) 40 leave 18 inverted hexes, 200 leave 2 (eps still decreasing); in smooth_mesh,
  // where the other phases follow, 200 did not do better on the plantri survey (smooth.h).
  uint32_t outer_iterations = 40;
  uint32_t lbfgs_iterations = 150;  // L-BFGS steps per minimisation
  uint32_t history = 8;             // L-BFGS pairs kept
  double theta = 1.0 / 128;         // weight of the volume term
  double eps_min = 1e-12;
  // A minimisation stops when the gradient's largest entry is below gtol (in units of the
  // energy per hex edge length) or the energy no longer decreases by a relative 1e-12.
  double gtol = 1e-9;
  // A host's time limits (null or unset: none): once one has passed the minimisations stop
  // and the best placement so far is kept (UntangleReport::timed_out); the caller reports it.
  const TimeLimit* limit = nullptr;
};

struct UntangleReport {
  size_t free_nodes = 0;
  size_t corners = 0;           // corners in the energy (those with a free node)
  size_t inverted_before = 0;   // of those corners, det <= 0 (at the start, at the end)
  size_t inverted_after = 0;
  size_t fixed_inverted = 0;    // inverted corners whose four nodes are all fixed (never lifted)
  double min_det_before = 0, min_det_after = 0;  // over the corners with a free node, det J
  double eps_last = 0;
  uint32_t outer = 0;           // minimisations done
  size_t lbfgs_steps = 0;       // accepted L-BFGS steps, all minimisations
  size_t evaluations = 0;       // energy evaluations (each a pass over the corners)
  bool timed_out = false;       // UntangleOptions::limit stopped it
};

// Moves the nodes with fixed[i] == 0 that are in some hex (fixed has one entry per node; any
// other value fixes the node). Node indices must have been checked (smooth_mesh does).
// Deterministic. Errors: invalid_argument (fixed of the wrong size), out_of_memory. A corner left
// inverted is not an error: r.inverted_after says so.
Status untangle_mesh(Mesh& m, const Vec<uint8_t>& fixed, const UntangleOptions& o,
                     UntangleReport& r, Diag& d);

}  // namespace geom
}  // namespace stc
