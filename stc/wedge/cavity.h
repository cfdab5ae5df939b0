// Re-weaving a cavity around stuck wedges: the hexes of a knot (and around it) are removed, the
// quad surface they leave is woven as a volume of its own, and the new hexes are spliced in.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/clock.h"
#include "stc/core/status.h"
#include "stc/dual/stc.h"

namespace stc {

struct CavityOptions {
  // The cavity is grown from the wedge hexes by `ring` whole rings (every live hex sharing a node
  // with it) for ring = 0 .. max_rings, each a new try; within a try it grows by the star of
  // every node where its boundary is not a surface the weave takes, until it is one.
  uint32_t max_rings = 3;
  // A try whose cavity would exceed this many hexes stops there.
  uint32_t max_hexes = 300;
  // Wall-clock bound of each of a try's weaves (0: none; the default, since a time bound makes
  // the result depend on the machine). cube_coarse's cavity of 201 hexes: the plain weave
  // closes in about 7 s (3999 operations), not within 5 s on a loaded machine.
  double max_seconds = 0;
  // Bound on each weave's front operations (WeaveOptions::max_steps; 0: the weave's own): a
  // bound that counts work, for results that do not depend on the machine.
  uint64_t max_steps = 0;
  // The same bound of each weave in the calling thread's CPU seconds (stc/core/clock.h; 0: none).
  double max_cpu_seconds = 0;
  // A host's time limits over all the tries together, as absolute deadlines (unset: none): the
  // caller's limit, started before the weave and the resolution that came first, so the tries
  // get what is left of it, not the whole again. Each weave gets what is left (or its
  // max_seconds / max_cpu_seconds when smaller); once one has passed before a try the call
  // fails limit_exceeded, naming it, with s as it was.
  TimeLimit total;
  // When the plain weave's wedges do not resolve keeping the surface: weave again testing its
  // closings with surface-preserving resolution (WeaveOptions::resolve).
  bool trial_weave = true;
};

struct CavityTry {
  uint32_t ring = 0;
  uint32_t hexes = 0;        // cavity hexes
  uint32_t grows = 0;        // star growths to get a clean boundary
  uint32_t quads = 0;        // boundary quads (of the last boundary seen)
  uint32_t doublets = 0;     // boundary nodes in two quads only (last boundary seen)
  uint32_t bad_nodes = 0;    // offending boundary nodes of all kinds (last boundary seen)
  bool clean = false;        // the boundary became a surface the weave takes
  Status weave = Status::ok;    // the cavity weave's status (clean boundaries only)
  // The plain weave (first closing): its hexes and wedges, and resolve_wedges of those wedges
  // keeping the surface (ok when it had none).
  uint32_t plain_hexes = 0, plain_wedges = 0;
  uint64_t plain_steps = 0;  // its front operations
  Status plain_resolve = Status::ok;
  uint32_t weave_hexes = 0, weave_wedges = 0;
  size_t closings_tested = 0, closings_resolved = 0;
  size_t closing_kinds[4] = {};  // WeaveReport::closing_kinds of the cavity weave
  Status resolve = Status::ok;   // resolve_wedges of the weave's wedges (when it had any)
  bool accepted = false;
  char why[160] = {};        // why this try failed
};

struct CavityReport {
  static constexpr uint32_t kMaxTries = 8;
  uint32_t wedges = 0;          // wedge hexes at the start (the seed)
  // The boundary of the wedge hexes alone: quads, nodes in two quads only, offending nodes.
  uint32_t seed_quads = 0, seed_doublets = 0, seed_bad_nodes = 0;
  uint32_t tries = 0;           // CavityTry records filled
  CavityTry tried[kMaxTries];
  // Of the accepted try:
  uint32_t ring = 0;
  uint32_t hexes_removed = 0, hexes_added = 0;
  uint32_t boundary_quads = 0;  // quads of the cavity's boundary
  uint32_t surface_quads = 0;   // of them, input surface quads
  uint32_t nodes_added = 0;     // new interior nodes
  size_t closings_tested = 0;   // over every try's weave
};

// Replaces the hexes around the wedges of `s` (a wedge state, as resolve_wedges leaves it when
// it fails) by a wedge-free weave of the cavity they fill, whose boundary (outside hexes' faces
// and input surface quads) is kept exactly. On success s is compacted (ids renumbered, input
// surface quads and their nodes as they were), check_stc(kCheckStrict) passes and its hexes are
// a valid hex mesh. Otherwise (unsupported, naming each try's reason; limit_exceeded, naming
// CavityOptions::total's limit) s is exactly as it was.
Status reweave_cavity(Stc& s, const CavityOptions& o, CavityReport& r, Diag& d);

}  // namespace stc
