// Whisker Weaving (paper Section 3) in the primal reading: options, report, and weave(), which
// grows a complete STC inside a closed quad surface, one volume (surface component) at a time.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/dual/stc.h"
#include "stc/mesh/mesh.h"
#include "stc/weave/front.h"

namespace stc {

struct ResolveOptions;  // stc/wedge/wedge.h

// Called every few thousand operations and at the end of each volume. Returning nonzero
// cancels the weave (Status::cancelled); `out` is then left empty.
typedef int (*WeaveProgressFn)(void* user, double fraction_done, size_t hexes_so_far);

struct WeaveOptions {
  WeaveProgressFn progress = nullptr;
  void* progress_user = nullptr;
  // Bound on front operations over the whole weave (0: 64 per estimated hex and surface quad,
  // plus a constant). Reaching it is weave_failed: the weave never loops.
  uint64_t max_steps = 0;
  // Bound on hexes (0: none). Reaching it is limit_exceeded.
  size_t max_hexes = 0;
  // Bound on wall-clock seconds of the whole weave (0: none), checked between operations and
  // between the states of a search. Reaching it is limit_exceeded.
  double max_seconds = 0;
  // The same bound in the calling thread's CPU seconds (stc/core/clock.h; 0: none): a result
  // that does not depend on the machine's load. Both may be set; the first reached ends the
  // weave, its message saying which ("time limit" or "CPU time limit").
  double max_cpu_seconds = 0;
  // Form wedges (a whisker glued to itself, Section 4) when no other operation is valid.
  bool allow_wedges = true;
  // Budget of front states the look-ahead search may visit per stuck volume (0: no search).
  uint32_t search_states = 20000;
  // A stuck front of at most this many quads is handed to the search.
  uint32_t search_max_front = 64;
  // A volume of at most this many surface quads is closed by the search from the start (the
  // greedy's choices on a tiny irregular surface mostly make it harder); larger ones, boxes
  // among them, start greedy.
  uint32_t search_start_front = 24;
  // When set, a closing of a volume that forms wedges is tested (on a copy) with resolve_wedges
  // and these options, and the weave keeps looking for another closing while the wedges do not
  // resolve: the search goes on within its state budget (at most as many states again as the
  // first closing took, plus a tenth of the budget), the search from the surface of a small
  // volume is run again with wedges priced higher, then (still none resolving) from a layer of
  // hexes on the whole surface (closings of more hexes, whose wedges resolve far more often
  // on the plantri surfaces), and the volume's later ways are tried.
  // Preferred, in order: no wedge, wedges that resolve without changing the surface, wedges
  // that resolve, and otherwise the first closing found (what the weave gives without this).
  // Null: the first closing is kept. The pointee is read during the call only.
  // With resolve->preserve_surface the trials resolve in preserving mode: "resolve without
  // changing the surface" (kind 1) is then the only success; kind 2 is wedges whose resolution
  // is refused only because it changes the surface (preferred over kind 3, wedges that do not
  // resolve at all), and the search, the searches again and the later ways go on past it.
  // Measured (plantri, `stc weave --preserve-surface`): still 9 of 74 bounded by the input;
  // the other 65 fail unsupported (before: 13 of the first 25 were wedge_stuck).
  const ResolveOptions* resolve = nullptr;
  // Closings tested per volume at most, and the hexes of all of a volume's tested closings at
  // most (a trial resolves a whole volume: on a few hundred hexes it costs about a tenth of a
  // second, so a large volume gets few). Both count work, not time. The search from a layer
  // may test up to 32 closings (2048 hexes) past them.
  uint32_t resolve_trials = 64;
  uint32_t resolve_trial_hexes = 2048;
  // The later ways (each a whole weave of the volume) are tried for wedges that do not resolve
  // only on volumes of at most this many surface quads: on cube_coarse (144 quads) they made a
  // failing weave 15 times slower and found nothing.
  uint32_t resolve_ways_max_quads = 96;
  // The fill way (weave.cpp, kFillWay) on a volume of more surface quads than its front bound at
  // the fill (kFillMaxFront, 1024), once it placed a hex flat or inverted at the front's
  // positions, measures every placement and keeps flat ones out of the ideal queue
  // (Front::set_geometry_checks): on bentrod_fine its front at the fill went from 2772 quads
  // (no search) to 1004. Every other shared surface is woven as without. Off by default: the
  // fill's searches on that front do not close it either, and `stc weave bentrod_fine` then
  // fails after 7.8 CPU minutes (125859 operations, 1026 front quads left) instead of 5 s.
  bool flat_checks = false;
  // The fill way on such a volume measures every placement from its start and also prices as
  // flat a placement whose new corners lie outside the volume's input surface (OpEffect::outside,
  // geom::InsideTest: ray parity over the quads' triangles). Measured on bentrod_fine: without
  // it the three ways' fronts leave the volume early (way 0: 270 interior front corners outside
  // the surface at 3540 hexes, 45% of the volume; 2216 at 8893) and the fill way's stays above
  // 2500 quads; with it none is outside until the fill, and the front shrinks from 2780 quads
  // to 1022 at the fill (3810 hexes, WeaveReport::fill_outside 0). The fill's searches then
  // shrink it to 548 in 22 searches (11-30 s each, wall, loaded machine; 1022, 804, 740, ...,
  // 576 three times, ... 550 four times, 548), stopped there at 3 CPU minutes; without the
  // searches the greedy goes down to 720 quads (850 with Front::relax every 64 operations), in
  // one component, and grows again. Tried (not kept): no growing placement once the hexes hold
  // 0.9 of the volume (from 3395 hexes, front 1786): the greedy shrinks the front to 193 quads
  // at 8176 hexes in 8 components, but leaves dead pairs (two quads on four nodes that may not
  // be joined) from 566 quads on, so the fill's searches expand nothing and it ends stuck with
  // 101 quads. Off by default: it closes nothing either.
  bool inside_checks = false;
  // From then on too, `relax_passes` sweeps of Front::relax every `relax_every` operations
  // (0: never). Off: on bentrod_fine, every 64 operations, the fill way's front grew back to
  // 4144 quads instead of reaching the fill (every 16 in all ways: 20x the CPU, no closing).
  uint32_t relax_every = 0;
  int relax_passes = 2;
  // The greedy refuses an operation from its queue that makes a fold (two faces sharing two
  // edges at a node, stc/weave/folds.h), tried on a copy: 1: a new front node of valence 2 (two
  // front quads, hex sides or surface quads, sharing two edges at it), on a copy of the front;
  // 2: more folds among all hexes than before (count_folds), on a copy of the front and hexes,
  // O(hexes) per queued operation: for measuring on surfaces of a few hundred quads. The
  // searches and the full scan of a stuck front are unchanged. 0: the weave as before.
  // Measured (first closing, folds not of one hex): cube_coarse 217 hexes, 4 wedges, 132 folds
  // -> 1: 289, 4, 179 / 2: 218, 12, 130; sphere_coarse 943, 4, 185 -> 1: 431, 12, 216 / 2:
  // over 300 s. No level resolved a gmsh weave: the refused placements are made by the
  // searches or others like them (most folds come from hex placements, not from glues). With 1,
  // resolve_wedges on either first closing ends wedge_stuck (it ended invalid_stc before
  // collapse_wedge refused merges that join two mesh edges: test_wedge_invalid_steps.cpp).
  uint8_t avoid_folds = 0;
  // Check the front's structure (and the partial STC) after every operation: for tests.
  bool validate_each_step = false;
  // Check every candidate operation the weave's evaluation rules out without its check
  // (weave.cpp, evaluate) by doing the check: one that passes fails the weave (weave_failed).
  // For tests: the shortcuts must not change which operation is chosen.
  bool check_shortcuts = false;
  // Run check_stc on the result before returning.
  bool check_result = true;
};

struct WeaveReport {
  explicit WeaveReport(Alloc& a = default_alloc()) : wedge_records(a) {}
  size_t volumes = 0;
  // The hexes of the result; after a stop by a limit (time, CPU time, max_hexes) or a cancel,
  // the hexes made until then (the figure the message gives).
  size_t hexes = 0;
  size_t nodes = 0;          // all nodes of the result (surface and interior)
  size_t chords = 0, open_chords = 0, blind_chords = 0;
  size_t sheets = 0;
  size_t seams = 0;          // joins of whiskers adjacent on two sheets
  size_t merges = 0;         // joins of whiskers adjacent on one sheet (two sheets merged)
  size_t wedges = 0;         // whiskers glued to themselves (Section 4)
  size_t blind_created = 0;  // blind chords started by blind/pillow placements
  size_t by_kind[kOpKinds] = {};  // operations applied, indexed by OpKind
  size_t steps = 0;          // operations applied, including those replayed from searches
  size_t searches = 0;       // stuck fronts handed to the search
  size_t search_states = 0;  // states the searches visited
  size_t closings_tested = 0;     // closings with wedges tested by resolve_wedges
  size_t closings_resolved = 0;   // of those, closings whose wedges resolved
  // Closings refused because their STC broke an invariant (or the path did not close): the
  // searches and ways go on past them (a volume with wedges counted once however often met).
  size_t closings_invalid = 0;
  // Per volume, the kind of closing kept: 0 no wedge, 1 wedges resolving without a surface
  // change, 2 wedges resolving with one, 3 wedges that did not resolve (or not tested).
  size_t closing_kinds[4] = {};
  // Volumes closed by the fill way, the way tried after the others failed (weave.cpp, kFillWay).
  size_t fill_volumes = 0;
  size_t shortcut_checks = 0;  // candidates ruled out and checked anyway (check_shortcuts)
  // Front quads and operations so far (steps) when the fill way last reached its fill (its
  // searches start there; kFillMaxFront bounds the front), 0 when it did not.
  size_t fill_front = 0, fill_step = 0;
  // The way's hexes at that point, and (with inside_checks) its front nodes outside the surface.
  size_t fill_hexes = 0, fill_outside = 0;
  size_t fold_refusals = 0;  // queued operations avoid_folds refused
  double seconds = 0;
  Vec<WedgeRecord> wedge_records;  // hex ids are final (in `out`)
};

// Checks the surface (check_surface), then weaves every volume into `out` (cleared first):
// out.node_xyz holds the surface nodes with their input ids followed by interior nodes,
// out.quad_nodes the input quads, one block per volume (hex_block), links complete, and
// out.dual built. On failure `out` is cleared and d names the stuck front quads, nodes and
// chords. Deterministic: the same input gives the same STC.
Status weave(const Mesh& surface, const WeaveOptions& options, Stc& out, WeaveReport& report,
             Diag& d);

}  // namespace stc
