// Tests of smooth_mesh: a box stays exact, randomly tangled boxes and the shared gmsh sphere are
// untangled with the boundary fixed, determinism, input errors; results cross-checked by
// check_hex_mesh and ../shared/tools/hexcheck.py; the global untangler (untangle.h) on its own.
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "io_exodus/exodus_io.h"
#include "stc/geom/mesh_check.h"
#include "stc/geom/smooth.h"
#include "stc/geom/untangle.h"

using namespace stc;
using namespace stc::geom;

namespace {

void make_box(Mesh& m, int n) {
  m.clear();
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) REQUIRE(m.xyz.push_back(Vec3{double(i), double(j), double(k)}));
  auto id = [&](int i, int j, int k) { return NodeId(uint32_t(i + (n + 1) * (j + (n + 1) * k))); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Hex8 h{{id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                      id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                      id(i, j + 1, k + 1)}};
        REQUIRE(m.hexes.push_back(h));
      }
}

// splitmix64: the same perturbation on every platform.
struct Rng {
  uint64_t s;
  double uniform() {  // in [-1, 1)
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return 2.0 * double(z >> 11) / 9007199254740992.0 - 1.0;
  }
};

// Moves every free node by up to amp times the shortest edge at it, in each coordinate.
void perturb(Mesh& m, const Vec<uint8_t>& fixed, double amp, uint64_t seed) {
  Vec<double> shortest;
  REQUIRE(shortest.assign(m.xyz.size(), INFINITY));
  const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                            {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (HexId h : m.hexes.ids())
    for (const auto& e : edges) {
      const NodeId a = m.hexes[h].n[e[0]], b = m.hexes[h].n[e[1]];
      const Vec3 &p = m.xyz[a], &q = m.xyz[b];
      const double l = std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) +
                                 (p.z - q.z) * (p.z - q.z));
      shortest[a.idx()] = fmin(shortest[a.idx()], l);
      shortest[b.idx()] = fmin(shortest[b.idx()], l);
    }
  Rng r{seed};
  for (NodeId n : m.xyz.ids()) {
    if (fixed[n.idx()] || !std::isfinite(shortest[n.idx()])) continue;
    const double a = amp * shortest[n.idx()];
    m.xyz[n].x += a * r.uniform();
    m.xyz[n].y += a * r.uniform();
    m.xyz[n].z += a * r.uniform();
  }
}

Vec<uint8_t> boundary_fixed(const Mesh& m) {
  Vec<uint8_t> f;
  Diag d;
  REQUIRE_MESSAGE(boundary_node_mask(m, f, d) == Status::ok, d.message());
  return f;
}

SmoothReport smooth(Mesh& m, const Vec<uint8_t>& fixed, const SmoothOptions& o) {
  SmoothReport r;
  Diag d;
  REQUIRE_MESSAGE(smooth_mesh(m, fixed, o, r, d) == Status::ok, d.message());
  return r;
}

std::string figures(const SmoothReport& r) {
  char b[400];
  snprintf(b, sizeof b,
           "min scaled Jacobian %.6f -> %.6f, mean %.4f -> %.4f, inverted %zu -> %zu, "
           "%u Laplacian sweeps%s + %u optimiser sweeps%s, %zu moves, %.3f s",
           r.min_sj_before, r.min_sj_after, r.before.mean, r.after.mean, r.inverted_before,
           r.inverted_after, r.laplacian_iterations,
           r.laplacian_iterations ? (r.laplacian_converged ? " (converged)" : " (limit)") : "",
           r.iterations, r.iterations ? (r.converged ? " (converged)" : " (limit)") : "", r.moves,
           r.seconds);
  return b;
}

bool file_exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

// hexcheck.py's verdict and min scaled Jacobian on m (written to Exodus), against ours.
void agree_with_hexcheck(const Mesh& m, const char* name) {
  const std::string tool = std::string(STC_SHARED_DIR) + "/tools/hexcheck.py";
  if (!file_exists("/usr/bin/python3") || !file_exists(tool)) {
    MESSAGE("skipped hexcheck.py comparison: tool or /usr/bin/python3 absent");
    return;
  }
  mkdir("geom_out", 0755);
  const std::string path = std::string("geom_out/") + name;
  exo::WriteRequest w;
  w.mesh = &m;
  w.overwrite = true;
  Diag d;
  if (exo::write_exodus(path.c_str(), w, d) != Status::ok) {
    MESSAGE("skipped hexcheck.py comparison: write_exodus: " << d.message());
    return;
  }
  std::string json;
  FILE* p = popen(("/usr/bin/python3 " + tool + " " + path + " --json 2>/dev/null").c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) json.append(buf, n);
  pclose(p);
  const size_t k = json.find("\"min_scaled_jacobian\": ");
  if (k == std::string::npos) {
    MESSAGE("skipped hexcheck.py comparison: no output (netCDF4/numpy missing?)");
    return;
  }
  MeshCheckReport r;
  REQUIRE(check_hex_mesh(m, nullptr, r, d) == Status::ok);
  INFO("hexcheck.py: " << json);
  CHECK(fabs(strtod(json.c_str() + k + 23, nullptr) - r.quality.min) <= 1e-9);
  CHECK((json.find("\"valid\": true") != std::string::npos) == r.valid);
  const size_t inv = json.find("\"inverted_hexes\": ");
  REQUIRE(inv != std::string::npos);
  CHECK(strtod(json.c_str() + inv + 18, nullptr) == double(r.quality.inverted));
}

}  // namespace

TEST_CASE("a box stays a box: scaled Jacobian 1 to 1e-12, nodes in place") {
  Mesh m, orig;
  make_box(m, 6);
  Diag d;
  REQUIRE(orig.copy_from(m, d) == Status::ok);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  SmoothOptions o;
  o.laplacian_iterations = 5;
  const SmoothReport r = smooth(m, fixed, o);
  MESSAGE("box 6^3: " << figures(r));
  CHECK(r.min_sj_before == 1.0);
  CHECK(r.min_sj_after >= 1.0 - 1e-12);
  CHECK(r.inverted_after == 0);
  CHECK(r.free_nodes == 125);
  CHECK(r.converged);
  double worst = 0;
  for (NodeId n : m.xyz.ids()) {
    worst = fmax(worst, fabs(m.xyz[n].x - orig.xyz[n].x));
    worst = fmax(worst, fabs(m.xyz[n].y - orig.xyz[n].y));
    worst = fmax(worst, fabs(m.xyz[n].z - orig.xyz[n].z));
  }
  CHECK(worst <= 1e-12);
}

TEST_CASE("a randomly tangled box is untangled by the optimiser alone") {
  Mesh m;
  make_box(m, 8);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.45, 20240601);
  Mesh before;
  Diag d;
  REQUIRE(before.copy_from(m, d) == Status::ok);
  SmoothOptions o;  // no Laplacian, no untangling sweeps: the optimiser does the untangling
  o.untangle_iterations = 0;
  const SmoothReport r = smooth(m, fixed, o);
  MESSAGE("box 8^3, interior nodes moved by up to 0.45 h: " << figures(r));
  REQUIRE(r.inverted_before > 0);
  CHECK(r.min_sj_before < 0);
  CHECK(r.inverted_after == 0);
  CHECK(r.min_sj_after > 0.99);
  CHECK(r.converged);
  // The boundary never moves.
  for (NodeId n : m.xyz.ids())
    if (fixed[n.idx()]) {
      CHECK(m.xyz[n].x == before.xyz[n].x);
      CHECK(m.xyz[n].y == before.xyz[n].y);
      CHECK(m.xyz[n].z == before.xyz[n].z);
    }
  // The report's quality is the checker's.
  MeshCheckReport cr;
  REQUIRE(check_hex_mesh(m, nullptr, cr, d) == Status::ok);
  CHECK(cr.valid);
  CHECK(cr.quality.min == r.min_sj_after);
  CHECK(cr.quality.inverted == 0);
  agree_with_hexcheck(m, "smoothed_box.exo");
}

TEST_CASE("Laplacian then optimiser on a harder tangle") {
  Mesh m;
  make_box(m, 10);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.5, 7);
  SmoothOptions o;
  o.laplacian_iterations = 20;
  o.tolerance = 1e-6;  // all 20 Laplacian sweeps run
  const SmoothReport r = smooth(m, fixed, o);
  MESSAGE("box 10^3, up to 0.5 h, 20 Laplacian sweeps first: " << figures(r));
  REQUIRE(r.inverted_before > 0);
  CHECK(r.laplacian_iterations == 20);
  CHECK(r.inverted_after == 0);
  CHECK(r.min_sj_after > 0.99);
}

TEST_CASE("Laplacian alone relaxes a perturbed box back towards the grid") {
  Mesh m;
  make_box(m, 6);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.3, 99);
  SmoothOptions o;
  o.laplacian_iterations = 400;
  o.max_iterations = 0;
  o.tolerance = 1e-9;
  const SmoothReport r = smooth(m, fixed, o);
  MESSAGE("box 6^3, up to 0.3 h, Laplacian only: " << figures(r));
  CHECK(r.iterations == 0);
  CHECK(r.laplacian_converged);
  CHECK(r.laplacian_iterations < 400);
  // Gauss-Seidel Laplace on a box converges to the uniform grid.
  CHECK(r.min_sj_after > 1.0 - 1e-6);
}

TEST_CASE("on a valid mesh the optimiser never lowers the min scaled Jacobian") {
  Mesh m;
  make_box(m, 7);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.2, 3);
  SmoothOptions o;
  o.max_iterations = 3;  // a few sweeps: the guarantee holds after each
  SmoothReport r = smooth(m, fixed, o);
  MESSAGE("box 7^3, up to 0.2 h, 3 sweeps: " << figures(r));
  REQUIRE(r.inverted_before == 0);
  CHECK(r.min_sj_after >= r.min_sj_before);
  const double after3 = r.min_sj_after;
  r = smooth(m, fixed, o);
  CHECK(r.min_sj_after >= after3);
}

TEST_CASE("guarded Laplacian never lowers the min scaled Jacobian") {
  // A box bent along x (x += 0.15 z^2) with a perturbed interior: every guarded move keeps its
  // patch's min corner scaled Jacobian, so the mesh's min cannot drop.
  Mesh m;
  make_box(m, 6);
  for (NodeId n : m.xyz.ids()) m.xyz[n].x += 0.15 * m.xyz[n].z * m.xyz[n].z;
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.25, 11);
  SmoothOptions o;
  o.laplacian_iterations = 30;
  o.laplacian_guarded = true;
  o.max_iterations = 0;
  const SmoothReport r = smooth(m, fixed, o);
  MESSAGE("curved box 6^3, guarded Laplacian: " << figures(r));
  CHECK(r.min_sj_after >= r.min_sj_before);
}

TEST_CASE("smoothing is deterministic") {
  Mesh a, b;
  make_box(a, 6);
  make_box(b, 6);
  const Vec<uint8_t> fixed = boundary_fixed(a);
  perturb(a, fixed, 0.45, 5);
  perturb(b, fixed, 0.45, 5);
  SmoothOptions o;
  o.laplacian_iterations = 3;
  const SmoothReport ra = smooth(a, fixed, o), rb = smooth(b, fixed, o);
  CHECK(ra.iterations == rb.iterations);
  CHECK(ra.moves == rb.moves);
  CHECK(memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(Vec3)) == 0);
}

TEST_CASE("the shared gmsh sphere: perturbed interior untangled, boundary fixed") {
  const std::string path = std::string(STC_SHARED_DIR) + "/meshes/hexvol_sphere.exo";
  if (!file_exists(path)) {
    MESSAGE("skipped: " << path << " is absent");
    return;
  }
  Mesh m;
  Diag d;
  REQUIRE_MESSAGE(exo::read_exodus(path.c_str(), m, d) == Status::ok, d.message());
  const Vec<uint8_t> fixed = boundary_fixed(m);
  QualityStats q0;
  mesh_quality(m, q0);

  SUBCASE("as given") {
    const SmoothReport r = smooth(m, fixed, SmoothOptions());
    MESSAGE("hexvol_sphere as given: " << figures(r));
    CHECK(r.inverted_after == 0);
    CHECK(r.min_sj_after >= q0.min);  // never worse than gmsh's placement
    agree_with_hexcheck(m, "smoothed_sphere.exo");
  }
  SUBCASE("perturbed") {
    perturb(m, fixed, 0.4, 42);
    SmoothOptions o;
    const SmoothReport r = smooth(m, fixed, o);
    MESSAGE("hexvol_sphere, interior moved by up to 0.4 of the shortest edge: " << figures(r));
    REQUIRE(r.inverted_before > 0);
    CHECK(r.inverted_after == 0);
    CHECK(r.min_sj_after > 0.1);
    MeshCheckReport cr;
    REQUIRE(check_hex_mesh(m, nullptr, cr, d) == Status::ok);
    CHECK(cr.valid);
    CHECK(cr.quality.inverted == 0);
    agree_with_hexcheck(m, "smoothed_perturbed_sphere.exo");
  }
}

TEST_CASE("the worst start: every interior node at one point (box, gmsh sphere and torus)") {
  // Nothing of the initial placement survives; only the boundary and the connectivity are left.
  auto collapse = [](Mesh& m, const Vec<uint8_t>& fixed) {
    Vec3 lo, hi;
    bounding_box(m, &lo, &hi);
    const Vec3 c{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2};
    for (NodeId n : m.xyz.ids())
      if (!fixed[n.idx()]) m.xyz[n] = c;
  };
  {
    Mesh m;
    make_box(m, 8);
    const Vec<uint8_t> fixed = boundary_fixed(m);
    collapse(m, fixed);
    const SmoothReport r = smooth(m, fixed, SmoothOptions());
    MESSAGE("box 8^3 collapsed: " << figures(r));
    // All but the 8 corner hexes, whose one interior node is only pulled along their diagonal.
    CHECK(r.inverted_before == m.hexes.size() - 8);
    CHECK(r.inverted_after == 0);
    CHECK(r.min_sj_after > 0.99);
  }
  const char* names[] = {"hexvol_sphere.exo", "hexvol_torus_extrude.exo"};
  for (const char* name : names) {
    const std::string path = std::string(STC_SHARED_DIR) + "/meshes/" + name;
    if (!file_exists(path)) {
      MESSAGE("skipped: " << path << " is absent");
      continue;
    }
    Mesh m;
    Diag d;
    REQUIRE_MESSAGE(exo::read_exodus(path.c_str(), m, d) == Status::ok, d.message());
    const Vec<uint8_t> fixed = boundary_fixed(m);
    collapse(m, fixed);  // for the torus the point is in the hole, outside the solid
    SmoothOptions o;
    o.max_iterations = 1000;
    const SmoothReport r = smooth(m, fixed, o);
    MESSAGE(std::string(name) << " collapsed to its bounding box centre: " << figures(r));
    CHECK(r.inverted_before > m.hexes.size() / 2);
    CHECK(r.inverted_after == 0);
    CHECK(r.converged);
  }
}

TEST_CASE("untangling sweeps after the optimiser: a tangled mesh from a weave") {
  // tests/data/woven_c3_F12_00000_tangled.exo: the plantri surface c3_F12_00000 woven, its two
  // wedges resolved and its degree-2 2-cells pillowed (stc weave --no-smooth, 2026-12-15): 52
  // hexes inside 12 fixed surface quads, 57 free nodes, 31 hexes inverted by the weave's
  // placement. The optimiser alone ends with more inverted hexes than it was given (40 with 20
  // Laplacian sweeps first); the best-state rule and the untangling sweeps must end with fewer.
  const std::string path = std::string(STC_SOURCE_DIR) + "/tests/data/woven_c3_F12_00000_tangled.exo";
  Mesh start;
  Diag d;
  REQUIRE_MESSAGE(exo::read_exodus(path.c_str(), start, d) == Status::ok, d.message());
  const Vec<uint8_t> fixed = boundary_fixed(start);
  REQUIRE(start.hexes.size() == 52);
  Mesh m;
  REQUIRE(m.copy_from(start, d) == Status::ok);
  SmoothOptions plain;
  plain.laplacian_iterations = 20;
  plain.untangle_iterations = 0;
  plain.maxmin_sweeps = 0;  // the untangling sweeps alone; the max-min pass is checked below
  plain.global_untangle = false;  // and the global untangler at the end of this file
  const SmoothReport p = smooth(m, fixed, plain);
  MESSAGE("optimiser only: " << figures(p) << ", kept state " << int(p.kept));
  CHECK(p.inverted_before == 31);
  CHECK(p.inverted_after <= p.inverted_before);  // the best state, not the optimiser's end
  CHECK(p.kept != 3);                             // the optimiser's end was worse
  REQUIRE(m.copy_from(start, d) == Status::ok);
  SmoothOptions one_round = plain;
  one_round.untangle_iterations = 100;
  one_round.untangle_rounds = 1;
  const SmoothReport r1 = smooth(m, fixed, one_round);
  MESSAGE("one round of untangling sweeps (beta 0.05): " << figures(r1));
  CHECK(r1.inverted_after < p.inverted_after);
  REQUIRE(m.copy_from(start, d) == Status::ok);
  // Later rounds with smaller betas, each from the best state so far (13 -> 8 inverted here).
  SmoothOptions full = plain;
  full.untangle_iterations = 100;
  REQUIRE(full.untangle_rounds == 6);
  const SmoothReport r = smooth(m, fixed, full);
  MESSAGE("with untangling sweeps: " << figures(r) << ", " << r.untangle_iterations
          << " untangling sweeps, " << r.untangle_moves << " moves, kept state " << int(r.kept));
  CHECK(r.untangle_iterations > r1.untangle_iterations);
  CHECK(r.inverted_after < r1.inverted_after);
  MeshCheckReport cr;
  REQUIRE(check_hex_mesh(m, nullptr, cr, d) == Status::ok);
  CHECK(cr.quality.inverted == r.inverted_after);
  CHECK(cr.quality.min == r.min_sj_after);
  // Deterministic.
  Mesh again;
  REQUIRE(again.copy_from(start, d) == Status::ok);
  const SmoothReport r2 = smooth(again, fixed, full);
  CHECK(r2.inverted_after == r.inverted_after);
  for (NodeId n : m.xyz.ids()) CHECK(memcmp(&m.xyz[n], &again.xyz[n], sizeof(Vec3)) == 0);
}

TEST_CASE("the max-min pass lifts what the untangling sweeps leave just below zero") {
  // The mesh of the test above with the default options (restarts, then the max-min pass on
  // the hexes below 0.1 and their ring) against the same options without the pass: the pass
  // starts from the best state and takes only strict gains, so it is never worse, and here it
  // leaves fewer inverted hexes (measured 2026-12-18).
  const std::string path = std::string(STC_SOURCE_DIR) + "/tests/data/woven_c3_F12_00000_tangled.exo";
  Mesh start;
  Diag d;
  REQUIRE_MESSAGE(exo::read_exodus(path.c_str(), start, d) == Status::ok, d.message());
  const Vec<uint8_t> fixed = boundary_fixed(start);
  SmoothOptions without;
  without.laplacian_iterations = 20;
  without.maxmin_sweeps = 0;
  Mesh a, b;
  REQUIRE(a.copy_from(start, d) == Status::ok);
  REQUIRE(b.copy_from(start, d) == Status::ok);
  const SmoothReport r0 = smooth(a, fixed, without);
  SmoothOptions with = without;
  with.maxmin_sweeps = SmoothOptions().maxmin_sweeps;
  REQUIRE(with.maxmin_sweeps > 0);
  const SmoothReport r1 = smooth(b, fixed, with);
  MESSAGE("without the max-min pass: " << figures(r0) << "; with it: " << figures(r1) << ", "
          << r1.maxmin_sweeps << " max-min sweeps, " << r1.maxmin_moves << " moves, "
          << r1.maxmin_evals << " evaluations, " << r1.maxmin_seconds << " s");
  CHECK(r0.maxmin_sweeps == 0);
  CHECK(r1.maxmin_sweeps > 0);
  CHECK(r1.inverted_after <= r0.inverted_after);
  if (r1.inverted_after == r0.inverted_after) CHECK(r1.min_sj_after >= r0.min_sj_after);
  CHECK((r1.inverted_after < r0.inverted_after || r1.min_sj_after > r0.min_sj_after));
  MeshCheckReport cr;
  REQUIRE(check_hex_mesh(b, nullptr, cr, d) == Status::ok);
  CHECK(cr.valid);
  CHECK(cr.quality.inverted == r1.inverted_after);
  CHECK(cr.quality.min == r1.min_sj_after);
  // Deterministic.
  Mesh again;
  REQUIRE(again.copy_from(start, d) == Status::ok);
  const SmoothReport r2 = smooth(again, fixed, with);
  CHECK(r2.inverted_after == r1.inverted_after);
  for (NodeId n : b.xyz.ids()) CHECK(memcmp(&b.xyz[n], &again.xyz[n], sizeof(Vec3)) == 0);
}

TEST_CASE("restarts shake the nodes near the inverted hexes left and untangle again") {
  // The tangled weave of c3_F12_00000 again (see above), boundary fixed: the restarts start
  // from the best state of the rounds, so they can only keep or lower its inverted hexes; the
  // shaking is pseudo-random but the same every run.
  const std::string path = std::string(STC_SOURCE_DIR) + "/tests/data/woven_c3_F12_00000_tangled.exo";
  Mesh start;
  Diag d;
  REQUIRE_MESSAGE(exo::read_exodus(path.c_str(), start, d) == Status::ok, d.message());
  const Vec<uint8_t> fixed = boundary_fixed(start);
  SmoothOptions none;
  none.laplacian_iterations = 20;
  none.untangle_restarts = 0;
  Mesh m;
  REQUIRE(m.copy_from(start, d) == Status::ok);
  const SmoothReport r0 = smooth(m, fixed, none);
  REQUIRE(r0.inverted_after > 0);  // something left for the restarts
  CHECK(r0.restarts == 0);
  SmoothOptions with = none;
  with.untangle_restarts = 8;
  REQUIRE(m.copy_from(start, d) == Status::ok);
  const SmoothReport r = smooth(m, fixed, with);
  MESSAGE("without restarts: " << figures(r0) << "; with 8: " << figures(r) << ", "
          << r.restarts << " restarts, kept state " << int(r.kept));
  CHECK(r.restarts >= 1);
  CHECK(r.restarts <= 8);
  CHECK(r.untangle_iterations > r0.untangle_iterations);
  CHECK(r.inverted_after <= r0.inverted_after);
  if (r.inverted_after == r0.inverted_after) CHECK(r.min_sj_after >= r0.min_sj_after);
  MeshCheckReport cr;
  REQUIRE(check_hex_mesh(m, nullptr, cr, d) == Status::ok);
  CHECK(cr.valid);
  CHECK(cr.quality.inverted == r.inverted_after);
  CHECK(cr.quality.min == r.min_sj_after);
  for (NodeId n : m.xyz.ids())
    if (fixed[n.idx()]) CHECK(memcmp(&m.xyz[n], &start.xyz[n], sizeof(Vec3)) == 0);
  Mesh again;
  REQUIRE(again.copy_from(start, d) == Status::ok);
  const SmoothReport r2 = smooth(again, fixed, with);
  CHECK(r2.inverted_after == r.inverted_after);
  for (NodeId n : m.xyz.ids()) CHECK(memcmp(&m.xyz[n], &again.xyz[n], sizeof(Vec3)) == 0);
}

TEST_CASE("smoothing never returns a mesh worse than it was given") {
  // Strong perturbations, with and without the (unguarded) Laplacian: whatever the phases do,
  // the result has at most the input's inverted hexes and, with as many, no lower min.
  const std::string sphere = std::string(STC_SHARED_DIR) + "/meshes/hexvol_sphere.exo";
  for (int which = 0; which < 2; ++which) {
    Mesh base;
    Diag d;
    if (which == 0) {
      make_box(base, 6);
    } else {
      if (!file_exists(sphere)) {
        MESSAGE("skipped: " << sphere << " is absent");
        continue;
      }
      REQUIRE_MESSAGE(exo::read_exodus(sphere.c_str(), base, d) == Status::ok, d.message());
    }
    const Vec<uint8_t> fixed = boundary_fixed(base);
    const double amps[] = {0.9, 2.0, 5.0};
    for (double amp : amps)
      for (uint32_t lap : {0u, 20u})
        for (uint64_t seed : {1ull}) {
          Mesh m;
          REQUIRE(m.copy_from(base, d) == Status::ok);
          perturb(m, fixed, amp, seed);
          SmoothOptions o;
          o.laplacian_iterations = lap;
          o.max_iterations = 30;
          const SmoothReport r = smooth(m, fixed, o);
          INFO((which ? "sphere" : "box 6^3") << ", amplitude " << amp << ", " << lap
                                              << " Laplacian sweeps, seed " << seed << ": "
                                              << figures(r));
          CHECK(r.inverted_after <= r.inverted_before);
          if (r.inverted_after == r.inverted_before) CHECK(r.min_sj_after >= r.min_sj_before);
          MeshCheckReport cr;
          REQUIRE(check_hex_mesh(m, nullptr, cr, d) == Status::ok);
          CHECK(cr.quality.inverted == r.inverted_after);
          CHECK(cr.quality.min == r.min_sj_after);
        }
  }
}

TEST_CASE("input errors") {
  Mesh m;
  make_box(m, 2);
  Vec<uint8_t> fixed = boundary_fixed(m);
  SmoothReport r;
  Diag d;
  SUBCASE("fixed of the wrong size") {
    fixed.pop_back();
    CHECK(smooth_mesh(m, fixed, SmoothOptions(), r, d) == Status::invalid_argument);
    CHECK(std::string(d.message()) == "fixed has 26 entries for 27 nodes");
  }
  SUBCASE("a hex repeating a node") {
    m.hexes[HexId(3)].n[5] = m.hexes[HexId(3)].n[1];
    CHECK(smooth_mesh(m, fixed, SmoothOptions(), r, d) == Status::repeated_node);
    CHECK(std::string(d.message()).find("hex 4 repeats node") != std::string::npos);
  }
  SUBCASE("a node index out of range") {
    m.hexes[HexId(0)].n[0] = NodeId(1000);
    CHECK(smooth_mesh(m, fixed, SmoothOptions(), r, d) == Status::index_out_of_range);
  }
  SUBCASE("a power that is not 3, 6, 9 or 12") {
    SmoothOptions o;
    o.power = 4;
    CHECK(smooth_mesh(m, fixed, o, r, d) == Status::invalid_argument);
  }
  SUBCASE("a non-finite coordinate") {
    m.xyz[NodeId(13)].z = INFINITY;
    CHECK(smooth_mesh(m, fixed, SmoothOptions(), r, d) == Status::nonfinite_coordinate);
    CHECK(std::string(d.message()).find("node 14") != std::string::npos);
  }
  SUBCASE("everything fixed: nothing moves") {
    for (uint8_t& f : fixed) f = 1;
    m.xyz[NodeId(13)].x += 0.3;
    CHECK(smooth_mesh(m, fixed, SmoothOptions(), r, d) == Status::ok);
    CHECK(r.free_nodes == 0);
    CHECK(r.iterations == 0);
    CHECK(m.xyz[NodeId(13)].x == 1.3);
  }
}

// SmoothOptions::max_seconds: stc_weave passes what is left of its time limit to the boundary
// pillow's trial smoothing (a fuzzer input smoothed for 29 s under a 1 s limit).
TEST_CASE("a time limit stops every phase: limit_exceeded, a finite mesh no worse than given") {
  Mesh m;
  make_box(m, 8);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.45, 20240601);
  Diag d;
  SmoothOptions o;
  o.laplacian_iterations = 20;
  o.max_seconds = 1e-9;  // past before the first sweep ends
  SmoothReport r;
  CHECK(smooth_mesh(m, fixed, o, r, d) == Status::limit_exceeded);
  CHECK(std::string(d.message()).find("time limit") != std::string::npos);
  CHECK(r.laplacian_iterations <= 1);
  CHECK(r.iterations <= 1);
  CHECK(r.restarts == 0);
  CHECK(r.global_untangles == 0);
  for (NodeId n : m.xyz.ids()) CHECK((std::isfinite(m.xyz[n].x) && std::isfinite(m.xyz[n].y) && std::isfinite(m.xyz[n].z)));
  CHECK(r.inverted_after <= r.inverted_before);
  o.max_seconds = -1;
  CHECK(smooth_mesh(m, fixed, o, r, d) == Status::invalid_argument);
  o.max_seconds = 0;  // none: the same smoothing as without the field
  CHECK(smooth_mesh(m, fixed, o, r, d) == Status::ok);
}

// SmoothOptions::max_cpu_seconds, the thread-CPU bound stc_weave passes beside the wall-clock
// one: the same stop, its message naming the CPU limit.
TEST_CASE("a CPU-time limit stops every phase: limit_exceeded, named as the CPU limit") {
  Mesh m;
  make_box(m, 8);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 0.45, 20240601);
  Diag d;
  SmoothOptions o;
  o.laplacian_iterations = 20;
  o.max_cpu_seconds = 1e-9;  // past before the first sweep ends
  o.max_seconds = 1000;      // far beyond: not the one reached
  SmoothReport r;
  CHECK(smooth_mesh(m, fixed, o, r, d) == Status::limit_exceeded);
  CHECK_MESSAGE(std::string(d.message()).find("stopped at its CPU time limit of 1e-09 s") != std::string::npos,
                d.message());
  CHECK(r.laplacian_iterations <= 1);
  CHECK(r.iterations <= 1);
  CHECK(r.global_untangles == 0);
  CHECK(r.inverted_after <= r.inverted_before);
  o.max_cpu_seconds = -1;
  CHECK(smooth_mesh(m, fixed, o, r, d) == Status::invalid_argument);
  CHECK(std::string(d.message()).find("max_cpu_seconds") != std::string::npos);
}

TEST_CASE("boundary nodes marked 2 slide on the given surface and untangle what fixing them cannot") {
  // A 4^3 box whose top-face node (1,1,4) was pushed along the face past its neighbour at
  // (2,1,4): the hexes under it fold. Kept fixed, the node keeps them folded whatever the
  // interior does; sliding on the top face, it goes back between its neighbours, on the face.
  Mesh start;
  make_box(start, 4);
  const NodeId moved(uint32_t(1 + 5 * (1 + 5 * 4)));
  REQUIRE(start.xyz[moved].z == 4.0);
  start.xyz[moved].x = 2.6;
  Vec<uint8_t> fixed = boundary_fixed(start);
  Mesh top;
  REQUIRE(top.xyz.push_back(Vec3{0, 0, 4}));
  REQUIRE(top.xyz.push_back(Vec3{4, 0, 4}));
  REQUIRE(top.xyz.push_back(Vec3{4, 4, 4}));
  REQUIRE(top.xyz.push_back(Vec3{0, 4, 4}));
  REQUIRE(top.quads.push_back(Quad4{{NodeId(0u), NodeId(1u), NodeId(2u), NodeId(3u)}}));
  SurfaceProjector surf;
  Diag d;
  REQUIRE(surf.build(top.xyz, top.quads, d) == Status::ok);

  Mesh m;
  REQUIRE(m.copy_from(start, d) == Status::ok);
  SmoothOptions o;
  o.laplacian_iterations = 20;
  const SmoothReport held = smooth(m, fixed, o);
  MESSAGE("node fixed: " << figures(held));
  CHECK(held.inverted_before > 0);
  CHECK(held.inverted_after > 0);
  CHECK(held.slide_nodes == 0);

  fixed[moved.idx()] = 2;
  REQUIRE(m.copy_from(start, d) == Status::ok);
  const SmoothReport none = smooth(m, fixed, o);  // no surface given: 2 is fixed too
  CHECK(none.slide_nodes == 0);
  CHECK(none.inverted_after == held.inverted_after);
  CHECK(memcmp(&m.xyz[moved], &start.xyz[moved], sizeof(Vec3)) == 0);

  REQUIRE(m.copy_from(start, d) == Status::ok);
  o.slide_surface = &surf;
  const SmoothReport r = smooth(m, fixed, o);
  MESSAGE("node sliding: " << figures(r) << ", " << r.slide_moves << " sliding moves, node at ("
          << m.xyz[moved].x << ", " << m.xyz[moved].y << ", " << m.xyz[moved].z << ")");
  CHECK(r.slide_nodes == 1);
  CHECK(r.slide_moves > 0);
  CHECK(r.inverted_after == 0);
  CHECK(r.min_sj_after > 0.5);
  CHECK(m.xyz[moved].z == 4.0);  // on the face exactly
  CHECK(m.xyz[moved].x > 0.0);
  CHECK(m.xyz[moved].x < 2.0);
  CHECK(m.xyz[moved].y > 0.0);
  CHECK(m.xyz[moved].y < 2.0);
  // The other boundary nodes did not move.
  for (NodeId n : m.xyz.ids())
    if (fixed[n.idx()] == 1) CHECK(memcmp(&m.xyz[n], &start.xyz[n], sizeof(Vec3)) == 0);
}

namespace {

UntangleReport untangle(Mesh& m, const Vec<uint8_t>& fixed, const UntangleOptions& o) {
  UntangleReport r;
  Diag d;
  REQUIRE_MESSAGE(untangle_mesh(m, fixed, o, r, d) == Status::ok, d.message());
  return r;
}

std::string figures(const UntangleReport& r) {
  char b[300];
  snprintf(b, sizeof b,
           "%zu free nodes, %zu corners: inverted corners %zu -> %zu, min det %.3g -> %.3g, "
           "%u minimisations, %zu L-BFGS steps, %zu evaluations, last eps %.3g",
           r.free_nodes, r.corners, r.inverted_before, r.inverted_after, r.min_det_before,
           r.min_det_after, r.outer, r.lbfgs_steps, r.evaluations, r.eps_last);
  return b;
}

}  // namespace

TEST_CASE("global untangler: a box is a minimum (nodes in place, scaled Jacobian 1)") {
  Mesh m, orig;
  make_box(m, 4);
  Diag d;
  REQUIRE(orig.copy_from(m, d) == Status::ok);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  const UntangleReport r = untangle(m, fixed, UntangleOptions());
  MESSAGE("box 4^3: " << figures(r));
  CHECK(r.free_nodes == 27);
  CHECK(r.inverted_before == 0);
  CHECK(r.inverted_after == 0);
  CHECK(r.min_det_after >= 1.0 - 1e-12);
  for (NodeId n : m.xyz.ids()) CHECK(memcmp(&m.xyz[n], &orig.xyz[n], sizeof(Vec3)) == 0);
  QualityStats q;
  mesh_quality(m, q);
  CHECK(q.min == 1.0);
}

TEST_CASE("global untangler: a randomly tangled box, boundary fixed, deterministic") {
  Mesh m;
  make_box(m, 6);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  perturb(m, fixed, 1.5, 7);
  Mesh start;
  Diag d;
  REQUIRE(start.copy_from(m, d) == Status::ok);
  QualityStats q0, q1;
  mesh_quality(m, q0);
  const UntangleReport r = untangle(m, fixed, UntangleOptions());
  mesh_quality(m, q1);
  MESSAGE("box 6^3, interior nodes moved by up to 1.5 h: " << figures(r) << "; inverted hexes "
          << q0.inverted << " -> " << q1.inverted << ", min scaled Jacobian " << q0.min << " -> "
          << q1.min);
  REQUIRE(q0.inverted > 20);
  CHECK(r.inverted_before > 0);
  CHECK(r.inverted_after == 0);
  CHECK(q1.inverted == 0);
  CHECK(q1.min > 0.5);
  CHECK(r.fixed_inverted == 0);
  for (NodeId n : m.xyz.ids())
    if (fixed[n.idx()]) CHECK(memcmp(&m.xyz[n], &start.xyz[n], sizeof(Vec3)) == 0);
  Mesh again;
  REQUIRE(again.copy_from(start, d) == Status::ok);
  (void)untangle(again, fixed, UntangleOptions());
  for (NodeId n : m.xyz.ids()) CHECK(memcmp(&m.xyz[n], &again.xyz[n], sizeof(Vec3)) == 0);
}

TEST_CASE("global untangler: a corner with four fixed nodes is counted and left") {
  // A box 2^3: the corner of hex 0 at node (0,0,0) has the frame (1,0,0), (0,1,0), (0,0,1),
  // all boundary nodes. Moving the fixed node (1,0,0) to (-0.5, 0.5, 0.3) inverts that corner
  // (and another one with no free node) whatever the one interior node does: the untangler
  // counts them apart and leaves them as they are.
  Mesh m;
  make_box(m, 2);
  const Vec<uint8_t> fixed = boundary_fixed(m);
  m.xyz[NodeId(1u)] = Vec3{-0.5, 0.5, 0.3};
  Vec3 p[8];
  hex_points(m, HexId(0u), p);
  REQUIRE(corner_scaled_jacobian(p, 0) <= 0);
  const UntangleReport r = untangle(m, fixed, UntangleOptions());
  MESSAGE("box 2^3 with a folded boundary corner: " << figures(r) << ", fixed inverted corners "
          << r.fixed_inverted);
  CHECK(r.fixed_inverted >= 1);
  hex_points(m, HexId(0u), p);
  CHECK(corner_scaled_jacobian(p, 0) <= 0);
  // The corners the interior node is in are counted apart and are no worse at the end.
  CHECK(r.inverted_after <= r.inverted_before);
}

TEST_CASE("global untangler in smooth_mesh: the tangled weave of c3_F12_00000") {
  // The 52-hex weave above (31 inverted hexes at the weave's placement, boundary fixed): the
  // default smoothing with and without the global untangler. With it the result must have fewer
  // inverted hexes (measured 2026-12-21: see the message), and be deterministic.
#ifndef NDEBUG
  // About 7 s of Release time (three smoothings), ~50x that unoptimised.
  MESSAGE("debug build: the global untangler on the c3_F12_00000 weave runs in Release only");
  return;
#endif
  const std::string path = std::string(STC_SOURCE_DIR) + "/tests/data/woven_c3_F12_00000_tangled.exo";
  Mesh start;
  Diag d;
  REQUIRE_MESSAGE(exo::read_exodus(path.c_str(), start, d) == Status::ok, d.message());
  const Vec<uint8_t> fixed = boundary_fixed(start);
  Mesh a, b;
  REQUIRE(a.copy_from(start, d) == Status::ok);
  REQUIRE(b.copy_from(start, d) == Status::ok);
  const UntangleReport u = untangle(a, fixed, UntangleOptions());
  QualityStats qa;
  mesh_quality(a, qa);
  MESSAGE("untangler alone: " << figures(u) << "; inverted hexes " << qa.inverted
          << ", min scaled Jacobian " << qa.min);
  CHECK(u.inverted_after < u.inverted_before);
  SmoothOptions off;
  off.laplacian_iterations = 20;
  off.global_untangle = false;
  SmoothOptions on = off;
  on.global_untangle = true;
  REQUIRE(a.copy_from(start, d) == Status::ok);
  const SmoothReport r0 = smooth(a, fixed, off);
  const SmoothReport r1 = smooth(b, fixed, on);
  MESSAGE("smoothing without the global untangler: " << figures(r0) << "; with it: " << figures(r1)
          << ", " << r1.global_untangles << " runs, " << r1.global_steps << " L-BFGS steps, "
          << r1.global_seconds << " s, kept state " << int(r1.kept));
  CHECK(r0.global_untangles == 0);
  CHECK(r1.global_untangles >= 1);
  CHECK(r1.inverted_after < r0.inverted_after);
  MeshCheckReport cr;
  REQUIRE(check_hex_mesh(b, nullptr, cr, d) == Status::ok);
  CHECK(cr.valid);
  CHECK(cr.quality.inverted == r1.inverted_after);
  CHECK(cr.quality.min == r1.min_sj_after);
  for (NodeId n : b.xyz.ids())
    if (fixed[n.idx()]) CHECK(memcmp(&b.xyz[n], &start.xyz[n], sizeof(Vec3)) == 0);
  Mesh again;
  REQUIRE(again.copy_from(start, d) == Status::ok);
  (void)smooth(again, fixed, on);
  for (NodeId n : b.xyz.ids()) CHECK(memcmp(&b.xyz[n], &again.xyz[n], sizeof(Vec3)) == 0);
}

TEST_CASE("global untangler: not run where the optimiser untangles") {
  // It runs only when the first optimiser run leaves inverted hexes: a mesh the optimiser
  // untangles keeps its result bit for bit.
  Mesh a, b;
  make_box(a, 8);
  const Vec<uint8_t> fixed = boundary_fixed(a);
  perturb(a, fixed, 0.45, 20240601);
  Diag d;
  REQUIRE(b.copy_from(a, d) == Status::ok);
  SmoothOptions on, off;
  off.global_untangle = false;
  const SmoothReport r1 = smooth(a, fixed, on);
  const SmoothReport r0 = smooth(b, fixed, off);
  REQUIRE(r1.inverted_before > 0);
  CHECK(r1.inverted_after == 0);
  CHECK(r1.global_untangles == 0);
  CHECK(r1.min_sj_after == r0.min_sj_after);
  for (NodeId n : a.xyz.ids()) CHECK(memcmp(&a.xyz[n], &b.xyz[n], sizeof(Vec3)) == 0);
}

TEST_CASE("global untangler: input errors") {
  Mesh m;
  make_box(m, 2);
  Vec<uint8_t> fixed = boundary_fixed(m);
  UntangleReport r;
  Diag d;
  Vec<uint8_t> short_fixed;
  REQUIRE(short_fixed.assign(3, 0u));
  CHECK(untangle_mesh(m, short_fixed, UntangleOptions(), r, d) == Status::invalid_argument);
  CHECK(std::string(d.message()).find("3 entries for 27 nodes") != std::string::npos);
  UntangleOptions bad;
  bad.theta = 1.0;
  CHECK(untangle_mesh(m, fixed, bad, r, d) == Status::invalid_argument);
  CHECK(std::string(d.message()).find("theta 1") != std::string::npos);
}
