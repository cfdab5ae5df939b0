// Folds (stc/weave/folds.h) of the weave of each surface given, as `stc weave` weaves it: the
// woven STC's and, after resolve_wedges, the mesh's; one JSON line per surface.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "stc/io/surface_io.h"
#include "stc/weave/folds.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"

using namespace stc;

namespace {

void print_count(const char* name, const FoldCount& c) {
  printf("\"%s\": {\"faces\": %zu, \"folds\": %zu, \"same_hex\": %zu, \"boundary_both\": %zu, "
         "\"boundary_one\": %zu, \"apex_nodes\": %zu, \"apex_surface\": %zu, "
         "\"duplicate_hexes\": %zu, \"max_node_hexes\": %zu}",
         name, c.faces, c.folds - c.same_hex, c.same_hex, c.boundary_both, c.boundary_one,
         c.apex_nodes, c.apex_surface, c.duplicate_hexes, c.max_node_hexes);
}

// The message as a JSON string field (quotes and backslashes escaped, control bytes dropped).
void print_message(const char* m) {
  printf(", \"message\": \"");
  for (; *m; ++m) {
    if (*m == '"' || *m == '\\') putchar('\\');
    if (static_cast<unsigned char>(*m) >= 0x20) putchar(*m);
  }
  putchar('"');
}

}  // namespace

int main(int argc, char** argv) {
  bool preserve = false, plain = false;
  int avoid = 0;
  double max_seconds = 300;
  int first = 1;
  for (; first < argc && argv[first][0] == '-'; ++first) {
    if (!strcmp(argv[first], "--preserve-surface")) preserve = true;
    else if (!strcmp(argv[first], "--plain")) plain = true;  // first closing, no trials
    else if (!strcmp(argv[first], "--avoid-folds") && first + 1 < argc)
      avoid = atoi(argv[++first]);
    else if (!strcmp(argv[first], "--max-seconds") && first + 1 < argc)
      max_seconds = atof(argv[++first]);
    else {
      fprintf(stderr, "usage: bench_folds [--preserve-surface] [--plain] [--avoid-folds 1|2] [--max-seconds S] "
                      "SURFACE.obj...\n");
      return 2;
    }
  }
  for (int i = first; i < argc; ++i) {
    Mesh m;
    Diag d;
    if (read_obj(argv[i], m, d) != Status::ok) {
      fprintf(stderr, "%s: %s\n", argv[i], d.message());
      continue;
    }
    ResolveOptions ro;
    ro.preserve_surface = preserve;
    ro.wedge.validate = true;
    WeaveOptions wo;
    wo.max_seconds = max_seconds;
    wo.avoid_folds = uint8_t(avoid);
    if (!plain) wo.resolve = &ro;
    Stc s;
    WeaveReport wr;
    const auto t0 = std::chrono::steady_clock::now();
    Status st = weave(m, wo, s, wr, d);
    const char* name = strrchr(argv[i], '/') ? strrchr(argv[i], '/') + 1 : argv[i];
    printf("{\"surface\": \"%s\", \"weave\": \"%s\"", name, status_name(st));
    if (st == Status::ok) {
      FoldCount woven;
      if (count_stc_folds(s, m.xyz.size(), woven, nullptr, 0, d) != Status::ok) return 1;
      printf(", \"hexes\": %zu, \"wedges\": %zu, \"fold_refusals\": %zu, ", wr.hexes, wr.wedges,
             wr.fold_refusals);
      print_count("woven", woven);
      Status rs = Status::ok;
      ResolutionReport rr;
      if (wr.wedges) rs = resolve_wedges(s, ro, rr, d);
      printf(", \"resolve\": \"%s\", \"surface_changed\": %d, \"invalid_steps_undone\": %u, "
             "\"invalid_finishes\": %u", status_name(rs), rs == Status::ok && !rr.changes.empty(),
             rr.invalid_steps_undone, rr.invalid_finishes);
      if (rs != Status::ok) print_message(d.message());
      if (rs == Status::ok) {
        FoldCount res;
        if (count_stc_folds(s, m.xyz.size(), res, nullptr, 0, d) != Status::ok) return 1;
        printf(", ");
        print_count("resolved", res);
      }
    }
    printf(", \"seconds\": %.2f}\n",
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    fflush(stdout);
  }
  return 0;
}
