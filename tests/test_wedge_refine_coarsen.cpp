// The whole coarsen and refine operations of issue 7 on the 4 x 4 x 4 box and on the shared
// sphere mesh: validated after every step, then the result written to Exodus and checked by
// check_hex_mesh and by ../shared/tools/hexcheck.py (boundary = the new surface quads), with
// boundary nodes on the old surface.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include <cstdio>
#include <string>
#include <vector>

#include "io_exodus/exodus_io.h"
#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/geom/mesh_check.h"
#include "stc/wedge/wedge.h"
#include "support/box.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

struct Log {
  std::vector<std::string> errors;
  uint32_t steps = 0;
  bool print = false;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Log* l = static_cast<Log*>(u);
    wedgetest::validate_step(s, st, l->errors);
    ++l->steps;
    if (l->print)
      printf("    %-22s hex %u %s: hexes %u quads %u sheets %u loops %u wedges %u degree-2 %u%s%s\n",
             wedge_op_name(st.op), st.hex.idx() + 1, drive_direction_name(st.direction), st.hexes,
             st.quads, st.sheets, st.loops, st.wedges, st.degree2,
             st.loop_case != LoopCase::none ? "  " : "",
             st.loop_case != LoopCase::none ? loop_change_name(st.loop_case, st.op) : "");
  }
};

EditOptions edit_options(Log& log) {
  EditOptions o;
  o.wedge.on_step = &Log::on_step;
  o.wedge.user = &log;
  return o;
}

std::string out_dir() {
  const std::string dir = std::string(STC_BINARY_DIR) + "/wedge-out";
  mkdir(dir.c_str(), 0755);
  return dir;
}

void print_report(const char* what, const EditReport& r) {
  printf("  %s: hexes %u -> %u, quads %u -> %u, sheets %u -> %u (between: %u..%u), loops %u -> %u;\n"
         "    %u steps, wedges formed %u, first %s, last %s;\n"
         "    degree-2 2-cells: most at once %u, found at the end %u, removed %u by %u pillows;\n"
         "    min scaled Jacobian %.3f -> %.3f (%u inverted), %u nodes smoothed, boundary nodes "
         "within %.2g of the old surface\n",
         what, r.hexes_before, r.hexes_after, r.quads_before, r.quads_after, r.sheets_before,
         r.sheets_after, r.sheets_min, r.sheets_max, r.loops_before, r.loops_after, r.steps,
         r.wedges_formed, loop_case_name(r.first_case), loop_case_name(r.last_case), r.degree2_max,
         r.degree2_found, r.degree2_removed, r.pillows, r.min_sj_before, r.min_sj_after,
         r.inverted_after, r.region_nodes, r.max_surface_distance);
}

// Writes the (compacted) result and its boundary quads, and checks both with check_hex_mesh and
// hexcheck.py. Returns hexcheck's verdict.
bool write_and_check(const Stc& s, const Mesh* src, const std::string& name, double* min_sj) {
  Diag d;
  Mesh m, surf;
  REQUIRE_OK(stc_to_mesh(s, src, m, d));
  // After compact_stc every node is on a hex, so the node numbering of m is that of s.
  REQUIRE(m.xyz.size() == s.node_xyz.size());
  REQUIRE(surf.xyz.copy_from(s.node_xyz));
  REQUIRE(surf.quads.copy_from(s.quad_nodes));
  geom::MeshCheckReport mr;
  REQUIRE_OK(geom::check_hex_mesh(m, &surf, mr, d));
  CHECK_MESSAGE(mr.valid, std::string(mr.message));
  CHECK(mr.hex_pairs_sharing_2plus_faces == 0);
  CHECK(mr.quality.inverted == 0);
  *min_sj = mr.quality.min;
  const std::string dir = out_dir();
  const std::string mesh_path = dir + "/" + name + ".exo", surf_path = dir + "/" + name + "_surface.exo";
  exo::WriteRequest w;
  w.mesh = &m;
  w.overwrite = true;
  REQUIRE_OK(exo::write_exodus(mesh_path.c_str(), w, d));
  exo::WriteRequest ws;
  ws.mesh = &surf;
  ws.overwrite = true;
  REQUIRE_OK(exo::write_exodus(surf_path.c_str(), ws, d));
  const std::string cmd = "/usr/bin/python3 " + std::string(STC_SHARED_DIR) + "/tools/hexcheck.py " +
                          mesh_path + " " + surf_path + " --json";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int rc = pclose(p);
  printf("    hexcheck.py %s: %s", name.c_str(), out.c_str());
  CHECK_MESSAGE(rc == 0, out);
  return rc == 0;
}

bool have_hexcheck() {
  const std::string path = std::string(STC_SHARED_DIR) + "/tools/hexcheck.py";
  FILE* f = fopen(path.c_str(), "rb");
  if (!f) return false;
  fclose(f);
  return true;
}

void build_box(Stc& s, Mesh& m) {
  REQUIRE(testmesh::make_box(m, 4, 4, 4));
  Diag d;
  REQUIRE(build_stc_from_hexes(m, s, d) == Status::ok);
}

bool load_sphere(Mesh& m) {
  const std::string path = std::string(STC_SHARED_DIR) + "/meshes/hexvol_sphere.exo";
  FILE* f = fopen(path.c_str(), "rb");
  if (!f) {
    MESSAGE("skipped: " << path << " is not there");
    return false;
  }
  fclose(f);
  Diag d;
  REQUIRE_OK(exo::read_exodus(path.c_str(), m, d));
  return true;
}

}  // namespace

TEST_CASE("coarsen the box: a surface face collapsed through (issue 7 item 1)") {
  Mesh src;
  Stc s;
  build_box(s, src);
  Log log;
  log.print = true;
  EditOptions o = edit_options(log);
  Diag d;
  EditReport r;
  HalfFaceId face;
  // Exodus element 54 (hex (1,1,3)) side 6 (z+), as `stc coarsen box.exo --face 54:6` gives it.
  REQUIRE_OK(face_from_exodus(s, box_hex(1, 1, 3) + 1, 6, &face, d));
  printf("coarsen: box, element %u side 6\n", box_hex(1, 1, 3) + 1);
  REQUIRE_OK(coarsen(s, face, o, r, d));
  print_report("coarsen box", r);
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  CHECK(r.hexes_before == 64);
  CHECK(r.hexes_after == 60);
  CHECK(r.quads_after == 94);
  CHECK(r.first_case == LoopCase::splice);
  CHECK(r.last_case == LoopCase::split);
  CHECK(r.sheets_min == 11);
  CHECK(r.sheets_after == 12);
  CHECK(r.loops_after == 12);
  CHECK(r.degree2_max == 0);
  CHECK(r.inverted_after == 0);
  CHECK(r.max_surface_distance < 1e-9);
  if (have_hexcheck()) {
    double sj = 0;
    CHECK(write_and_check(s, &src, "coarsen_box", &sj));
    CHECK(sj == doctest::Approx(r.min_sj_after));
  }
}

TEST_CASE("coarsen the box at an interior face: two wedges, each collapsed to its side") {
  Mesh src;
  Stc s;
  build_box(s, src);
  Log log;
  log.print = true;
  EditOptions o = edit_options(log);
  Diag d;
  EditReport r;
  HalfFaceId face;
  // Element 22 (hex (1,1,1)) side 6: the face between it and hex (1,1,2).
  REQUIRE_OK(face_from_exodus(s, box_hex(1, 1, 1) + 1, 6, &face, d));
  printf("coarsen: box, interior face of element %u side 6\n", box_hex(1, 1, 1) + 1);
  REQUIRE_OK(coarsen(s, face, o, r, d));
  print_report("coarsen box interior", r);
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  CHECK(r.wedges_formed == 2);
  CHECK(r.hexes_after == 60);
  CHECK(r.quads_after == 94);
  CHECK(r.loops_after == 12);
  CHECK(r.sheets_after == 12);
  CHECK(r.sheets_min == 11);
  CHECK(r.first_case == LoopCase::splice);  // the first wedge reaching the surface
  CHECK(r.last_case == LoopCase::split);    // the second
  CHECK(r.inverted_after == 0);
  if (have_hexcheck()) {
    double sj = 0;
    CHECK(write_and_check(s, &src, "coarsen_box_interior", &sj));
  }
}

TEST_CASE("refine the box: two surface edges opened and driven straight, left and right") {
  struct Case {
    const char* name;
    NodeId n1, n2, n3;
    DriveDirection dir;
    uint32_t hexes;
  };
  const Case cases[] = {
      {"refine_box_straight", box_node(1, 2, 4), box_node(2, 2, 4), box_node(3, 2, 4), DriveDirection::straight, 68},
      {"refine_box_left", box_node(1, 2, 4), box_node(2, 2, 4), box_node(3, 2, 4), DriveDirection::left, 67},
      {"refine_box_right", box_node(1, 2, 4), box_node(2, 2, 4), box_node(3, 2, 4), DriveDirection::right, 67},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.name));
    Mesh src;
    Stc s;
    build_box(s, src);
    Log log;
    log.print = true;
    EditOptions o = edit_options(log);
    o.policy.direction = c.dir;
    Diag d;
    EditReport r;
    printf("refine: box, edges %u,%u,%u, %s\n", c.n1.idx() + 1, c.n2.idx() + 1, c.n3.idx() + 1,
           drive_direction_name(c.dir));
    REQUIRE_OK(refine(s, c.n1, c.n2, c.n3, o, r, d));
    print_report(c.name, r);
    CHECK(log.errors.empty());
    for (const std::string& e : log.errors) MESSAGE(e);
    CHECK(r.pillows == 0);
    CHECK(r.hexes_after == c.hexes);
    CHECK(r.quads_after == 98);
    CHECK(r.first_case == LoopCase::split);   // opening: case 1 read backwards (two loops spliced)
    CHECK(r.last_case == LoopCase::splice);   // closing: case 3 read backwards (split again)
    CHECK(r.loops_after == 12);
    CHECK(r.inverted_after == 0);
    CHECK(r.max_surface_distance < 1e-9);
    if (have_hexcheck()) {
      double sj = 0;
      CHECK(write_and_check(s, &src, c.name, &sj));
    }
  }
}

TEST_CASE("refine the box: edges on two sides of one quad are refused and change nothing") {
  Mesh src;
  Stc s;
  build_box(s, src);
  Diag d;
  StcSnapshot start;
  REQUIRE_OK(start.save(s, d));
  Log log;
  EditOptions o = edit_options(log);
  EditReport r;
  // n1 n2 n3 on one surface quad: the opened quad and that quad would share two edges (a node of
  // surface valence two, Figure 16's triangle-like quads), and the blade would wrap the corner
  // hex, making degree-2 2-cells all the way down.
  CHECK(refine(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(2, 3, 4), o, r, d) == Status::invalid_argument);
  MESSAGE(std::string(d.message()));
  CHECK(start.same_as(s));
  // Allowed, the drive goes through but the result fails the mesh check (node of surface
  // valence two), so refine still changes nothing.
  o.policy.allow_doublets = true;
  const Status st = refine(s, box_node(1, 2, 4), box_node(2, 2, 4), box_node(2, 3, 4), o, r, d);
  CHECK(st != Status::ok);
  MESSAGE(std::string(d.message()));
  CHECK(start.same_as(s));
}

TEST_CASE("coarsen and refine the shared sphere mesh") {
  Mesh src;
  if (!load_sphere(src)) return;
  Diag d;
  Stc s;
  REQUIRE_OK(build_stc_from_hexes(src, s, d));
  StcSnapshot start;
  REQUIRE_OK(start.save(s, d));
  const uint32_t hexes0 = count_live_hexes(s);
  CHECK(hexes0 == 3592);

  // Coarsen: the first surface quads, in order, until one collapses through.
  uint32_t tried = 0, refused = 0;
  bool done = false;
  for (QuadId q : s.quad_nodes.ids()) {
    if (tried >= 40 || done) break;
    ++tried;
    const HalfFaceId side = s.quad_link[q];
    const uint32_t len = s.dual.chord_steps.row_size(s.dual.quad_chord[q]);
    Log log;
    EditOptions o = edit_options(log);
    EditReport r;
    const Status st = coarsen(s, side, o, r, d);
    if (st != Status::ok) {
      ++refused;
      MESSAGE("coarsen at quad " << q.idx() + 1 << " refused: " << std::string(d.message()));
      CHECK(start.same_as(s));
      continue;
    }
    done = true;
    printf("coarsen: sphere, element %u side %u (chord of %u hexes)\n", side.idx() / 6 + 1,
           hex::kFaceToExodusSide[side.idx() % 6], len);
    print_report("coarsen sphere", r);
    CHECK(log.errors.empty());
    for (const std::string& e : log.errors) MESSAGE(e);
    if (r.pillows == 0) CHECK(r.hexes_after == hexes0 - len);
    else CHECK(r.hexes_after > hexes0 - len);
    CHECK(r.quads_after == r.quads_before - 2);
    CHECK(r.inverted_after == 0);
    CHECK(r.max_surface_distance < 1e-6);
    if (have_hexcheck()) {
      double sj = 0;
      CHECK(write_and_check(s, &src, "coarsen_sphere", &sj));
    }
  }
  CHECK(done);
  printf("  (coarsen: %u faces tried, %u refused)\n", tried, refused);

  // Coarsen at an interior face: the first interior faces (by hex) that collapse through.
  Stc u;
  REQUIRE_OK(build_stc_from_hexes(src, u, d));
  StcSnapshot ustart;
  REQUIRE_OK(ustart.save(u, d));
  tried = refused = 0;
  done = false;
  for (HexId h : u.hex_nodes.ids()) {
    for (uint32_t f = 0; f < 6 && !done && tried < 40; ++f) {
      const HalfFaceId side = half_face(h, f);
      if (!u.link[side].is_half_face() || u.link[side].half_face() < side) continue;
      ++tried;
      const uint32_t len = u.dual.chord_steps.row_size(u.dual.hex_chord[h.idx() * 3 + axis_of(f)]);
      const bool blind = u.dual.chord_flags[u.dual.hex_chord[h.idx() * 3 + axis_of(f)]] & kChordBlind;
      Log log;
      EditOptions o = edit_options(log);
      EditReport r;
      const Status st = coarsen(u, side, o, r, d);
      if (st != Status::ok) {
        ++refused;
        MESSAGE("interior coarsen at element " << h.idx() + 1 << " side "
                << int(hex::kFaceToExodusSide[f]) << (blind ? " (blind chord)" : "") << ": "
                << std::string(d.message()));
        CHECK(ustart.same_as(u));
        continue;
      }
      done = true;
      printf("coarsen: sphere, interior face of element %u side %u (chord of %u hexes)\n",
             h.idx() + 1, hex::kFaceToExodusSide[f], len);
      print_report("coarsen sphere interior", r);
      CHECK(log.errors.empty());
      for (const std::string& e : log.errors) MESSAGE(e);
      CHECK(r.wedges_formed == 2);
      // The chord's hexes go; pillows (if degree-2 2-cells formed) add some back.
      if (r.pillows == 0) CHECK(r.hexes_after == hexes0 - len);
      else CHECK(r.hexes_after > hexes0 - len);
      // A blind chord goes whole with the surface untouched (the wedges meet); an open one
      // takes a quad at each end.
      CHECK(r.quads_after == r.quads_before - (blind ? 0 : 2));
      CHECK(r.loops_after == r.loops_before);
      CHECK(r.inverted_after == 0);
      printf("    (the chord is %s)\n", blind ? "blind: the two wedges met and the ring went" : "open");
      if (have_hexcheck()) {
        double sj = 0;
        CHECK(write_and_check(u, &src, "coarsen_sphere_interior", &sj));
      }
    }
    if (done || tried >= 40) break;
  }
  CHECK(done);
  printf("  (interior coarsen: %u faces tried, %u refused)\n", tried, refused);

  // Refine: surface nodes in order, with two of their surface edges that are not in one quad,
  // until one drives through; the stuck ones must change nothing.
  Stc t;
  REQUIRE_OK(build_stc_from_hexes(src, t, d));
  StcSnapshot tstart;
  REQUIRE_OK(tstart.save(t, d));
  uint32_t attempts = 0, stuck = 0, other = 0;
  done = false;
  std::vector<std::vector<uint32_t>> nbrs(t.node_xyz.size());
  for (QuadId q : t.quad_nodes.ids())
    for (int i = 0; i < 4; ++i) {
      const uint32_t a = t.quad_nodes[q].n[i].idx(), b = t.quad_nodes[q].n[(i + 1) & 3].idx();
      nbrs[a].push_back(b);
    }
  auto share_quad = [&](uint32_t a, uint32_t b, uint32_t c) {
    for (QuadId q : t.quad_nodes.ids()) {
      int k = 0;
      for (int i = 0; i < 4; ++i) {
        const uint32_t v = t.quad_nodes[q].n[i].idx();
        k += v == a || v == b || v == c;
      }
      if (k == 3) return true;
    }
    return false;
  };
  for (uint32_t n2 = 0; n2 < t.node_xyz.size() && !done && attempts < 60; ++n2) {
    if (nbrs[n2].size() != 4) continue;  // valence-4 surface nodes: the edge pairs run across
    for (size_t i = 0; i < nbrs[n2].size() && !done; ++i)
      for (size_t j = i + 1; j < nbrs[n2].size() && !done; ++j) {
        const uint32_t n1 = nbrs[n2][i], n3 = nbrs[n2][j];
        if (share_quad(n1, n2, n3)) continue;
        ++attempts;
        Log log;
        EditOptions o = edit_options(log);
        EditReport r;
        const Status st = refine(t, NodeId(n1), NodeId(n2), NodeId(n3), o, r, d);
        if (st != Status::ok) {
          if (st == Status::wedge_stuck) ++stuck;
          else ++other;
          MESSAGE("refine " << n1 + 1 << "," << n2 + 1 << "," << n3 + 1 << ": " << std::string(d.message()));
          CHECK(tstart.same_as(t));
          continue;
        }
        done = true;
        printf("refine: sphere, edges %u,%u,%u straight\n", n1 + 1, n2 + 1, n3 + 1);
        print_report("refine sphere", r);
        CHECK(log.errors.empty());
        for (const std::string& e : log.errors) MESSAGE(e);
        CHECK(r.hexes_after > r.hexes_before);
        CHECK(r.quads_after == r.quads_before + 2);
        CHECK(r.inverted_after == 0);
        CHECK(r.max_surface_distance < 1e-6);
        if (have_hexcheck()) {
          double sj = 0;
          CHECK(write_and_check(t, &src, "refine_sphere", &sj));
        }
      }
  }
  printf("  (refine: %u edge pairs tried, %u stuck, %u failed otherwise)\n", attempts, stuck, other);
  CHECK(done);
}
