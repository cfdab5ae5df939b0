/* stc_weave.h: Whisker Weaving of the current quad surface into a complete STC and hex mesh.
 * Part of the stc C99 API; see stc.h for ownership, threading and indexing rules. */
#ifndef STC_WEAVE_H
#define STC_WEAVE_H

#include "stc/stc_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Called during weaving with the fraction done (0..1, an estimate) and the hexes so far.
 * Return 0 to continue, nonzero to cancel (the call then fails with STC_ERROR_CANCELLED and
 * the context keeps its surface). Runs on the calling thread. */
typedef int (*stc_progress_fn)(void* user, double fraction_done, size_t hexes_so_far);

/* How stc_weave resolves the wedges weaving formed (paper Section 5). */
typedef enum stc_resolve_strategy {
  STC_RESOLVE_DRIVE_THEN_COLLAPSE = 0, /* default: drive each wedge to the surface (straight, then
                                          left, right); when every drive is stuck, collapse it */
  STC_RESOLVE_COLLAPSE = 1,            /* collapse only (removes hexes and surface quads) */
  STC_RESOLVE_DRIVE = 2,               /* drive only; fails (STC_ERROR_WEDGE_STUCK) naming the wedge */
  STC_RESOLVE_NONE = 3                 /* leave the wedges: stc_weave then fails with
                                          STC_ERROR_UNSUPPORTED when any formed (a mesh with wedges
                                          is not a hex mesh) */
} stc_resolve_strategy;

/* A pillow layer under the boundary, made after the wedges are resolved: every boundary node
 * gets an inner copy and every boundary quad its own hex, so that no hex keeps two faces on a
 * surface that meets itself nearly flat there (most plantri meshes have 2 to 20 hexes). The
 * boundary quads and their nodes stay exactly as they were; the inner copies go inward along
 * the vertex normal by 0.3 of the node's mean boundary edge length (a further layer by half the
 * last one's depth), and stc_smooth places them with the other interior nodes. */
typedef enum stc_boundary_pillow {
  STC_PILLOW_WHEN_NEEDED = 0, /* default: only when a hex has a corner fixed by the surface (its
                                 four nodes on the boundary) with a scaled Jacobian below 0.2, or
                                 the placement has an inverted hex: then copies of the mesh
                                 without the pillow and with 1, 2, ... pillow_layers layers (a
                                 further one while the last left inverted hexes) are smoothed as
                                 stc_smooth does, and the best that passes the mesh check is kept
                                 (fewest inverted hexes, then the highest min scaled Jacobian; no
                                 pillow unless one is strictly better). A box is untouched */
  STC_PILLOW_OFF = 1,         /* never */
  STC_PILLOW_ALWAYS = 2       /* every mesh, pillow_layers layers, without trials */
} stc_boundary_pillow;

typedef struct stc_weave_options {
  size_t struct_size;      /* sizeof(stc_weave_options) */
  stc_progress_fn progress; /* may be NULL */
  void* progress_user;     /* passed to progress, never dereferenced by stc */
  uint64_t max_steps;      /* bound on weaving operations; 0: automatic (never endless) */
  size_t max_hexes;        /* 0: none; beyond it STC_ERROR_LIMIT_EXCEEDED */
  double max_seconds;      /* wall-clock seconds of the call (0: none): beyond them
                              STC_ERROR_LIMIT_EXCEEDED; see also max_cpu_seconds */
  int allow_wedges;        /* 1 (default when options is NULL): form wedges at self-intersecting
                              chords (Section 4 of the paper); 0: fail instead */
  int validate_each_step;  /* 1: run the STC validator after every operation (slow; for tests) */
  /* Added in 0.2; a caller whose struct_size ends before them gets the defaults. */
  int resolve;             /* an stc_resolve_strategy (0: drive, then collapse) */
  int preserve_surface;    /* 1: the boundary must equal the input quads exactly; when resolving
                              the wedges would change it, stc_weave fails (STC_ERROR_UNSUPPORTED)
                              naming the wedges, and the context keeps its surface */
  /* Added after 0.2; a caller whose struct_size ends before them gets the defaults. */
  int boundary_pillow;     /* an stc_boundary_pillow (0: when needed) */
  int pillow_layers;       /* layers of the pillow, each under the last (1..4; 0 means 2): the
                              most that STC_PILLOW_WHEN_NEEDED tries, those STC_PILLOW_ALWAYS
                              makes */
  int reweave_cavity;      /* 1: when the wedges of the closing kept form a knot that neither the
                              one-at-a-time pass nor the knot search resolves, the hexes around
                              them are replaced by a wedge-free weave of the cavity they fill
                              (the input surface is kept); 0 (default): off. Not used for the
                              closings the weave tests. */
  /* Added after 0.2 (a CPU-time limit); a caller whose struct_size ends before it gets none. */
  double max_cpu_seconds;  /* CPU seconds of the calling thread (0: none), counted from the
                              start of the call: beyond them STC_ERROR_LIMIT_EXCEEDED. Bounds
                              what max_seconds bounds (the weave and its searches, the boundary
                              pillow's trials, the cavity re-weave). Thread CPU time
                              (CLOCK_THREAD_CPUTIME_ID), not process CPU time: stc_weave runs on
                              the calling thread only, so this is its own work, unchanged by the
                              machine's load or by the host's other threads (the progress
                              callback runs on that thread and counts). Both limits may be set:
                              the first reached ends the call, its message saying which ("time
                              limit of S s" or "CPU time limit of S s"). */
} stc_weave_options;

/* How far an stc_weave call got (stc_weave_report.stage): which fields of the report hold
 * figures after a failure. */
typedef enum stc_weave_stage {
  STC_STAGE_NOT_WOVEN = 0, /* failed before the STC was complete (options, the surface checks,
                              weaving, a time limit, a cancel): only searches and seconds, and,
                              after a limit (time, CPU time, max_hexes) or a cancel stopped
                              the weave, hexes: those made until then, the figure the message
                              gives */
  STC_STAGE_WOVEN = 1,     /* woven, then the wedge resolution failed (or was not allowed, with
                              STC_RESOLVE_NONE): the weave's figures, those of the woven STC with
                              its wedges (volumes .. seconds), and the resolution's so far */
  STC_STAGE_RESOLVED = 2,  /* woven and resolved, then the boundary pillow or the mesh failed: as
                              STC_STAGE_WOVEN, with the resolution's final figures and
                              hexes_before_pillow (the hexes after the resolution) */
  STC_STAGE_DONE = 3       /* success: every field, of the finished mesh */
} stc_weave_stage;

/* The size of stc_weave_report's wedge lists (wedge_hex, wedge_apex). */
#define STC_WEAVE_REPORT_WEDGES 8

/* What stc_weave did. The report is the caller's (stc keeps no pointer to it and puts none in
 * it: every field is a value) and is written up to its struct_size, on success and on every
 * failure after that struct_size was checked; fields a stage did not reach are zero. On success
 * hexes .. sheets are those of the finished mesh; after a failure they are the woven STC's
 * (stage says which figures there are). */
typedef struct stc_weave_report {
  size_t struct_size;      /* sizeof(stc_weave_report), set by the caller */
  size_t volumes;          /* closed surface components, each woven on its own */
  size_t hexes, nodes;
  size_t chords, open_chords, blind_chords, sheets;
  size_t seams;            /* joins of whiskers adjacent on two sheets */
  size_t merges;           /* joins adjacent on one sheet, merging two sheets */
  size_t wedges_formed;    /* self-intersecting chords joined to themselves (Section 4) */
  size_t blind_created;    /* blind chords started when no triple of whiskers existed */
  size_t steps;            /* weaving operations applied */
  size_t searches;         /* stuck fronts handed to the look-ahead search */
  double seconds;
  /* Added in 0.2 (wedge resolution); a caller whose struct_size ends before them gets none.
   * After a failure in the resolution these count what its one-at-a-time pass had done when it
   * stopped (its steps were undone: the context keeps its surface). */
  size_t wedges_collapsed;  /* wedges resolved by collapsing along the base chord */
  size_t wedges_driven;     /* wedges resolved by driving (opening the blade edges) */
  size_t wedges_met;        /* wedges resolved by meeting another wedge inside */
  size_t loop_cases[4];     /* surface events by the Figure 14 case: [1] split, [2] keep, [3] splice */
  size_t degree2_formed;    /* degree-2 2-cells after the wedges were resolved */
  size_t degree2_removed;   /* ... removed by pillowing */
  size_t surface_quads_collapsed; /* surface quads collapsed by wedges reaching the surface */
  size_t surface_quads_opened;    /* surface quads opened by driven wedges */
  size_t surface_quads_removed;   /* input quads not on the final boundary (collapsed, or a node
                                     merged into another) */
  size_t surface_quads_added;     /* boundary quads that are not input quads */
  int surface_changed;      /* 1 when the boundary differs from the input quads */
  /* Added after 0.2 (the boundary pillow); a caller whose struct_size ends before them gets
   * none. */
  size_t hexes_before_pillow; /* hexes after wedge resolution, before the pillow (= hexes when
                                 no pillow was made) */
  size_t pillow_layers;       /* pillow layers made (0: none) */
  size_t boundary_bad_hexes;  /* hexes with a corner fixed by the surface below 0.2 (before the
                                 pillow) */
  /* STC_PILLOW_WHEN_NEEDED's trials, when it ran them (zero otherwise): a copy of the mesh
   * smoothed as stc_smooth does without the pillow, and with [k] = k + 1 layers (zero for a
   * layer not tried or failing the mesh check), and their time */
  size_t trial_inverted, trial_inverted_pillowed[4];
  double trial_min_scaled_jacobian, trial_min_scaled_jacobian_pillowed[4];
  double trial_seconds;
  /* Added after 0.2 (the report of a failure); a caller whose struct_size ends before them gets
   * none. */
  int stage;                  /* an stc_weave_stage: how far the call got */
  size_t resolve_steps;       /* collapse and drive steps of the resolution's one-at-a-time
                                 pass (after a failure: when it stopped) */
  size_t drives_undone;       /* stuck drives it undid before collapsing */
  int knot_searched;          /* 1 when the pass failed and the knot search over single moves
                                 of any wedge ran */
  size_t knot_search_trials;  /* steps that search tried */
  /* After a failure in the resolution: the wedges its message names, hex and apex node as
   * 0-based ids of the state it describes (the message gives them 1-based): the wedges left
   * when the pass stopped, the first the one whose failure the message gives; all of them when
   * a preserved surface refused the resolution or STC_RESOLVE_NONE left them. wedges_left
   * counts them all, the lists hold the first STC_WEAVE_REPORT_WEDGES. 0 on success. */
  size_t wedges_left;
  uint32_t wedge_hex[STC_WEAVE_REPORT_WEDGES];
  uint32_t wedge_apex[STC_WEAVE_REPORT_WEDGES];
  /* Added after 0.2 (the validator's refusals); a caller whose struct_size ends before them
   * gets none. Every resolution step is validated (the STC invariants); a step the validator
   * refuses is undone and the next choice tried, which is no failure of the call. Over the
   * resolution of the closing kept (not the weave's trials of other closings), from stage
   * STC_STAGE_WOVEN on. */
  size_t invalid_steps_undone; /* steps refused and undone: the one-at-a-time pass, the knot
                                  search, and, with preserve_surface, the restoring of the
                                  input surface */
  size_t invalid_finishes;     /* resolutions whose end state (no wedge left, or the restored
                                  input surface) the final check refused, undone likewise */
  /* Added after 0.2 (the weave's closings); a caller whose struct_size ends before them gets
   * none. Closings are the weave's candidate completions of a volume; they are set whatever the
   * stage, over the whole weave. */
  size_t closings_tested;      /* closings with wedges whose resolution was tried on a copy */
  size_t closings_resolved;    /* of those, closings whose wedges resolved */
  size_t closings_invalid;     /* closings refused because their STC broke an invariant (the
                                  weave went on past them; no failure of the call) */
} stc_weave_report;

/* Weaves the current mesh's quads (loaded by stc_load_surface or stc_read_mesh) into a complete
 * STC. On success the current mesh becomes the hex mesh (surface nodes keep their ids; interior
 * nodes follow) with its STC, and *report (optional) is filled. Surface errors: open or
 * non-manifold surfaces, inconsistent or inward orientation, duplicate or degenerate quads,
 * an odd quad count (STC_ERROR_ODD_QUAD_COUNT), nested shells (STC_ERROR_UNSUPPORTED); weaving
 * errors: STC_ERROR_WEAVE_FAILED naming the stuck front. On failure the surface stays current,
 * and *report says how far the call got (stage) with the figures up to there.
 * Unless options->resolve is STC_RESOLVE_NONE, every closing of a volume that forms wedges is
 * first resolved on a copy, and the weave keeps searching (within budgets that count work, not
 * time) while the wedges do not resolve (a small volume is searched once more from a layer of
 * hexes on its surface); then the wedges of the closing kept are resolved: one at a time, and,
 * when wedges are glued to each other in knots, by a bounded search over single moves of any
 * wedge. When the boundary changes, its input nodes keep their input coordinates and its new
 * nodes are put on the input surface (stc_smooth then lets them slide on it); the context keeps
 * a copy of the input surface for that until the current mesh is replaced. */
stc_status stc_weave(stc_context* ctx, const stc_weave_options* options, stc_weave_report* report);

/* Writes the boundary quads of the current hex mesh's STC (after stc_weave: the surface as wedge
 * resolution left it, which report->surface_changed tells) as a Wavefront OBJ file with all the
 * current nodes, 1-based. Written to a temporary file, then renamed; an existing file is replaced
 * only when overwrite is nonzero (else STC_ERROR_FILE_EXISTS). path is the caller's; nothing is
 * kept. STC_ERROR_NO_MESH without a hex mesh. */
stc_status stc_write_boundary_obj(stc_context* ctx, const char* path, int overwrite);

#ifdef __cplusplus
}
#endif
#endif /* STC_WEAVE_H */
