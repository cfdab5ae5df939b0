// Benchmark of Whisker Weaving through the C API (issue 4): stc_weave on n^3 box surfaces
// (10^3 .. 100^3: 600 .. 60,000 surface quads, 1,000 .. 1,000,000 hexes) and on the shared gmsh
// surfaces. Prints per surface: surface quads, hexes, weave seconds (wall and thread CPU),
// hexes/s, peak bytes per hex and the ratio of hexes/s to the 10^3 box measured first in the
// same process (the weave is expected to be linear: a ratio near 1 at every size).
//
// Peak memory is the context's own byte accounting: the context is created with a host
// allocator that counts the bytes stc asks for (stc::Alloc passes its sizes through unchanged),
// and the peak of live bytes during stc_weave (the loaded surface included, the context object
// itself not) is divided by the hexes.
//
// Usage: bench_weave [--sizes 10,20,40,60,80,100] [--max-seconds S] [--no-gmsh] [--weave-only]
//                    [--phases R]
//   --max-seconds S  limit for every weave (default: none for boxes, 30 for gmsh surfaces)
//   --phases R       instead: the boxes of --sizes woven R times each through the C++ API, with
//                    the thread CPU time of each phase (the weave proper, the dual build, the
//                    final check_stc), the median of the R runs
#include <time.h>

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>
#include <algorithm>
#include <string>
#include <vector>

#include "stc/check/check.h"
#include "stc/stc.h"
#include "stc/weave/weave.h"
#include "tests/support/counting_heap.h"
#include "tests/support/weave_surfaces.h"

namespace {

double now() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
double cpu_now() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

using testheap::Heap;

bool g_end_to_end = true;

struct Result {
  stc_status status = STC_OK;
  std::string message;
  size_t quads = 0, hexes = 0;
  double wall = 0, cpu = 0, peak_bytes = 0;
  // End to end after the weave: smoothing (stc_smooth), the Exodus file with every variable and
  // record (stc_write_exodus), and the check of the written file (stc_check_mesh_file); the
  // peak over the whole pipeline.
  double smooth = 0, write = 0, check = 0, e2e_peak_bytes = 0;
  unsigned smooth_iterations = 0;
  bool e2e = false;
};

// Loads a surface into a fresh context (load_fn), weaves it and measures.
template <class Load>
Result run_once(Load load_fn, double max_seconds) {
  Result r;
  Heap heap;
  stc_allocator al = testheap::allocator_of(&heap);
  stc_context_options co;
  std::memset(&co, 0, sizeof co);
  co.struct_size = sizeof co;
  co.allocator = &al;
  stc_context* ctx = nullptr;
  if (stc_context_create(&co, &ctx) != STC_OK) {
    r.status = STC_ERROR_OUT_OF_MEMORY;
    r.message = "could not create a context";
    return r;
  }
  const size_t context_bytes = heap.live;  // the context object, outside its own accounting
  r.status = load_fn(ctx);
  if (r.status == STC_OK) {
    stc_mesh_info info;
    std::memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    if (stc_get_mesh_info(ctx, &info) == STC_OK) r.quads = info.quads;
    stc_weave_options o;
    std::memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.allow_wedges = 1;
    o.max_seconds = max_seconds;
    stc_weave_report rep;
    std::memset(&rep, 0, sizeof rep);
    rep.struct_size = sizeof rep;
    heap.peak = heap.live;
    const double c0 = cpu_now(), t0 = now();
    r.status = stc_weave(ctx, &o, &rep);
    r.wall = now() - t0;
    r.cpu = cpu_now() - c0;
    r.peak_bytes = double(heap.peak - context_bytes);
    r.hexes = rep.hexes;
    if (r.status == STC_OK && g_end_to_end) {
      stc_smooth_report sr;
      std::memset(&sr, 0, sizeof sr);
      sr.struct_size = sizeof sr;
      double t = now();
      stc_status st = stc_smooth(ctx, nullptr, &sr);
      r.smooth = now() - t;
      r.smooth_iterations = sr.iterations;
      char path[256];
      snprintf(path, sizeof path, "/tmp/bench_weave_%ld.exo", (long)getpid());
      stc_write_options wo;
      std::memset(&wo, 0, sizeof wo);
      wo.struct_size = sizeof wo;
      wo.overwrite = 1;
      wo.dual_variables = 1;
      wo.quality_variables = 1;
      wo.summary_info = 1;
      wo.weave_report = &rep;
      t = now();
      if (st == STC_OK) st = stc_write_exodus(ctx, path, &wo);
      r.write = now() - t;
      stc_mesh_check mc;
      std::memset(&mc, 0, sizeof mc);
      mc.struct_size = sizeof mc;
      t = now();
      if (st == STC_OK) st = stc_check_mesh_file(ctx, path, nullptr, &mc);
      r.check = now() - t;
      remove(path);
      r.e2e_peak_bytes = double(heap.peak - context_bytes);
      r.e2e = st == STC_OK;
      if (st != STC_OK) r.status = st;
    }
  }
  if (r.status != STC_OK) r.message = stc_errmsg(ctx);
  stc_context_destroy(ctx);
  return r;
}

// Best (shortest wall time) of `repeats` runs; small inputs are repeated so that the baseline
// is not one cold run.
template <class Load>
Result run(Load load_fn, double max_seconds, int repeats = 1) {
  Result best = run_once(load_fn, max_seconds);
  for (int i = 1; i < repeats && best.status == STC_OK; ++i) {
    const Result r = run_once(load_fn, max_seconds);
    if (r.status == STC_OK && r.wall < best.wall) best = r;
  }
  return best;
}

// Repeats for an n^3 box: best of 3 up to 20^3.
int box_repeats(int n) { return n <= 20 ? 3 : 1; }

stc_status load_box(stc_context* ctx, int n) {
  stc::Mesh m;
  weave_test::make_box_surface(n, n, n, m);
  std::vector<double> xyz;
  std::vector<uint32_t> quads;
  xyz.reserve(3 * m.xyz.size());
  quads.reserve(4 * m.quads.size());
  for (stc::NodeId v : m.xyz.ids()) xyz.insert(xyz.end(), {m.xyz[v].x, m.xyz[v].y, m.xyz[v].z});
  for (stc::QuadId q : m.quads.ids())
    for (int i = 0; i < 4; ++i) quads.push_back(m.quads[q].n[i].idx());
  return stc_load_surface(ctx, xyz.size() / 3, xyz.data(), quads.size() / 4, quads.data());
}

void print_header() {
  printf("%-22s %8s %9s %9s %9s %10s %10s %10s %7s %7s  %s\n", "surface", "quads", "hexes",
         "weave s", "cpu s", "hexes/s", "hex/s cpu", "peak B/hex", "vs 10^3", "cpu vs", "status");
}

struct Rates {
  double wall = 0, cpu = 0;  // hexes per second of the baseline
};

void print_row(const char* name, const Result& r, const Rates& base) {
  if (r.status != STC_OK && r.hexes == 0) {
    printf("%-22s %8zu %9s %9.3f %9.3f %10s %10s %10s %7s %7s  %s: %s\n", name, r.quads, "-",
           r.wall, r.cpu, "-", "-", "-", "-", "-", stc_status_name(r.status), r.message.c_str());
    return;
  }
  const double rate = r.wall > 0 ? double(r.hexes) / r.wall : 0;
  const double cpu_rate = r.cpu > 0 ? double(r.hexes) / r.cpu : 0;
  char ratio[32] = "-", cpu_ratio[32] = "-";
  if (base.wall > 0) snprintf(ratio, sizeof ratio, "%.2f", rate / base.wall);
  if (base.cpu > 0) snprintf(cpu_ratio, sizeof cpu_ratio, "%.2f", cpu_rate / base.cpu);
  printf("%-22s %8zu %9zu %9.3f %9.3f %10.0f %10.0f %10.1f %7s %7s  %s", name, r.quads, r.hexes,
         r.wall, r.cpu, rate, cpu_rate, r.hexes ? r.peak_bytes / double(r.hexes) : 0.0, ratio,
         cpu_ratio, r.status == STC_OK ? "ok" : stc_status_name(r.status));
  if (r.e2e)
    printf("  | e2e %.3f s = weave + smooth %.3f (%u it, %.0f ns/it/hex) + write %.3f + check %.3f; "
           "peak %.1f B/hex",
           r.wall + r.smooth + r.write + r.check, r.smooth, r.smooth_iterations,
           r.smooth_iterations && r.hexes ? 1e9 * r.smooth / r.smooth_iterations / double(r.hexes) : 0.0,
           r.write, r.check, r.hexes ? r.e2e_peak_bytes / double(r.hexes) : 0.0);
  printf("\n");
}

// One box woven through the C++ API without the final check; then the dual is built again and
// checked, each timed: the weave proper is the first time minus the dual build.
struct Phases {
  double weave = 0, dual = 0, check = 0, peak_bytes = 0, check_peak_bytes = 0;
  size_t hexes = 0;
  bool ok = false;
};

Phases phases_once(int n) {
  Phases p;
  stc::Mesh m;
  weave_test::make_box_surface(n, n, n, m);
  Heap heap;
  stc::HostAllocator host;
  host.user = &heap;
  host.alloc = testheap::heap_alloc;
  host.realloc = testheap::heap_realloc;
  host.free = testheap::heap_free;
  stc::Alloc al(host);
  {
    stc::Stc out(al);
    stc::WeaveReport rep(al);
    stc::WeaveOptions wo;
    wo.check_result = false;
    stc::Diag d;
    heap.peak = heap.live;
    const size_t base = heap.live;
    double t = cpu_now();
    if (stc::weave(m, wo, out, rep, d) != stc::Status::ok) return p;
    const double total = cpu_now() - t;
    p.peak_bytes = double(heap.peak - base);
    t = cpu_now();
    if (stc::build_dual(out, d) != stc::Status::ok) return p;
    p.dual = cpu_now() - t;
    heap.peak = heap.live;
    t = cpu_now();
    if (stc::check_stc(out, stc::kCheckStrict, d) != stc::Status::ok) return p;
    p.check = cpu_now() - t;
    p.check_peak_bytes = double(heap.peak - base);
    p.weave = total - p.dual;
    p.hexes = out.num_hexes();
    p.ok = true;
  }
  return p;
}

int run_phases(const std::vector<int>& sizes, int repeats) {
  printf("%-10s %9s %9s %9s %9s %9s %10s %10s %10s\n", "box", "hexes", "weave s", "dual s",
         "check s", "total s", "hexes/s", "peak B/hex", "check B/hex");
  int failures = 0;
  for (int n : sizes) {
    std::vector<Phases> runs;
    for (int r = 0; r < repeats; ++r) {
      runs.push_back(phases_once(n));
      if (!runs.back().ok) break;
    }
    if (!runs.back().ok) {
      printf("box %d^3: failed\n", n);
      ++failures;
      continue;
    }
    const auto median = [&](double Phases::*f) {
      std::vector<double> v;
      for (const Phases& p : runs) v.push_back(p.*f);
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const double w = median(&Phases::weave), du = median(&Phases::dual),
                 c = median(&Phases::check), all = w + du + c;
    printf("box %-6d %9zu %9.3f %9.3f %9.3f %9.3f %10.0f %10.1f %10.1f\n", n, runs[0].hexes, w, du,
           c, all, double(runs[0].hexes) / all, runs[0].peak_bytes / double(runs[0].hexes),
           runs[0].check_peak_bytes / double(runs[0].hexes));
    fflush(stdout);
  }
  printf("thread CPU seconds, median of %d runs: weave = stc::weave without its final check minus "
         "the dual build; dual = build_dual of the result; check = check_stc (strict) of it; "
         "peak B/hex = peak live bytes of stc::weave / hexes; check B/hex = peak live bytes during "
         "check_stc (the woven STC and its dual included) / hexes\n", repeats);
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {10, 20, 40, 60, 80, 100};
  double max_seconds = -1;  // -1: defaults (none for boxes, 30 for gmsh)
  bool gmsh = true;
  int phase_repeats = 0;
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--sizes") && i + 1 < argc) {
      sizes.clear();
      for (char* s = argv[++i]; *s;) {
        char* end = nullptr;
        const long v = strtol(s, &end, 10);
        if (end == s || v <= 0 || v > 400) {
          fprintf(stderr, "bench_weave: bad --sizes list '%s'\n", argv[i]);
          return 2;
        }
        sizes.push_back(int(v));
        s = *end == ',' ? end + 1 : end;
      }
    } else if (!strcmp(argv[i], "--max-seconds") && i + 1 < argc) {
      max_seconds = atof(argv[++i]);
      if (max_seconds < 0) {
        fprintf(stderr, "bench_weave: --max-seconds must be >= 0\n");
        return 2;
      }
    } else if (!strcmp(argv[i], "--no-gmsh")) {
      gmsh = false;
    } else if (!strcmp(argv[i], "--weave-only")) {
      g_end_to_end = false;
    } else if (!strcmp(argv[i], "--phases") && i + 1 < argc) {
      phase_repeats = atoi(argv[++i]);
      if (phase_repeats < 1) {
        fprintf(stderr, "bench_weave: --phases needs a count >= 1\n");
        return 2;
      }
    } else {
      fprintf(stderr, "usage: %s [--sizes 10,20,40,60,80,100] [--max-seconds S] [--no-gmsh] [--weave-only] [--phases R]\n",
              argv[0]);
      return 2;
    }
  }
  if (phase_repeats) return run_phases(sizes, phase_repeats);
  const double box_limit = max_seconds < 0 ? 0 : max_seconds;
  const double gmsh_limit = max_seconds < 0 ? 30 : max_seconds;

  print_header();
  // The baseline: the 10^3 box, first, in this process (also when --sizes leaves it out).
  int failures = 0;
  const Result base = run([](stc_context* c) { return load_box(c, 10); }, box_limit, box_repeats(10));
  Rates base_rate;
  if (base.status == STC_OK && base.wall > 0) base_rate.wall = double(base.hexes) / base.wall;
  if (base.status == STC_OK && base.cpu > 0) base_rate.cpu = double(base.hexes) / base.cpu;
  bool base_printed = false;
  for (int n : sizes) {
    char name[32];
    snprintf(name, sizeof name, "box %d^3", n);
    const Result r =
        (n == 10 && !base_printed)
            ? base
            : run([n](stc_context* c) { return load_box(c, n); }, box_limit, box_repeats(n));
    if (n == 10) base_printed = true;
    print_row(name, r, base_rate);
    if (r.status != STC_OK || r.hexes != size_t(n) * n * n) ++failures;
    fflush(stdout);
  }
  if (!base_printed) print_row("box 10^3 (baseline)", base, base_rate);

  if (gmsh) {
    const std::string dir = std::string(STC_SHARED_DIR) + "/surfaces/gmsh";
    std::vector<std::string> files = weave_test::list_files(dir, "", "_fine.obj");
    for (const std::string& f : weave_test::list_files(dir, "", "_coarse.obj")) files.push_back(f);
    if (files.empty()) printf("gmsh surfaces: none in %s\n", dir.c_str());
    for (const std::string& f : files) {
      const Result r = run(
          [&f](stc_context* c) { return stc_read_mesh(c, f.c_str(), STC_FORMAT_AUTO); }, gmsh_limit);
      print_row(weave_test::base_name(f).c_str(), r, base_rate);
      fflush(stdout);
    }
  }
  printf(
      "weave s = wall time of stc_weave (surface checks, weaving, STC validation, mesh; best of 3 "
      "up to 20^3); cpu s = its thread CPU time (without the time other processes on a shared "
      "machine take); hexes/s from wall time, hex/s cpu from CPU time; peak B/hex = peak live "
      "bytes of the context's allocator during stc_weave (loaded surface included) / hexes; "
      "vs 10^3 = hexes/s relative to the 10^3 box woven first in this process, cpu vs = the same "
      "from CPU time; e2e (unless --weave-only) = weave, then stc_smooth, stc_write_exodus of "
      "every variable and record, and stc_check_mesh_file, each timed, with the peak over them; "
      "limits: boxes %g s, gmsh %g s (0: none)\n",
      box_limit, gmsh_limit);
  return failures ? 1 : 0;
}
