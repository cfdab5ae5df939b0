/* stc_mesh.h: loading hex meshes and quad surfaces (arrays, Exodus II, OBJ, OFF), mesh queries, writing Exodus II.
 * Part of the stc C99 API; see stc.h for ownership, threading and indexing rules. */
#ifndef STC_MESH_H
#define STC_MESH_H

#include "stc/stc_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Loading meshes ------------------------------------------------------------------------
 * The context holds one current mesh (nodes, HEX8 elements, quads). Loading replaces it only on
 * success. Coordinates are xyz triples. Connectivity is 0-based, 8 per hex in Exodus HEX8
 * order, 4 per quad counterclockwise seen from outside. */

/* Replaces the current mesh by a hex mesh copied from the arrays and builds its STC.
 * Fails (mesh unchanged) on out-of-range indices, repeated nodes, non-finite coordinates, faces
 * in three or more hexes, non-manifold vertices, mixed orientation. */
stc_status stc_load_hex_mesh(stc_context* ctx, size_t num_nodes, const double* xyz,
                             size_t num_hexes, const uint32_t* hex_nodes);
/* Replaces the current mesh by a quad surface copied from the arrays (checked for indices,
 * repeated nodes and coordinates; surface checks happen when weaving). */
stc_status stc_load_surface(stc_context* ctx, size_t num_nodes, const double* xyz,
                            size_t num_quads, const uint32_t* quad_nodes);

typedef enum stc_file_format {
  STC_FORMAT_AUTO = 0, /* by extension: .exo/.e/.g/.ex2/.nc Exodus, .obj, .off; else by content */
  STC_FORMAT_EXODUS = 1,
  STC_FORMAT_OBJ = 2,
  STC_FORMAT_OFF = 3
} stc_file_format;

/* Reads a mesh file into the current mesh: Exodus II HEX8 blocks and SHELL4/QUAD4 blocks
 * (files from the exodus library or meshio), OBJ or OFF quad surfaces. If the file holds
 * hexes, the STC is built as by stc_load_hex_mesh. path is read only during the call. */
stc_status stc_read_mesh(stc_context* ctx, const char* path, stc_file_format format);

typedef struct stc_mesh_info {
  size_t struct_size; /* sizeof(stc_mesh_info), set by the caller */
  size_t nodes, hexes, quads, blocks;
  double bbox_min[3], bbox_max[3];
} stc_mesh_info;
stc_status stc_get_mesh_info(stc_context* ctx, stc_mesh_info* info);

/* Copies node coordinates (3 per node) or connectivity (8 per hex, 4 per quad, 0-based) of
 * the current mesh into caller buffers; capacity and *count are in numbers of entities. */
stc_status stc_get_nodes(stc_context* ctx, double* xyz, size_t capacity, size_t* count);
stc_status stc_get_hexes(stc_context* ctx, uint32_t* hex_nodes, size_t capacity, size_t* count);
stc_status stc_get_quads(stc_context* ctx, uint32_t* quad_nodes, size_t capacity, size_t* count);

/* ---- Checking a finished hex mesh ------------------------------------------------------------ */
typedef struct stc_mesh_check {
  size_t struct_size;        /* sizeof(stc_mesh_check), set by the caller */
  int valid;                 /* 1: every combinatorial and boundary check passed */
  const char* message;       /* first failure naming the element/face/node, or "ok"; owned by
                                the context, valid until the next call on it */
  const char* first_failure; /* name of the first failed check ("none", "face_in_3plus_hexes", ...) */
  size_t hexes, nodes, boundary_quads;
  size_t degenerate_hexes, faces_in_3plus_hexes, hex_pairs_sharing_2plus_faces;
  size_t bad_edges, bad_boundary_edges, bad_vertex_links;
  long long euler, boundary_euler; /* V-E+F-C of the mesh, V-E+F of its boundary */
  int has_surface;           /* a surface was given */
  size_t input_quads, input_quads_missing, extra_boundary_quads;
  /* Scaled Jacobian (min over the 8 corners of each hex); quality never makes valid 0. */
  double min_scaled_jacobian, max_scaled_jacobian, mean_scaled_jacobian;
  uint32_t worst_hex;        /* 0-based hex with the minimum */
  size_t inverted_hexes;     /* scaled Jacobian <= 0 */
  size_t hexes_below_0_2;
  size_t histogram[10];      /* 10 equal bins over [-1, 1] */
} stc_mesh_check;

/* Checks the hex mesh in file mesh_path (read without building its STC, so invalid meshes are
 * reported rather than refused) and, when surface_path is not NULL, that its boundary equals
 * that quad surface (nodes matched by coordinates). Returns STC_OK when the check ran (the
 * verdict is in out->valid); reading errors as stc_read_mesh. The current mesh is unchanged. */
stc_status stc_check_mesh_file(stc_context* ctx, const char* mesh_path, const char* surface_path,
                               stc_mesh_check* out);

/* ---- Interior node placement ------------------------------------------------------------------ */
typedef struct stc_smooth_options {
  size_t struct_size;            /* sizeof(stc_smooth_options) */
  /* Values are taken as given (0 skips a phase); options NULL means 20, 200 and 1e-3. */
  uint32_t laplacian_iterations; /* Gauss-Seidel Laplacian sweeps first */
  uint32_t max_iterations;       /* untangling + mean-ratio optimiser sweeps */
  double tolerance;              /* stop when no node moves more than this x its edge length;
                                    0 means 1e-3 */
  /* Added after 0.2; read only when struct_size covers them. A caller built against the
   * shorter struct (struct_size == offsetof(stc_smooth_options, max_seconds)) gets no limit;
   * any other struct_size below sizeof(stc_smooth_options) is STC_ERROR_INVALID_ARGUMENT. */
  double max_seconds;            /* wall-clock bound of the call (CLOCK_MONOTONIC); 0: none */
  double max_cpu_seconds;        /* bound on the calling thread's CPU time (the call runs on
                                    it only); 0: none. Both may be set: the first reached stops
                                    every phase (Laplacian, optimiser, untangling, max-min) */
} stc_smooth_options;

typedef struct stc_smooth_report {
  size_t struct_size;            /* sizeof(stc_smooth_report), set by the caller */
  double min_scaled_jacobian_before, min_scaled_jacobian_after;
  size_t inverted_before, inverted_after; /* hexes with scaled Jacobian <= 0 */
  size_t free_nodes;
  uint32_t laplacian_iterations, iterations;
  int converged;
  double seconds;
  /* Added after 0.1.0; a report whose struct_size ends before them is accepted, without them: */
  uint32_t untangle_iterations; /* untangling sweeps, run only when the optimiser left inverted
                                   hexes */
  int kept;                     /* the state returned, the best seen (fewest inverted hexes, then
                                   highest min): 0 the input, 1 after the Laplacian, 2 an
                                   untangling sweep, 3 the optimiser's end, 4 the optimiser's
                                   second run after untangling */
  size_t slide_nodes;           /* boundary nodes that slid on the input surface (below) */
  /* Added after 0.2 (the max-min pass); a report whose struct_size ends before them is
   * accepted, without them: */
  uint32_t maxmin_sweeps;       /* sweeps of the max-min pass (0 when no hex is below scaled
                                   Jacobian 0.1) */
  size_t maxmin_moves;          /* node moves it kept: each raised the worst corner around the
                                   moved nodes and inverted no corner that was positive */
} stc_smooth_report;

/* Moves the interior nodes of the current hex mesh (boundary nodes stay exactly where they are)
 * by Laplacian smoothing, then untangling and shape optimisation of the corner mean ratio, then,
 * if hexes are still inverted, untangling sweeps (Knupp's max(0, beta - det) per node) and the
 * optimiser again; last, a max-min pass moves the nodes of the hexes below scaled Jacobian 0.1
 * (one node, then a hex's nodes together) only where the worst corner around them rises, within
 * a bounded count of work. The result is never worse than the input: the best state seen is kept.
 * When the current mesh comes from stc_weave and wedge resolution changed its boundary, the
 * boundary nodes that are not input nodes (their coordinates are no input node's) slide on the
 * input surface instead of staying put; input nodes stay exactly at their input coordinates.
 * Inverted hexes that remain are reported in report->inverted_after, not as an error.
 * When options->max_seconds or max_cpu_seconds is reached the call fails with
 * STC_ERROR_LIMIT_EXCEEDED, its message naming the limit ("smoothing stopped at its time limit
 * of S s" or "... CPU time limit of S s"); the current mesh, its STC and the report are then
 * as they were before the call (nothing of the partial smoothing is kept). A negative or NaN
 * limit is STC_ERROR_INVALID_ARGUMENT.
 * options and report may be NULL. */
stc_status stc_smooth(stc_context* ctx, const stc_smooth_options* options, stc_smooth_report* report);

/* ---- Writing Exodus II --------------------------------------------------------------------- */
struct stc_weave_report; /* stc_weave.h */

typedef struct stc_write_options {
  size_t struct_size;   /* sizeof(stc_write_options) */
  int netcdf4;          /* 1: EX_NETCDF4 (HDF5-based) file; 0: classic 64-bit offset */
  int overwrite;        /* 1: replace an existing file; 0: fail with STC_ERROR_FILE_EXISTS */
  int qa_timestamp;     /* 1: real date/time in the QA record; 0: fixed, for byte-identical runs */
  int dual_variables;   /* 1: element variables sheet_1..3 and chord_1..3 (needs the STC) */
  const char* title;    /* NULL: "stc hex mesh"; read during the call only */
  /* ---- Added in stc 0.1 after the fields above; read only when struct_size covers them. A
   * caller built against the shorter struct (struct_size == offsetof(stc_write_options,
   * quality_variables)) keeps working and gets 0 / NULL for every field below. */
  int quality_variables; /* 1: element variable scaled_jacobian, per hex the minimum over its 8
                            corners of det(J) / (|e1| |e2| |e3|), the figure stc_check_mesh_file
                            reports; nothing is written for a mesh without hexes */
  int summary_info;     /* 1: info records "stc: hexes N", "stc: sheets N", "stc: chords N",
                            "stc: wedges formed N", "stc: wedges resolved N",
                            "stc: degree-2 2-cells removed N" and "stc: surface changed yes|no".
                            The last four come from weave_report; without one they say
                            "unknown" (the context does not know how a mesh it read was made) */
  const struct stc_weave_report* weave_report;
                        /* NULL, or the report that the stc_weave call which made the current
                            mesh filled (stc_smooth may have run since: it moves interior nodes
                            only). Owned by the caller and read during the call only; stc keeps
                            no pointer to it. Used with summary_info only: wedges formed is its
                            wedges_formed, wedges resolved wedges_collapsed + wedges_driven +
                            wedges_met, degree-2 2-cells removed degree2_removed, surface
                            changed surface_changed; a report whose struct_size ends before
                            those fields gives "unknown" for them. A report whose hexes, sheets
                            or chords differ from the current mesh's fails with
                            STC_ERROR_INVALID_ARGUMENT (nothing is written). */
} stc_write_options;

/* Writes the current hex mesh: one HEX8 block per block, coordinates and names, a side set
 * and a node set of the boundary, QA and info records, and the element variables the options
 * ask for (sheet_1..3, chord_1..3, then scaled_jacobian), at one time step 0.0. The file is
 * written to a temporary name beside path and renamed, so a failure never leaves a partial
 * file and never touches an existing one. options may be NULL (defaults: classic, no
 * overwrite, no timestamp, no element variables, no "stc:" summary records). */
stc_status stc_write_exodus(stc_context* ctx, const char* path, const stc_write_options* options);

#ifdef __cplusplus
}
#endif
#endif /* STC_MESH_H */
