/* stc: the command-line tool, written against the public C header only.
 * Exit codes: 0 success, 1 the algorithm could not produce a result, 2 bad input or usage. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "stc/stc.h"

static const char* kUsage =
    "usage: stc <command> [args]\n"
    "  stc convert IN OUT.exo [--netcdf4] [--force] [--dual-vars] [--quality-vars]\n"
    "        [--summary-info]   read IN (Exodus II, OBJ, OFF) and write it as Exodus II;\n"
    "        element variables sheet_1..3, chord_1..3 / scaled_jacobian, \"stc:\" info records\n"
    "  stc weave SURFACE -o OUT.exo [--json] [--force] [--netcdf4] [--no-smooth]\n"
    "        [--max-seconds S] [--max-cpu-seconds S] [--validate-each-step]\n"
    "        [--resolve auto|collapse|drive|none]\n"
    "        [--preserve-surface] [--surface-out SURFACE.obj] [--boundary-pillow auto|off|always]\n"
    "        [--pillow-layers N] [--reweave-cavity]\n"
    "        Whisker Weaving of a closed quad surface into a hex mesh, smoothed, checked, written\n"
    "        with sheet_1..3, chord_1..3, scaled_jacobian and \"stc:\" info records\n"
    "  stc coarsen MESH.exo --face ELEM:SIDE -o OUT.exo [--json] [--force]\n"
    "        collapse a face and the wedge it forms along its base chord\n"
    "  stc refine MESH.exo --edges N1,N2,N3 [--direction straight|left|right] -o OUT.exo\n"
    "        [--json] [--force]   open two surface edges into a face and drive the wedge\n"
    "  stc info IN [--json]        nodes, hexes, quads, blocks, bounding box\n"
    "  stc dual MESH [--json]      STC of a hex mesh: sheets, chords, loops; validated\n"
    "  stc sheets MESH --svg DIR   one SVG sheet diagram per sheet, and DIR/index.html\n"
    "  stc check MESH [--surface SURFACE] [--json]\n"
    "        combinatorial validity of a hex mesh, its boundary against SURFACE, and quality\n"
    "  stc version\n";

/* Bad input and usage give 2; statuses meaning "no result could be produced" give 1. */
static int exit_code(stc_status s) {
  switch (s) {
    case STC_OK: return 0;
    case STC_ERROR_WEAVE_FAILED:
    case STC_ERROR_INVALID_STC:
    case STC_ERROR_CANCELLED:
    case STC_ERROR_LIMIT_EXCEEDED:
    case STC_ERROR_WEDGE_STUCK:
    case STC_ERROR_OUT_OF_MEMORY:
    case STC_ERROR_IO:
    case STC_ERROR_UNSUPPORTED: return 1;
    default: return 2;
  }
}

static int report(stc_context* ctx, stc_status s, const char* what) {
  fprintf(stderr, "stc %s: %s: %s\n", what, stc_status_name(s), stc_errmsg(ctx));
  return exit_code(s);
}

/* As report(), naming the input file when the library's message does not start with it. */
static int report_file(stc_context* ctx, stc_status s, const char* what, const char* file) {
  const char* msg = stc_errmsg(ctx);
  if (strncmp(msg, file, strlen(file)) == 0) return report(ctx, s, what);
  fprintf(stderr, "stc %s: %s: %s: %s\n", what, file, stc_status_name(s), msg);
  return exit_code(s);
}

static int usage_error(const char* msg) {
  fprintf(stderr, "stc: %s\n%s", msg, kUsage);
  return 2;
}

static int has_flag(int argc, char** argv, const char* flag) {
  for (int i = 0; i < argc; ++i)
    if (strcmp(argv[i], flag) == 0) return 1;
  return 0;
}

static const char* flag_value(int argc, char** argv, const char* flag) {
  for (int i = 0; i + 1 < argc; ++i)
    if (strcmp(argv[i], flag) == 0) return argv[i + 1];
  return NULL;
}

/* Positional argument k (0-based), skipping flags and their values. */
static const char* positional(int argc, char** argv, int k, const char* const* valued_flags) {
  for (int i = 0; i < argc; ++i) {
    if (argv[i][0] == '-' && argv[i][1] == '-') {
      for (const char* const* f = valued_flags; f && *f; ++f)
        if (strcmp(argv[i], *f) == 0) {
          ++i;
          break;
        }
      continue;
    }
    if (k-- == 0) return argv[i];
  }
  return NULL;
}

/* Checks that every --flag is one the command knows. */
static int check_flags(int argc, char** argv, const char* const* known) {
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "--", 2) != 0) continue;
    int ok = 0;
    for (const char* const* f = known; *f; ++f)
      if (strcmp(argv[i], *f) == 0) ok = 1;
    if (!ok) {
      fprintf(stderr, "stc: unknown option %s\n%s", argv[i], kUsage);
      return 0;
    }
  }
  return 1;
}

/* stc_smooth_report.kept as a word for the JSON. */
static const char* kept_name(int kept) {
  static const char* const names[] = {"input", "laplacian", "untangling", "optimiser",
                                      "optimiser after untangling"};
  return kept >= 0 && kept <= 4 ? names[kept] : "unknown";
}

static void json_string(const char* s) {
  putchar('"');
  for (; *s; ++s) {
    const unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') printf("\\%c", c);
    else if (c < 0x20) printf("\\u%04x", c);
    else putchar(c);
  }
  putchar('"');
}

static int cmd_convert(stc_context* ctx, int argc, char** argv) {
  static const char* const known[] = {"--netcdf4", "--force", "--dual-vars", "--quality-vars",
                                      "--summary-info", NULL};
  if (!check_flags(argc, argv, known)) return 2;
  const char* in = positional(argc, argv, 0, NULL);
  const char* out = positional(argc, argv, 1, NULL);
  if (!in || !out) return usage_error("convert needs IN and OUT.exo");
  stc_status s = stc_read_mesh(ctx, in, STC_FORMAT_AUTO);
  if (s != STC_OK) return report(ctx, s, "convert");
  stc_write_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.netcdf4 = has_flag(argc, argv, "--netcdf4");
  o.overwrite = has_flag(argc, argv, "--force");
  o.dual_variables = has_flag(argc, argv, "--dual-vars");
  o.quality_variables = has_flag(argc, argv, "--quality-vars");
  o.summary_info = has_flag(argc, argv, "--summary-info"); /* no weave report: history "unknown" */
  s = stc_write_exodus(ctx, out, &o);
  if (s != STC_OK) return report(ctx, s, "convert");
  stc_mesh_info mi;
  memset(&mi, 0, sizeof mi);
  mi.struct_size = sizeof mi;
  stc_get_mesh_info(ctx, &mi);
  fprintf(stderr, "stc convert: wrote %s (%zu nodes, %zu hexes, %zu quads)\n", out, mi.nodes,
          mi.hexes, mi.quads);
  return 0;
}

static int cmd_info(stc_context* ctx, int argc, char** argv) {
  static const char* const known[] = {"--json", NULL};
  if (!check_flags(argc, argv, known)) return 2;
  const char* in = positional(argc, argv, 0, NULL);
  if (!in) return usage_error("info needs IN");
  stc_status s = stc_read_mesh(ctx, in, STC_FORMAT_AUTO);
  if (s != STC_OK) return report(ctx, s, "info");
  stc_mesh_info mi;
  memset(&mi, 0, sizeof mi);
  mi.struct_size = sizeof mi;
  s = stc_get_mesh_info(ctx, &mi);
  if (s != STC_OK) return report(ctx, s, "info");
  if (has_flag(argc, argv, "--json")) {
    printf("{\"file\": ");
    json_string(in);
    printf(", \"nodes\": %zu, \"hexes\": %zu, \"quads\": %zu, \"blocks\": %zu, "
           "\"bbox_min\": [%.17g, %.17g, %.17g], \"bbox_max\": [%.17g, %.17g, %.17g]}\n",
           mi.nodes, mi.hexes, mi.quads, mi.blocks, mi.bbox_min[0], mi.bbox_min[1],
           mi.bbox_min[2], mi.bbox_max[0], mi.bbox_max[1], mi.bbox_max[2]);
  } else {
    printf("%s\n  nodes  %zu\n  hexes  %zu\n  quads  %zu\n  blocks %zu\n"
           "  bbox   [%g %g %g] - [%g %g %g]\n",
           in, mi.nodes, mi.hexes, mi.quads, mi.blocks, mi.bbox_min[0], mi.bbox_min[1],
           mi.bbox_min[2], mi.bbox_max[0], mi.bbox_max[1], mi.bbox_max[2]);
  }
  return 0;
}

static int cmd_dual(stc_context* ctx, int argc, char** argv) {
  static const char* const known[] = {"--json", NULL};
  if (!check_flags(argc, argv, known)) return 2;
  const char* in = positional(argc, argv, 0, NULL);
  if (!in) return usage_error("dual needs MESH");
  stc_status s = stc_read_mesh(ctx, in, STC_FORMAT_AUTO);
  if (s != STC_OK) return report(ctx, s, "dual");
  stc_dual_counts c;
  memset(&c, 0, sizeof c);
  c.struct_size = sizeof c;
  s = stc_get_dual_counts(ctx, &c);
  if (s != STC_OK) return report(ctx, s, "dual");
  const stc_status chk = stc_check(ctx);
  char checkmsg[1024];
  snprintf(checkmsg, sizeof checkmsg, "%s", chk == STC_OK ? "" : stc_errmsg(ctx));
  if (has_flag(argc, argv, "--json")) {
    printf("{\"file\": ");
    json_string(in);
    printf(", \"hexes\": %zu, \"faces\": %zu, \"edges\": %zu, \"nodes\": %zu, "
           "\"sheets\": %zu, \"chords\": %zu, \"open_chords\": %zu, \"blind_chords\": %zu, "
           "\"self_intersecting_sheets\": %zu, \"self_intersecting_chords\": %zu, "
           "\"loops\": %zu, \"boundary_quads\": %zu, \"valid\": %s, \"check\": ",
           c.centroids, c.stc_edges, c.two_cells, c.three_cells, c.sheets, c.chords,
           c.open_chords, c.blind_chords, c.self_intersecting_sheets,
           c.self_intersecting_chords, c.loops, c.boundary_quads,
           chk == STC_OK ? "true" : "false");
    json_string(checkmsg);
    printf("}\n");
  } else {
    printf("%s\n  centroids (hexes)   %zu\n  STC edges (faces)   %zu\n  2-cells (edges)     %zu\n"
           "  3-cells (nodes)     %zu\n  sheets              %zu (%zu self-intersecting)\n"
           "  chords              %zu (%zu open, %zu blind, %zu self-intersecting)\n"
           "  loops               %zu on %zu boundary quads\n  validator           %s\n",
           in, c.centroids, c.stc_edges, c.two_cells, c.three_cells, c.sheets,
           c.self_intersecting_sheets, c.chords, c.open_chords, c.blind_chords,
           c.self_intersecting_chords, c.loops, c.boundary_quads,
           chk == STC_OK ? "ok" : checkmsg);
  }
  if (chk != STC_OK) {
    fprintf(stderr, "stc dual: %s: %s\n", stc_status_name(chk), checkmsg);
    return 1;
  }
  return 0;
}

static int cmd_sheets(stc_context* ctx, int argc, char** argv) {
  static const char* const known[] = {"--svg", NULL};
  static const char* const valued[] = {"--svg", NULL};
  if (!check_flags(argc, argv, known)) return 2;
  const char* in = positional(argc, argv, 0, valued);
  const char* dir = flag_value(argc, argv, "--svg");
  if (!in || !dir) return usage_error("sheets needs MESH and --svg DIR");
  stc_status s = stc_read_mesh(ctx, in, STC_FORMAT_AUTO);
  if (s != STC_OK) return report(ctx, s, "sheets");
  s = stc_write_sheet_diagrams(ctx, dir);
  if (s != STC_OK) return report(ctx, s, "sheets");
  fprintf(stderr, "stc sheets: wrote %s/index.html\n", dir);
  return 0;
}

static int cmd_check(stc_context* ctx, int argc, char** argv) {
  static const char* const known[] = {"--surface", "--json", NULL};
  static const char* const valued[] = {"--surface", NULL};
  if (!check_flags(argc, argv, known)) return 2;
  const char* in = positional(argc, argv, 0, valued);
  const char* surface = flag_value(argc, argv, "--surface");
  if (!in) return usage_error("check needs MESH");
  if (has_flag(argc, argv, "--surface") && !surface) return usage_error("--surface needs a file");
  stc_mesh_check r;
  memset(&r, 0, sizeof r);
  r.struct_size = sizeof r;
  const stc_status s = stc_check_mesh_file(ctx, in, surface, &r);
  if (s != STC_OK) return report(ctx, s, "check");
  if (has_flag(argc, argv, "--json")) {
    printf("{\"mesh\": ");
    json_string(in);
    printf(", \"surface\": ");
    if (surface) json_string(surface);
    else printf("null");
    printf(", \"valid\": %s, \"first_failure\": ", r.valid ? "true" : "false");
    json_string(r.first_failure);
    printf(", \"message\": ");
    json_string(r.message);
    printf(", \"hexes\": %zu, \"nodes\": %zu, \"boundary_quads\": %zu, "
           "\"degenerate_hexes\": %zu, \"faces_in_3plus_hexes\": %zu, "
           "\"hex_pairs_sharing_2plus_faces\": %zu, \"bad_edges\": %zu, "
           "\"bad_boundary_edges\": %zu, \"bad_vertex_links\": %zu, \"euler\": %lld, "
           "\"boundary_euler\": %lld",
           r.hexes, r.nodes, r.boundary_quads, r.degenerate_hexes, r.faces_in_3plus_hexes,
           r.hex_pairs_sharing_2plus_faces, r.bad_edges, r.bad_boundary_edges,
           r.bad_vertex_links, r.euler, r.boundary_euler);
    if (r.has_surface)
      printf(", \"input_quads\": %zu, \"input_quads_missing\": %zu, \"extra_boundary_quads\": %zu",
             r.input_quads, r.input_quads_missing, r.extra_boundary_quads);
    printf(", \"min_scaled_jacobian\": %.17g, \"max_scaled_jacobian\": %.17g, "
           "\"mean_scaled_jacobian\": %.17g, \"worst_hex\": %u, \"inverted_hexes\": %zu, "
           "\"hexes_below_0.2\": %zu, \"histogram\": [",
           r.min_scaled_jacobian, r.max_scaled_jacobian, r.mean_scaled_jacobian,
           r.worst_hex + 1, r.inverted_hexes, r.hexes_below_0_2);
    for (int k = 0; k < 10; ++k) printf("%s%zu", k ? ", " : "", r.histogram[k]);
    printf("]}\n");
  } else {
    printf("%s: %s (%s)\n  hexes %zu, boundary quads %zu\n"
           "  scaled Jacobian min %.4f (hex %u), mean %.4f, inverted %zu, below 0.2 %zu\n",
           in, r.valid ? "valid" : "INVALID", r.message, r.hexes, r.boundary_quads,
           r.min_scaled_jacobian, r.worst_hex + 1, r.mean_scaled_jacobian, r.inverted_hexes,
           r.hexes_below_0_2);
    printf("  histogram [-1,1] in 10 bins:");
    for (int k = 0; k < 10; ++k) printf(" %zu", r.histogram[k]);
    printf("\n");
  }
  return r.valid ? 0 : 1;
}

static int progress_quiet(void* user, double fraction, size_t hexes) {
  (void)user;
  (void)fraction;
  (void)hexes;
  return 0;
}

/* The weave's figures (wr up to its seconds) as JSON members, each after ", ". */
static void json_weave_figures(const stc_weave_report* wr) {
  printf(", \"volumes\": %zu, \"hexes\": %zu, \"nodes\": %zu, "
         "\"chords\": %zu, \"open_chords\": %zu, \"blind_chords\": %zu, \"sheets\": %zu, "
         "\"seams\": %zu, \"merges\": %zu, \"wedges_formed\": %zu, \"blind_created\": %zu, "
         "\"steps\": %zu, \"searches\": %zu, \"closings_tested\": %zu, "
         "\"closings_resolved\": %zu, \"closings_invalid\": %zu, \"weave_seconds\": %.6f",
         wr->volumes, wr->hexes, wr->nodes, wr->chords, wr->open_chords, wr->blind_chords,
         wr->sheets, wr->seams, wr->merges, wr->wedges_formed, wr->blind_created, wr->steps,
         wr->searches, wr->closings_tested, wr->closings_resolved, wr->closings_invalid,
         wr->seconds);
}

/* The resolution's counts: the first members of the "resolution" object. */
static void json_resolution_counts(const stc_weave_report* wr) {
  printf("\"wedges_collapsed\": %zu, \"wedges_driven\": %zu, "
         "\"wedges_met\": %zu, \"loop_cases\": {\"split\": %zu, \"keep\": %zu, \"splice\": %zu}, "
         "\"degree2_formed\": %zu, \"degree2_removed\": %zu, \"surface_quads_collapsed\": %zu, "
         "\"surface_quads_opened\": %zu, \"input_quads_removed\": %zu, "
         "\"boundary_quads_added\": %zu",
         wr->wedges_collapsed, wr->wedges_driven, wr->wedges_met, wr->loop_cases[1],
         wr->loop_cases[2], wr->loop_cases[3], wr->degree2_formed, wr->degree2_removed,
         wr->surface_quads_collapsed, wr->surface_quads_opened, wr->surface_quads_removed,
         wr->surface_quads_added);
}

/* The resolution's steps, its knot search and the wedges it left (1-based, as the message
 * names them; none on success), as members after ", ". */
static void json_resolution_more(const stc_weave_report* wr) {
  printf(", \"steps\": %zu, \"drives_undone\": %zu, \"knot_searched\": %s, "
         "\"knot_search_trials\": %zu, \"invalid_steps_undone\": %zu, "
         "\"invalid_finishes\": %zu, \"wedges_left\": %zu, \"wedges\": [",
         wr->resolve_steps, wr->drives_undone, wr->knot_searched ? "true" : "false",
         wr->knot_search_trials, wr->invalid_steps_undone, wr->invalid_finishes,
         wr->wedges_left);
  for (size_t k = 0; k < wr->wedges_left && k < STC_WEAVE_REPORT_WEDGES; ++k)
    printf("%s{\"hex\": %u, \"apex\": %u}", k ? ", " : "", wr->wedge_hex[k] + 1,
           wr->wedge_apex[k] + 1);
  printf("]");
}

/* With --json, a failure of stc_weave or after it (smoothing, the validator, writing, the final
 * check) still prints one JSON object, so that stdout is valid JSON whatever happens: the stage
 * that failed and the figures of what was done before (wr->stage says which stc_weave got to). */
static void json_weave_failure(const char* msg, const char* in, const char* stage, stc_status s,
                               const stc_weave_report* wr) {
  printf("{\"surface\": ");
  json_string(in);
  printf(", \"status\": \"%s\", \"stage\": \"%s\", \"message\": ", stc_status_name(s), stage);
  json_string(msg);
  if (wr->stage == STC_STAGE_NOT_WOVEN) {
    /* hexes: those made when a limit or a cancel stopped the weave (else 0) */
    printf(", \"hexes\": %zu, \"searches\": %zu, \"closings_tested\": %zu, "
           "\"closings_resolved\": %zu, \"closings_invalid\": %zu, \"weave_seconds\": %.6f",
           wr->hexes, wr->searches, wr->closings_tested, wr->closings_resolved,
           wr->closings_invalid, wr->seconds);
  } else {
    json_weave_figures(wr);
    printf(", \"resolution\": {");
    json_resolution_counts(wr);
    json_resolution_more(wr);
    printf("}");
    if (wr->stage >= STC_STAGE_RESOLVED) printf(", \"hexes_before_pillow\": %zu", wr->hexes_before_pillow);
  }
  printf("}\n");
}

static int weave_failed_after(stc_context* ctx, int json, const char* in, const char* stage,
                              stc_status s, const stc_weave_report* wr) {
  if (json) json_weave_failure(stc_errmsg(ctx), in, stage, s, wr);
  return report(ctx, s, "weave");
}

/* As weave_failed_after, with the command's own message instead of the library's. */
static int weave_failed_msg(int json, const char* in, const char* stage, stc_status s,
                            const char* msg, const stc_weave_report* wr) {
  if (json) json_weave_failure(msg, in, stage, s, wr);
  fprintf(stderr, "stc weave: %s: %s\n", stc_status_name(s), msg);
  return exit_code(s);
}

/* --max-seconds and --max-cpu-seconds bound the whole of `stc weave` from the start of
 * stc_weave: stc_weave gets them as given, stc_smooth what is left of them, and the steps that
 * take no limit (the validator, writing, the final check) are followed by a look at the clocks.
 * The CPU clock is the thread's, as stc_weave's (everything runs on this thread). */
typedef struct weave_limit {
  double max_wall, max_cpu; /* 0: none */
  double wall_end, cpu_end;
} weave_limit;

static double clock_seconds(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void limit_start(weave_limit* l, double max_wall, double max_cpu) {
  l->max_wall = max_wall;
  l->max_cpu = max_cpu;
  l->wall_end = max_wall > 0 ? clock_seconds(CLOCK_MONOTONIC) + max_wall : 0;
  l->cpu_end = max_cpu > 0 ? clock_seconds(CLOCK_THREAD_CPUTIME_ID) + max_cpu : 0;
}

/* What is left of a limit (0: not set; one passed leaves a tiny positive value, so that the
 * limit handed on is still set and ends at once). */
static double left_of(double max, double end, clockid_t id) {
  if (!(max > 0)) return 0;
  const double left = end - clock_seconds(id);
  return left > 1e-9 ? left : 1e-9;
}

/* The limit that has passed, described into buf ("time limit of S s", "CPU time limit of S s",
 * stc_weave's words), or NULL. */
static const char* limit_passed(const weave_limit* l, char* buf, size_t n) {
  if (l->max_wall > 0 && clock_seconds(CLOCK_MONOTONIC) > l->wall_end) {
    snprintf(buf, n, "time limit of %g s", l->max_wall);
    return buf;
  }
  if (l->max_cpu > 0 && clock_seconds(CLOCK_THREAD_CPUTIME_ID) > l->cpu_end) {
    snprintf(buf, n, "CPU time limit of %g s", l->max_cpu);
    return buf;
  }
  return NULL;
}

/* A limit passed before `stage` (or in it): the failure, nothing written; 0 when none passed. */
static int weave_limit_check(const weave_limit* l, int json, const char* in, const char* stage,
                             const char* when, const stc_weave_report* wr) {
  char what[64], msg[256];
  if (!limit_passed(l, what, sizeof what)) return 0;
  snprintf(msg, sizeof msg, "%s reached %s: nothing was written", what, when);
  return weave_failed_msg(json, in, stage, STC_ERROR_LIMIT_EXCEEDED, msg, wr);
}

static int cmd_weave(stc_context* ctx, int argc, char** argv) {
  static const char* const known[] = {"-o", "--json", "--force", "--netcdf4", "--no-smooth",
                                      "--max-seconds", "--max-cpu-seconds",
                                      "--validate-each-step", "--resolve",
                                      "--preserve-surface", "--surface-out", "--boundary-pillow",
                                      "--pillow-layers", "--reweave-cavity", NULL};
  static const char* const valued[] = {"-o", "--max-seconds", "--max-cpu-seconds", "--resolve",
                                       "--surface-out",
                                       "--boundary-pillow", "--pillow-layers", NULL};
  for (int i = 0; i < argc; ++i)
    if (strncmp(argv[i], "--", 2) == 0 || strcmp(argv[i], "-o") == 0) {
      int ok = 0;
      for (const char* const* f = known; *f; ++f)
        if (strcmp(argv[i], *f) == 0) ok = 1;
      if (!ok) {
        fprintf(stderr, "stc: unknown option %s\n%s", argv[i], kUsage);
        return 2;
      }
    }
  const char* in = NULL;
  for (int i = 0, k = 0; i < argc; ++i) {
    int is_valued = 0;
    for (const char* const* f = valued; *f; ++f)
      if (strcmp(argv[i], *f) == 0) is_valued = 1;
    if (is_valued) { ++i; continue; }
    if (argv[i][0] == '-') continue;
    if (k++ == 0) in = argv[i];
  }
  const char* out = flag_value(argc, argv, "-o");
  if (!in || !out) return usage_error("weave needs SURFACE and -o OUT.exo");
  const int json = has_flag(argc, argv, "--json");
  stc_weave_options wo;
  memset(&wo, 0, sizeof wo);
  wo.struct_size = sizeof wo;
  wo.allow_wedges = 1;
  wo.progress = progress_quiet;
  wo.validate_each_step = has_flag(argc, argv, "--validate-each-step");
  const char* ms = flag_value(argc, argv, "--max-seconds");
  if (ms) {
    char* end = NULL;
    wo.max_seconds = strtod(ms, &end);
    if (!end || *end || wo.max_seconds < 0) return usage_error("--max-seconds needs a number >= 0");
  }
  const char* mcs = flag_value(argc, argv, "--max-cpu-seconds");
  if (mcs) {
    char* end = NULL;
    wo.max_cpu_seconds = strtod(mcs, &end);
    if (!end || *end || !(wo.max_cpu_seconds >= 0))
      return usage_error("--max-cpu-seconds needs a number >= 0");
  }
  const char* rs = flag_value(argc, argv, "--resolve");
  if (rs) {
    if (strcmp(rs, "auto") == 0) wo.resolve = STC_RESOLVE_DRIVE_THEN_COLLAPSE;
    else if (strcmp(rs, "collapse") == 0) wo.resolve = STC_RESOLVE_COLLAPSE;
    else if (strcmp(rs, "drive") == 0) wo.resolve = STC_RESOLVE_DRIVE;
    else if (strcmp(rs, "none") == 0) wo.resolve = STC_RESOLVE_NONE;
    else return usage_error("--resolve takes auto, collapse, drive or none");
  }
  wo.preserve_surface = has_flag(argc, argv, "--preserve-surface");
  wo.reweave_cavity = has_flag(argc, argv, "--reweave-cavity");
  const char* bp = flag_value(argc, argv, "--boundary-pillow");
  if (bp) {
    if (strcmp(bp, "auto") == 0) wo.boundary_pillow = STC_PILLOW_WHEN_NEEDED;
    else if (strcmp(bp, "off") == 0) wo.boundary_pillow = STC_PILLOW_OFF;
    else if (strcmp(bp, "always") == 0) wo.boundary_pillow = STC_PILLOW_ALWAYS;
    else return usage_error("--boundary-pillow takes auto, off or always");
  }
  const char* pl = flag_value(argc, argv, "--pillow-layers");
  if (pl) {
    char* end = NULL;
    const long n = strtol(pl, &end, 10);
    if (!end || *end || n < 1 || n > 4) return usage_error("--pillow-layers needs a number 1..4");
    wo.pillow_layers = (int)n;
  }
  const char* surface_out = flag_value(argc, argv, "--surface-out");
  stc_status s = stc_read_mesh(ctx, in, STC_FORMAT_AUTO);
  if (s != STC_OK) return report(ctx, s, "weave");
  stc_weave_report wr;
  memset(&wr, 0, sizeof wr);
  wr.struct_size = sizeof wr;
  weave_limit lim;
  limit_start(&lim, wo.max_seconds, wo.max_cpu_seconds);
  s = stc_weave(ctx, &wo, &wr);
  if (s != STC_OK) {
    /* No output file is written: the JSON gives how far the weave got. */
    if (json) {
      const char* stage = wr.stage == STC_STAGE_NOT_WOVEN ? "weave"
                          : wr.stage == STC_STAGE_WOVEN   ? "resolve"
                                                          : "pillow";
      json_weave_failure(stc_errmsg(ctx), in, stage, s, &wr);
    }
    return report_file(ctx, s, "weave", in);
  }
  stc_smooth_report sr;
  memset(&sr, 0, sizeof sr);
  sr.struct_size = sizeof sr;
  const int smooth = !has_flag(argc, argv, "--no-smooth");
  int rc;
  if (smooth) {
    if ((rc = weave_limit_check(&lim, json, in, "smooth", "before the smoothing", &wr))) return rc;
    stc_smooth_options so;
    memset(&so, 0, sizeof so);
    so.struct_size = sizeof so;
    so.laplacian_iterations = 20; /* stc_smooth's defaults (options NULL) */
    so.max_iterations = 200;
    so.max_seconds = left_of(lim.max_wall, lim.wall_end, CLOCK_MONOTONIC);
    so.max_cpu_seconds = left_of(lim.max_cpu, lim.cpu_end, CLOCK_THREAD_CPUTIME_ID);
    s = stc_smooth(ctx, &so, &sr);
    if (s == STC_ERROR_LIMIT_EXCEEDED) {
      /* Its message names what was left; the command's names the limit given. */
      char what[64], msg[512];
      const int cpu = strstr(stc_errmsg(ctx), "CPU") != NULL;
      snprintf(what, sizeof what, cpu ? "CPU time limit of %g s" : "time limit of %g s",
               cpu ? lim.max_cpu : lim.max_wall);
      snprintf(msg, sizeof msg, "%s reached in the smoothing (%s): nothing was written", what,
               stc_errmsg(ctx));
      return weave_failed_msg(json, in, "smooth", s, msg, &wr);
    }
    if (s != STC_OK) return weave_failed_after(ctx, json, in, "smooth", s, &wr);
  }
  if ((rc = weave_limit_check(&lim, json, in, "validate", "before the validator", &wr))) return rc;
  s = stc_check(ctx);
  if (s != STC_OK) return weave_failed_after(ctx, json, in, "validate", s, &wr);
  if ((rc = weave_limit_check(&lim, json, in, "write", "before writing", &wr))) return rc;
  stc_write_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.netcdf4 = has_flag(argc, argv, "--netcdf4");
  o.overwrite = has_flag(argc, argv, "--force");
  o.dual_variables = 1;
  o.quality_variables = 1;
  o.summary_info = 1;
  o.weave_report = &wr; /* read during the call only */
  o.title = "stc weave";
  /* The mesh is written beside OUT under a temporary name, checked there, and renamed to OUT
   * only when the check ran within the limits: a limit reached in the check leaves OUT (and
   * --surface-out) as they were. Without --force an existing OUT fails here, untouched. */
  if (!o.overwrite && access(out, F_OK) == 0) {
    s = stc_write_exodus(ctx, out, &o); /* STC_ERROR_FILE_EXISTS, naming the file */
    if (s != STC_OK) return weave_failed_after(ctx, json, in, "write", s, &wr);
  }
  char tmp_out[4200];
  snprintf(tmp_out, sizeof tmp_out, "%s.%ld.tmp.exo", out, (long)getpid());
  const int overwrite = o.overwrite;
  o.overwrite = 1;
  s = stc_write_exodus(ctx, tmp_out, &o);
  o.overwrite = overwrite;
  if (s != STC_OK) { /* named as OUT: the temporary file is ours, not the user's */
    char msg[9000];
    snprintf(msg, sizeof msg, "%s: cannot be written (the mesh goes first to %s): %s", out,
             tmp_out, stc_errmsg(ctx));
    return weave_failed_msg(json, in, "write", s, msg, &wr);
  }
  /* The boundary the mesh must have: the input, or the surface as wedge resolution left it
   * (written to a temporary file beside the output; --surface-out gets it at the end). */
  const char* check_surface = in;
  char tmp_surface[4200];
  tmp_surface[0] = 0;
  if (wr.surface_changed) {
    snprintf(tmp_surface, sizeof tmp_surface, "%s.surface.%ld.obj", out, (long)getpid());
    s = stc_write_boundary_obj(ctx, tmp_surface, 1);
    if (s != STC_OK) {
      remove(tmp_out);
      return weave_failed_after(ctx, json, in, "write surface", s, &wr);
    }
    check_surface = tmp_surface;
  }
  stc_mesh_check mc;
  memset(&mc, 0, sizeof mc);
  mc.struct_size = sizeof mc;
  s = stc_check_mesh_file(ctx, tmp_out, check_surface, &mc);
  if (tmp_surface[0]) remove(tmp_surface);
  if (s != STC_OK) {
    remove(tmp_out);
    return weave_failed_after(ctx, json, in, "check", s, &wr);
  }
  if ((rc = weave_limit_check(&lim, json, in, "check", "in the final check", &wr))) {
    remove(tmp_out);
    return rc;
  }
  if (surface_out) {
    s = stc_write_boundary_obj(ctx, surface_out, overwrite);
    if (s != STC_OK) {
      remove(tmp_out);
      return weave_failed_after(ctx, json, in, "write surface", s, &wr);
    }
  }
  if (rename(tmp_out, out) != 0) {
    char msg[4400];
    snprintf(msg, sizeof msg, "%s: could not rename %s to it", out, tmp_out);
    remove(tmp_out);
    return weave_failed_msg(json, in, "write", STC_ERROR_IO, msg, &wr);
  }
  if (json) {
    printf("{\"surface\": ");
    json_string(in);
    printf(", \"output\": ");
    json_string(out);
    printf(", \"status\": \"STC_OK\"");
    json_weave_figures(&wr);
    /* The same figures as the file's "stc:" info records. */
    printf(", \"wedges_resolved\": %zu, \"degree2_removed\": %zu, \"surface_changed\": %s",
           wr.wedges_collapsed + wr.wedges_driven + wr.wedges_met, wr.degree2_removed,
           wr.surface_changed ? "true" : "false");
    printf(", \"resolution\": {");
    json_resolution_counts(&wr);
    printf(", \"surface_out\": ");
    if (surface_out) json_string(surface_out);
    else printf("null");
    json_resolution_more(&wr);
    printf("}");
    if (smooth)
      printf(", \"smooth\": {\"min_scaled_jacobian_before\": %.17g, \"inverted_before\": %zu, "
             "\"iterations\": %u, \"untangle_iterations\": %u, \"kept\": \"%s\", "
             "\"slide_nodes\": %zu, \"maxmin_sweeps\": %u, \"maxmin_moves\": %zu, "
             "\"seconds\": %.6f}",
             sr.min_scaled_jacobian_before, sr.inverted_before, sr.iterations,
             sr.untangle_iterations, kept_name(sr.kept), sr.slide_nodes, sr.maxmin_sweeps,
             sr.maxmin_moves, sr.seconds);
    printf(", \"pillow\": {\"mode\": \"%s\", \"layers\": %zu, \"hexes_before\": %zu, "
           "\"hexes_after\": %zu, \"boundary_bad_hexes\": %zu, \"trial_inverted\": %zu, "
           "\"trial_inverted_pillowed\": [%zu, %zu, %zu, %zu], \"trial_min_scaled_jacobian\": %.17g, "
           "\"trial_min_scaled_jacobian_pillowed\": [%.17g, %.17g, %.17g, %.17g], "
           "\"trial_seconds\": %.6f}",
           wo.boundary_pillow == STC_PILLOW_OFF      ? "off"
           : wo.boundary_pillow == STC_PILLOW_ALWAYS ? "always"
                                                     : "auto",
           wr.pillow_layers, wr.hexes_before_pillow, wr.hexes, wr.boundary_bad_hexes,
           wr.trial_inverted, wr.trial_inverted_pillowed[0], wr.trial_inverted_pillowed[1],
           wr.trial_inverted_pillowed[2], wr.trial_inverted_pillowed[3],
           wr.trial_min_scaled_jacobian, wr.trial_min_scaled_jacobian_pillowed[0],
           wr.trial_min_scaled_jacobian_pillowed[1], wr.trial_min_scaled_jacobian_pillowed[2],
           wr.trial_min_scaled_jacobian_pillowed[3], wr.trial_seconds);
    printf(", \"checked_against\": \"%s\"", wr.surface_changed ? "modified surface" : "input surface");
    printf(", \"mesh_valid\": %s, \"boundary_equals_surface\": %s, \"check\": ",
           mc.valid ? "true" : "false",
           (mc.has_surface && mc.input_quads_missing == 0 && mc.extra_boundary_quads == 0) ? "true" : "false");
    json_string(mc.message);
    printf(", \"min_scaled_jacobian\": %.17g, \"inverted_hexes\": %zu}\n",
           mc.min_scaled_jacobian, mc.inverted_hexes);
  }
  fprintf(stderr, "stc weave: wrote %s (%zu hexes, %zu sheets, %zu chords, %zu wedges; min scaled "
                  "Jacobian %.3f, %zu inverted; mesh %s)\n",
          out, wr.hexes, wr.sheets, wr.chords, wr.wedges_formed, mc.min_scaled_jacobian,
          mc.inverted_hexes, mc.valid ? "valid" : mc.message);
  if (!mc.valid) return 1;
  return 0;
}

static const char* loop_case_name(stc_loop_case c) {
  switch (c) {
    case STC_LOOP_SPLIT: return "split";
    case STC_LOOP_KEEP: return "keep";
    case STC_LOOP_SPLICE: return "splice";
    default: return "none";
  }
}

/* stc coarsen / stc refine: read, edit, check, write. */
static int cmd_edit(stc_context* ctx, int argc, char** argv, int coarsen) {
  static const char* const known_c[] = {"--face", "-o", "--json", "--force", NULL};
  static const char* const known_r[] = {"--edges", "--direction", "-o", "--json", "--force", NULL};
  static const char* const valued[] = {"--face", "--edges", "--direction", "-o", NULL};
  const char* const* known = coarsen ? known_c : known_r;
  const char* what = coarsen ? "coarsen" : "refine";
  const char* in = NULL;
  for (int i = 0; i < argc; ++i) {
    if (argv[i][0] == '-') {
      int ok = 0, is_valued = 0;
      for (const char* const* f = known; *f; ++f)
        if (strcmp(argv[i], *f) == 0) ok = 1;
      for (const char* const* f = valued; *f; ++f)
        if (strcmp(argv[i], *f) == 0) is_valued = 1;
      if (!ok) {
        fprintf(stderr, "stc: unknown option %s\n%s", argv[i], kUsage);
        return 2;
      }
      if (is_valued) ++i;
      continue;
    }
    if (!in) in = argv[i];
  }
  const char* out = flag_value(argc, argv, "-o");
  if (!in || !out) return usage_error(coarsen ? "coarsen needs MESH, --face and -o" : "refine needs MESH, --edges and -o");
  unsigned a = 0, b = 0, c = 0;
  stc_drive_direction dir = STC_DRIVE_STRAIGHT;
  if (coarsen) {
    const char* f = flag_value(argc, argv, "--face");
    char tail = 0;
    if (!f || sscanf(f, "%u:%u%c", &a, &b, &tail) != 2 || a == 0 || b < 1 || b > 6)
      return usage_error("--face needs ELEM:SIDE (1-based element, side 1..6)");
  } else {
    const char* e = flag_value(argc, argv, "--edges");
    char tail = 0;
    if (!e || sscanf(e, "%u,%u,%u%c", &a, &b, &c, &tail) != 3)
      return usage_error("--edges needs N1,N2,N3 (1-based nodes, N2 shared)");
    const char* d = flag_value(argc, argv, "--direction");
    if (d && strcmp(d, "left") == 0) dir = STC_DRIVE_LEFT;
    else if (d && strcmp(d, "right") == 0) dir = STC_DRIVE_RIGHT;
    else if (d && strcmp(d, "straight") != 0) return usage_error("--direction is straight, left or right");
  }
  stc_status s = stc_read_mesh(ctx, in, STC_FORMAT_AUTO);
  if (s != STC_OK) return report(ctx, s, what);
  stc_edit_report r;
  memset(&r, 0, sizeof r);
  r.struct_size = sizeof r;
  s = coarsen ? stc_coarsen(ctx, a, b, &r) : stc_refine(ctx, a, b, c, dir, &r);
  if (s != STC_OK) {
    if (s == STC_ERROR_WEDGE_STUCK)
      fprintf(stderr, "stc %s: stuck at hex %u (apex node %u) after %u drive steps\n", what,
              r.stuck_hex + 1, r.stuck_apex + 1, r.stuck_step);
    return report_file(ctx, s, what, in);
  }
  s = stc_check(ctx);
  if (s != STC_OK) return report(ctx, s, what);
  stc_write_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.overwrite = has_flag(argc, argv, "--force");
  o.dual_variables = 1;
  s = stc_write_exodus(ctx, out, &o);
  if (s != STC_OK) return report(ctx, s, what);
  stc_mesh_check mc;
  memset(&mc, 0, sizeof mc);
  mc.struct_size = sizeof mc;
  s = stc_check_mesh_file(ctx, out, NULL, &mc);
  if (s != STC_OK) return report(ctx, s, what);
  if (has_flag(argc, argv, "--json")) {
    printf("{\"mesh\": ");
    json_string(in);
    printf(", \"output\": ");
    json_string(out);
    printf(", \"hexes_before\": %zu, \"hexes_after\": %zu, \"quads_before\": %zu, "
           "\"quads_after\": %zu, \"sheets_before\": %zu, \"sheets_after\": %zu, "
           "\"loops_before\": %zu, \"loops_after\": %zu, \"steps\": %zu, \"wedges_formed\": %zu, "
           "\"first_loop_case\": \"%s\", \"last_loop_case\": \"%s\", \"degree2_found\": %zu, "
           "\"degree2_removed\": %zu, \"min_scaled_jacobian\": %.17g, \"inverted_hexes\": %zu, "
           "\"mesh_valid\": %s}\n",
           r.hexes_before, r.hexes_after, r.quads_before, r.quads_after, r.sheets_before,
           r.sheets_after, r.loops_before, r.loops_after, r.steps, r.wedges_formed,
           loop_case_name(r.first_case), loop_case_name(r.last_case), r.degree2_found,
           r.degree2_removed, mc.min_scaled_jacobian, mc.inverted_hexes,
           mc.valid ? "true" : "false");
  }
  fprintf(stderr, "stc %s: wrote %s (%zu -> %zu hexes, loops %zu -> %zu, cases %s/%s; min scaled "
                  "Jacobian %.3f; mesh %s)\n",
          what, out, r.hexes_before, r.hexes_after, r.loops_before, r.loops_after,
          loop_case_name(r.first_case), loop_case_name(r.last_case), mc.min_scaled_jacobian,
          mc.valid ? "valid" : mc.message);
  return mc.valid ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc < 2) return usage_error("no command given");
  const char* cmd = argv[1];
  if (strcmp(cmd, "version") == 0 || strcmp(cmd, "--version") == 0) {
    printf("stc %s\n", stc_version());
    return 0;
  }
  if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
    fputs(kUsage, stdout);
    return 0;
  }
  stc_context* ctx = NULL;
  if (stc_context_create(NULL, &ctx) != STC_OK) {
    fprintf(stderr, "stc: cannot create a context (out of memory)\n");
    return 1;
  }
  int rc;
  if (strcmp(cmd, "weave") == 0) rc = cmd_weave(ctx, argc - 2, argv + 2);
  else if (strcmp(cmd, "convert") == 0) rc = cmd_convert(ctx, argc - 2, argv + 2);
  else if (strcmp(cmd, "info") == 0) rc = cmd_info(ctx, argc - 2, argv + 2);
  else if (strcmp(cmd, "dual") == 0) rc = cmd_dual(ctx, argc - 2, argv + 2);
  else if (strcmp(cmd, "sheets") == 0) rc = cmd_sheets(ctx, argc - 2, argv + 2);
  else if (strcmp(cmd, "coarsen") == 0) rc = cmd_edit(ctx, argc - 2, argv + 2, 1);
  else if (strcmp(cmd, "refine") == 0) rc = cmd_edit(ctx, argc - 2, argv + 2, 0);
  else if (strcmp(cmd, "check") == 0) rc = cmd_check(ctx, argc - 2, argv + 2);
  else {
    fprintf(stderr, "stc: unknown command '%s'\n%s", cmd, kUsage);
    rc = 2;
  }
  stc_context_destroy(ctx);
  return rc;
}
