// Degree-2 2-cells: counting them and removing them by pillows, on a solid ring whose cross
// section holds a quad doublet (two quads sharing two edges), so that a ring of hex pairs shares
// two faces each all the way round inside the solid; checked by check_stc (strict), check_hex_mesh
// and hexcheck.py.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io_exodus/exodus_io.h"
#include "stc/check/check.h"
#include "stc/dual/stc.h"
#include "stc/geom/mesh_check.h"
#include "stc/geom/quality.h"
#include "stc/wedge/wedge.h"
#include "support/wedge_fixtures.h"

using namespace stc;
using namespace stc::wedgetest;

namespace {

struct Log {
  std::vector<std::string> errors;
  uint32_t steps = 0;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Log* l = static_cast<Log*>(u);
    Diag d;
    if (check_stc(s, 0, d) != Status::ok) l->errors.push_back(d.message());
    ++l->steps;
    printf("  step %u %s at hex %u: hexes %u, sheets %u, degree-2 %u\n", st.index + 1,
           wedge_op_name(st.op), st.hex.idx() + 1, st.hexes, st.sheets, st.degree2);
  }
};

// A 3 x 3 grid of unit quads whose centre quad a b c d is split into the doublet (a b c e),
// (a e c d), revolved `layers` times around the z axis (radius 4 to 7): the doublet's edges a-e
// and e-c sweep a ring of hex pairs sharing two faces around the edges swept by e.
void doublet_ring(Mesh& m, uint32_t layers) {
  m.clear();
  std::vector<double> x, y;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      x.push_back(i);
      y.push_back(j);
    }
  x.push_back(1.4);  // e, off the diagonal a-c
  y.push_back(1.6);
  auto g = [](int i, int j) { return uint32_t(i + 4 * j); };
  std::vector<std::array<uint32_t, 4>> quads;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      if (!(i == 1 && j == 1)) quads.push_back({g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)});
  const uint32_t a = g(1, 1), b = g(2, 1), c = g(2, 2), dd = g(1, 2), e = 16;
  quads.push_back({a, b, c, e});
  quads.push_back({a, e, c, dd});
  const uint32_t nv = 17;
  for (uint32_t k = 0; k < layers; ++k) {
    const double t = 2 * M_PI * k / layers;
    for (uint32_t v = 0; v < nv; ++v) {
      const bool ok = m.xyz.push_back(Vec3{(4 + x[v]) * std::cos(t), (4 + x[v]) * std::sin(t), y[v]});
      (void)ok;
    }
  }
  for (uint32_t k = 0; k < layers; ++k)
    for (const auto& q : quads) {
      const uint32_t k1 = (k + 1) % layers;
      Hex8 h;
      // Bottom ring at angle k+1, top at k: with the quad counterclockwise in (r, z) this is
      // positively oriented (the revolution runs the other way round the hex's z axis).
      for (int i = 0; i < 4; ++i) {
        h.n[i] = NodeId(q[i] + nv * k1);
        h.n[4 + i] = NodeId(q[i] + nv * k);
      }
      const bool ok = m.hexes.push_back(h);
      (void)ok;
    }
  BlockInfo bi{};
  bi.exodus_id = 1;
  bi.kind = ElemKind::hex8;
  bi.count = static_cast<uint32_t>(m.hexes.size());
  const bool ok = m.blocks.push_back(bi);
  (void)ok;
}

}  // namespace

TEST_CASE("degree-2 2-cells: a ring of doublets removed by pillowing column segments") {
  Mesh m;
  const uint32_t layers = 8;
  doublet_ring(m, layers);
  Diag d;
  Stc s;
  REQUIRE_OK(build_stc_from_hexes(m, s, d));
  {  // the regular grid hexes are positively oriented
    Vec3 p[8];
    for (int i = 0; i < 8; ++i) p[i] = m.xyz[m.hexes[HexId(0)].n[i]];
    CHECK(geom::hex_scaled_jacobian(p) > 0);
  }
  REQUIRE_OK(check_stc(s, 0, d));
  CHECK(check_stc(s, kCheckStrict, d) == Status::invalid_stc);
  geom::QualityStats q0;
  geom::mesh_quality(m, q0);
  printf("doublet ring quality: min scaled Jacobian %.3f, %zu inverted of %zu\n", q0.min, q0.inverted, q0.count);
  {
    Mesh c;
    REQUIRE_OK(c.copy_from(m, d));
    Vec<uint8_t> fx;
    REQUIRE_OK(geom::boundary_node_mask(c, fx, d));
    geom::SmoothOptions so0;
    geom::SmoothReport sr0;
    REQUIRE_OK(geom::smooth_mesh(c, fx, so0, sr0, d));
    printf("  (the ring itself smoothed: inverted %zu -> %zu)\n", sr0.inverted_before, sr0.inverted_after);
  }
  Degree2Count before;
  REQUIRE_OK(count_degree2(s, before, d, true));
  printf("doublet ring: %zu hexes, degree-2 2-cells %u, hex pairs sharing two faces %u, face digons "
         "%u\n",
         s.hex_nodes.size(), before.two_cells, before.hex_pairs, before.face_digons);
  CHECK(before.two_cells == layers);  // the edge through e of every layer
  CHECK(before.hex_pairs == layers);
  CHECK(before.face_digons > 0);
  CHECK(before.surface_digons == 0);
  Log log;
  WedgeOptions o;
  o.on_step = &Log::on_step;
  o.user = &log;
  uint32_t found = 0, pillows = 0;
  REQUIRE_OK(remove_degree2(s, o, &found, &pillows, d));
  CHECK(found == before.two_cells);
  CHECK(log.errors.empty());
  for (const std::string& e : log.errors) MESSAGE(e);
  Degree2Count after;
  REQUIRE_OK(count_degree2(s, after, d, true));
  CHECK(after.two_cells == 0);
  CHECK(after.hex_pairs == 0);
  CHECK(after.face_digons == 0);
  REQUIRE_OK(check_stc(s, kCheckStrict, d));
  printf("  removed: %u degree-2 2-cells by %u pillows, %u hexes now\n", found, pillows, count_live_hexes(s));
  Mesh out;
  REQUIRE_OK(stc_to_mesh(s, &m, out, d));
  geom::MeshCheckReport r;
  REQUIRE_OK(geom::check_hex_mesh(out, nullptr, r, d));
  CHECK_MESSAGE(r.valid, std::string(r.message));
  CHECK(r.hex_pairs_sharing_2plus_faces == 0);
  CHECK(r.bad_vertex_links == 0);
  // The doublet's quad has a reflex corner, so hexes start inverted.
  Vec<uint8_t> fixed;
  REQUIRE_OK(geom::boundary_node_mask(out, fixed, d));
  geom::SmoothOptions so;
  so.laplacian_iterations = 30;
  so.max_iterations = 400;
  geom::SmoothReport sr;
  REQUIRE_OK(geom::smooth_mesh(out, fixed, so, sr, d));
  // Reported, not asserted: smooth_mesh does not untangle this ring, not even without the pillows
  // (see the line above); the removal's job is the topology, checked below.
  printf("  smoothed: min scaled Jacobian %.3f -> %.3f, inverted %zu -> %zu\n", sr.min_sj_before,
         sr.min_sj_after, sr.inverted_before, sr.inverted_after);
  const std::string shared = std::string(STC_SHARED_DIR) + "/tools/hexcheck.py";
  if (FILE* f = fopen(shared.c_str(), "rb")) {
    fclose(f);
    const std::string dir = std::string(STC_BINARY_DIR) + "/wedge-out";
    mkdir(dir.c_str(), 0755);
    const std::string path = dir + "/degree2_ring.exo";
    exo::WriteRequest w;
    w.mesh = &out;
    w.overwrite = true;
    REQUIRE_OK(exo::write_exodus(path.c_str(), w, d));
    const std::string cmd = "/usr/bin/python3 " + shared + " " + path + " --json";
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    std::string text;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) text += buf;
    const int rc = pclose(p);
    printf("    hexcheck.py degree2_ring: %s", text.c_str());
    CHECK_MESSAGE(rc == 0, text);
  }
}
