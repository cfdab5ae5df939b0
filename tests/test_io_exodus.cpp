// Tests of the Exodus II reader and writer: the shared meshio meshes, round trips (classic,
// netCDF-4, SHELL4), every bad file with its status and named entity, atomic writing, and the
// scaled_jacobian variable and "stc:" info records of stc_write_exodus, read back with the
// exodus C library.
#include <dirent.h>
#include <exodusII.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <doctest/doctest.h>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "io_exodus/exodus_io.h"
#include "stc/stc.h"

using namespace stc;
using stc::exo::read_exodus;
using stc::exo::SideRef;
using stc::exo::write_exodus;
using stc::exo::WriteRequest;

namespace {

std::string test_dir(const char* name) {
  std::string d = std::string(STC_BINARY_DIR) + "/test_tmp/io_exodus/" + name;
  REQUIRE(system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str()) == 0);
  return d;
}

bool file_exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void spit(const std::string& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) out.push_back(e->d_name);
    closedir(d);
  }
  return out;
}

// Runs a shell command and returns its standard output (empty if it failed).
std::string run(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int r = pclose(p);
  if (rc) *rc = r;
  return out;
}

bool says(const Diag& d, const char* what) { return strstr(d.message(), what) != nullptr; }

// A structured n x n x n box of unit hexes: node (i,j,k) = i + (n+1)(j + (n+1)k); hex
// (i,j,k) = i + n(j + nk). Block 10 "bottom" is the layer k = 0, block 20 "upper" the rest.
struct Box {
  Mesh mesh;
  std::vector<std::vector<SideRef>> sides;  // [0]: z- faces, [1]: all other boundary faces
  std::vector<uint32_t> boundary_nodes;
  std::vector<double> layer;
};

Box make_box(int n) {
  Box b;
  const int m = n + 1;
  auto node = [m](int i, int j, int k) { return NodeId(uint32_t(i + m * (j + m * k))); };
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        REQUIRE(b.mesh.xyz.push_back(Vec3{0.5 * i, 0.5 * j, 0.25 * k}));
        if (i == 0 || j == 0 || k == 0 || i == n || j == n || k == n)
          b.boundary_nodes.push_back(uint32_t(i + m * (j + m * k)));
      }
  b.sides.resize(2);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Hex8 h = {{node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k),
                   node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j + 1, k + 1),
                   node(i, j + 1, k + 1)}};
        const uint32_t e = uint32_t(b.mesh.hexes.size());
        REQUIRE(b.mesh.hexes.push_back(h));
        b.layer.push_back(k);
        if (k == 0) b.sides[0].push_back(SideRef{e, 5});
        if (j == 0) b.sides[1].push_back(SideRef{e, 1});
        if (i == n - 1) b.sides[1].push_back(SideRef{e, 2});
        if (j == n - 1) b.sides[1].push_back(SideRef{e, 3});
        if (i == 0) b.sides[1].push_back(SideRef{e, 4});
        if (k == n - 1) b.sides[1].push_back(SideRef{e, 6});
      }
  BlockInfo lo = {}, hi = {};
  lo.exodus_id = 10;
  lo.kind = ElemKind::hex8;
  lo.first = 0;
  lo.count = uint32_t(n * n);
  strcpy(lo.name, "bottom");
  hi = lo;
  hi.exodus_id = 20;
  hi.first = lo.count;
  hi.count = uint32_t(n * n * n) - lo.count;
  strcpy(hi.name, "upper");
  REQUIRE(b.mesh.blocks.push_back(lo));
  REQUIRE(b.mesh.blocks.push_back(hi));
  return b;
}

// The request for a box with both side sets, the node set, an element variable and info.
struct BoxRequest {
  WriteRequest w;
  const SideRef* sets[2];
  size_t sizes[2];
  exo::ElemVar var;
  const char* info[2] = {"a 3x3x3 test box", "second line"};
  explicit BoxRequest(const Box& b) {
    w.mesh = &b.mesh;
    sets[0] = b.sides[0].data();
    sets[1] = b.sides[1].data();
    sizes[0] = b.sides[0].size();
    sizes[1] = b.sides[1].size();
    w.side_sets = sets;
    w.side_set_sizes = sizes;
    w.num_side_sets = 2;
    w.boundary_nodes = b.boundary_nodes.data();
    w.num_boundary_nodes = b.boundary_nodes.size();
    var.name = "layer";
    var.values = b.layer.data();
    w.elem_vars = &var;
    w.num_elem_vars = 1;
    w.info = info;
    w.num_info = 2;
  }
};

void check_same(const Mesh& a, const Mesh& b) {
  REQUIRE(a.xyz.size() == b.xyz.size());
  REQUIRE(a.hexes.size() == b.hexes.size());
  REQUIRE(a.quads.size() == b.quads.size());
  for (NodeId n : a.xyz.ids()) {
    CHECK(a.xyz[n].x == b.xyz[n].x);
    CHECK(a.xyz[n].y == b.xyz[n].y);
    CHECK(a.xyz[n].z == b.xyz[n].z);
  }
  for (HexId h : a.hexes.ids())
    for (int i = 0; i < 8; ++i) CHECK(a.hexes[h].n[i] == b.hexes[h].n[i]);
  for (QuadId q : a.quads.ids())
    for (int i = 0; i < 4; ++i) CHECK(a.quads[q].n[i] == b.quads[q].n[i]);
}

// Writes a file with the exodus C API directly: one block of any type, so that the reader
// sees inputs stc's own writer refuses to produce.
void write_raw(const std::string& path, const char* type, int npe, const std::vector<int>& conn,
               const std::vector<double>& x, const std::vector<double>& y,
               const std::vector<double>& z, int64_t block_id = 2) {
  ex_opts(EX_DEFAULT);
  int cws = 8, iows = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER, &cws, &iows);
  REQUIRE(id >= 0);
  const int64_t ne = npe ? int64_t(conn.size()) / npe : 0;
  REQUIRE(ex_put_init(id, "raw", 3, int64_t(x.size()), ne, ne ? 1 : 0, 0, 0) >= 0);
  if (!x.empty()) REQUIRE(ex_put_coord(id, x.data(), y.data(), z.data()) >= 0);
  if (ne) {
    REQUIRE(ex_put_block(id, EX_ELEM_BLOCK, block_id, type, ne, npe, 0, 0, 0) >= 0);
    REQUIRE(ex_put_conn(id, EX_ELEM_BLOCK, block_id, conn.data(), nullptr, nullptr) >= 0);
  }
  REQUIRE(ex_close(id) >= 0);
}

// Two unit hexes side by side (12 nodes) as raw arrays.
struct TwoHexes {
  std::vector<double> x, y, z;
  std::vector<int> conn;
  TwoHexes() {
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) {
          x.push_back(i);
          y.push_back(j);
          z.push_back(k);
        }
    auto n = [](int i, int j, int k) { return 1 + i + 3 * (j + 2 * k); };
    for (int i = 0; i < 2; ++i) {
      const int c[8] = {n(i, 0, 0), n(i + 1, 0, 0), n(i + 1, 1, 0), n(i, 1, 0),
                        n(i, 0, 1), n(i + 1, 0, 1), n(i + 1, 1, 1), n(i, 1, 1)};
      conn.insert(conn.end(), c, c + 8);
    }
  }
};

bool shared_meshes() {
  struct stat st;
  if (stat(STC_SHARED_DIR "/meshes", &st) == 0) return true;
  MESSAGE("skipped: " STC_SHARED_DIR "/meshes is absent");
  return false;
}

bool have_ncdump() {
  if (run("command -v ncdump").empty()) {
    MESSAGE("skipped: ncdump is not installed (netcdf-bin)");
    return false;
  }
  return true;
}

bool have_meshio() {
  int rc = -1;
  run("/usr/bin/python3 -c 'import meshio' 2>/dev/null", &rc);
  if (rc != 0) {
    MESSAGE("skipped: /usr/bin/python3 with meshio is not available");
    return false;
  }
  return true;
}

// meshio's count of cells of one type in a file ("-1" when reading fails).
long meshio_count(const std::string& path, const char* type) {
  const std::string out = run(
      "/usr/bin/python3 -c \"import sys, meshio; m = meshio.read(sys.argv[1]); "
      "print(sum(len(c.data) for c in m.cells if c.type == sys.argv[2]))\" '" +
      path + "' " + type + " 2>/dev/null");
  return out.empty() ? -1 : strtol(out.c_str(), nullptr, 10);
}

}  // namespace

TEST_CASE("read the shared meshio meshes (coord variable, int64 connectivity)") {
  if (!shared_meshes()) return;
  Diag d;
  Mesh m;
  auto t0 = std::chrono::steady_clock::now();
  REQUIRE_MESSAGE(read_exodus(STC_SHARED_DIR "/meshes/hexvol_sphere.exo", m, d) == Status::ok,
                  d.message());
  const double ms_sphere =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  CHECK(m.xyz.size() == 4487);
  CHECK(m.hexes.size() == 3592);
  CHECK(m.quads.size() == 0);
  REQUIRE(m.blocks.size() == 1);
  CHECK(m.blocks[0].exodus_id == 0);  // meshio numbers its blocks from 0
  CHECK(m.blocks[0].kind == ElemKind::hex8);
  CHECK(m.blocks[0].count == 3592);
  CHECK(strcmp(m.blocks[0].source_type, "HEX8") == 0);
  // First node and first hex as netCDF4-python reads them.
  CHECK(m.xyz[NodeId(0)].z == 1.0);
  CHECK(m.hexes[HexId(0)].n[0].idx() == 1148 - 1);
  CHECK(m.hexes[HexId(0)].n[7].idx() == 1986 - 1);
  t0 = std::chrono::steady_clock::now();
  REQUIRE_MESSAGE(read_exodus(STC_SHARED_DIR "/meshes/hexvol_torus_extrude.exo", m, d) ==
                      Status::ok,
                  d.message());
  const double ms_torus =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  CHECK(m.hexes.size() == 5120);
  CHECK(m.xyz.size() == 5696);
  MESSAGE("read times: sphere " << ms_sphere << " ms, torus " << ms_torus << " ms");
}

TEST_CASE("write -> read round trip of a 3x3x3 box (classic 64-bit offset file)") {
  const std::string dir = test_dir("roundtrip");
  Box b = make_box(3);
  REQUIRE(b.boundary_nodes.size() == 56);
  REQUIRE(b.sides[0].size() + b.sides[1].size() == 54);
  BoxRequest r(b);
  Diag d;
  const std::string p = dir + "/box.exo";
  REQUIRE_MESSAGE(write_exodus(p.c_str(), r.w, d) == Status::ok, d.message());
  CHECK(slurp(p).compare(0, 3, "CDF") == 0);
  CHECK(list_dir(dir).size() == 1);
  Mesh m;
  REQUIRE_MESSAGE(read_exodus(p.c_str(), m, d) == Status::ok, d.message());
  check_same(b.mesh, m);
  REQUIRE(m.blocks.size() == 2);
  CHECK(m.blocks[0].exodus_id == 10);
  CHECK(strcmp(m.blocks[0].name, "bottom") == 0);
  CHECK(m.blocks[0].first == 0);
  CHECK(m.blocks[0].count == 9);
  CHECK(m.blocks[1].exodus_id == 20);
  CHECK(strcmp(m.blocks[1].name, "upper") == 0);
  CHECK(m.blocks[1].first == 9);
  CHECK(m.blocks[1].count == 18);
  CHECK(strcmp(m.blocks[1].source_type, "HEX8") == 0);

  // The sets, records and variable as the exodus library reads them back.
  int cws = 8, iows = 0;
  float vers = 0;
  const int id = ex_open(p.c_str(), EX_READ, &cws, &iows, &vers);
  REQUIRE(id >= 0);
  char n1[64] = "", n2[64] = "", nn[64] = "";
  CHECK(ex_get_name(id, EX_SIDE_SET, 1, n1) >= 0);
  CHECK(ex_get_name(id, EX_SIDE_SET, 2, n2) >= 0);
  CHECK(ex_get_name(id, EX_NODE_SET, 1, nn) >= 0);
  CHECK(std::string(n1) == "boundary");
  CHECK(std::string(n2) == "boundary_2");
  CHECK(std::string(nn) == "boundary_nodes");
  int count = 0, df = 0;
  CHECK(ex_get_set_param(id, EX_SIDE_SET, 2, &count, &df) >= 0);
  CHECK(count == 45);
  std::vector<int> elems(count), sides(count);
  CHECK(ex_get_set(id, EX_SIDE_SET, 2, elems.data(), sides.data()) >= 0);
  CHECK(elems[0] == int(b.sides[1][0].elem) + 1);
  CHECK(sides[0] == b.sides[1][0].side);
  CHECK(ex_get_set_param(id, EX_NODE_SET, 1, &count, &df) >= 0);
  CHECK(count == 56);
  char q[4][MAX_STR_LENGTH + 1];
  char* qa[1][4] = {{q[0], q[1], q[2], q[3]}};
  CHECK(ex_inquire_int(id, EX_INQ_QA) == 1);
  CHECK(ex_get_qa(id, qa) >= 0);
  CHECK(std::string(q[0]) == "stc");
  CHECK(std::string(q[1]) == "0.1.0");
  CHECK(std::string(q[2]) == "2026-01-01");
  CHECK(std::string(q[3]) == "00:00:00");
  CHECK(ex_inquire_int(id, EX_INQ_INFO) == 2);
  CHECK(ex_inquire_int(id, EX_INQ_TIME) == 1);
  int nvars = 0;
  CHECK(ex_get_variable_param(id, EX_ELEM_BLOCK, &nvars) >= 0);
  CHECK(nvars == 1);
  std::vector<double> vals(18);
  CHECK(ex_get_var(id, 1, EX_ELEM_BLOCK, 1, 20, 18, vals.data()) >= 0);
  CHECK(vals[0] == 1.0);
  CHECK(vals[17] == 2.0);
  char cn[3][MAX_STR_LENGTH + 1];
  char* cnp[3] = {cn[0], cn[1], cn[2]};
  CHECK(ex_get_coord_names(id, cnp) >= 0);
  CHECK(std::string(cn[0]) == "x");
  CHECK(std::string(cn[2]) == "z");
  ex_close(id);

  // Equal meshes give byte-identical files (fixed QA date).
  const std::string p2 = dir + "/box2.exo";
  REQUIRE(write_exodus(p2.c_str(), r.w, d) == Status::ok);
  CHECK(slurp(p) == slurp(p2));
}

TEST_CASE("ncdump -h shows a proper Exodus file") {
  if (!have_ncdump()) return;
  const std::string dir = test_dir("ncdump");
  Box b = make_box(3);
  BoxRequest r(b);
  Diag d;
  const std::string p = dir + "/box.exo";
  REQUIRE_MESSAGE(write_exodus(p.c_str(), r.w, d) == Status::ok, d.message());
  const std::string h = run("ncdump -h '" + p + "'");
  INFO(h);
  for (const char* want :
       {"connect1:elem_type = \"HEX8\"", "connect2:elem_type = \"HEX8\"", "num_side_sets = 2",
        "ss_prop1", "elem_ss1", "side_ss1", "elem_ss2", "num_node_sets = 1", "node_ns1",
        "qa_records", "info_records", "coor_names", "eb_names", "ss_names", "ns_names",
        "coordx", "vals_elem_var1eb1", "name_elem_var", "time_whole"})
    CHECK_MESSAGE(h.find(want) != std::string::npos, "missing " << want);
}

TEST_CASE("NetCDF-4 output round trip") {
  const std::string dir = test_dir("netcdf4");
  Box b = make_box(3);
  BoxRequest r(b);
  r.w.netcdf4 = true;
  r.w.qa_timestamp = true;
  Diag d;
  const std::string p = dir + "/box4.exo";
  REQUIRE_MESSAGE(write_exodus(p.c_str(), r.w, d) == Status::ok, d.message());
  CHECK(slurp(p).compare(0, 4, "\x89HDF") == 0);
  Mesh m;
  REQUIRE_MESSAGE(read_exodus(p.c_str(), m, d) == Status::ok, d.message());
  check_same(b.mesh, m);
  REQUIRE(m.blocks.size() == 2);
  CHECK(strcmp(m.blocks[1].name, "upper") == 0);
  if (have_ncdump()) {
    CHECK(run("ncdump -k '" + p + "'").find("netCDF-4 classic model") != std::string::npos);
    const std::string h = run("ncdump -h '" + p + "'");
    CHECK(h.find("connect1:elem_type = \"HEX8\"") != std::string::npos);
  }
}

TEST_CASE("quad-only mesh round trip as one SHELL4 block") {
  const std::string dir = test_dir("shell4");
  Box b = make_box(2);
  Mesh s;
  REQUIRE(s.xyz.copy_from(b.mesh.xyz));
  // The boundary quads of the box from its side sets, each in HEX8 side order.
  static const int kSide[6][4] = {{0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6},
                                  {0, 4, 7, 3}, {0, 3, 2, 1}, {4, 5, 6, 7}};
  for (const auto& set : b.sides)
    for (const SideRef& r : set) {
      Quad4 q;
      for (int i = 0; i < 4; ++i) q.n[i] = b.mesh.hexes[HexId(r.elem)].n[kSide[r.side - 1][i]];
      REQUIRE(s.quads.push_back(q));
    }
  REQUIRE(s.quads.size() == 24);
  WriteRequest w;
  w.mesh = &s;
  Diag d;
  const std::string p = dir + "/surface.exo";
  REQUIRE_MESSAGE(write_exodus(p.c_str(), w, d) == Status::ok, d.message());
  Mesh m;
  REQUIRE_MESSAGE(read_exodus(p.c_str(), m, d) == Status::ok, d.message());
  check_same(s, m);
  REQUIRE(m.blocks.size() == 1);
  CHECK(m.blocks[0].kind == ElemKind::quad4);
  CHECK(strcmp(m.blocks[0].source_type, "SHELL4") == 0);
  if (have_ncdump()) {
    const std::string h = run("ncdump -h '" + p + "'");
    CHECK(h.find("connect1:elem_type = \"SHELL4\"") != std::string::npos);
    CHECK(h.find("info_records") != std::string::npos);  // a default info line
  }
  if (have_meshio()) CHECK(meshio_count(p, "quad") == 24);
}

TEST_CASE("meshio reads the written files with the same number of hexes") {
  if (!have_meshio()) return;
  const std::string dir = test_dir("meshio");
  Box b = make_box(3);
  BoxRequest r(b);
  Diag d;
  const std::string p = dir + "/box.exo", p4 = dir + "/box4.exo";
  REQUIRE(write_exodus(p.c_str(), r.w, d) == Status::ok);
  r.w.netcdf4 = true;
  REQUIRE(write_exodus(p4.c_str(), r.w, d) == Status::ok);
  CHECK(meshio_count(p, "hexahedron") == 27);
  CHECK(meshio_count(p4, "hexahedron") == 27);
  // A shared mesh through stc and back out, read by meshio again.
  if (!shared_meshes()) return;
  Mesh m;
  REQUIRE(read_exodus(STC_SHARED_DIR "/meshes/hexvol_torus_extrude.exo", m, d) == Status::ok);
  WriteRequest w;
  w.mesh = &m;
  const std::string pt = dir + "/torus.exo";
  REQUIRE_MESSAGE(write_exodus(pt.c_str(), w, d) == Status::ok, d.message());
  CHECK(meshio_count(pt, "hexahedron") == 5120);
}

TEST_CASE("bad files: status and the offending entity in the message") {
  const std::string dir = test_dir("bad");
  Diag d;
  Mesh keep;
  Box b = make_box(1);
  REQUIRE(keep.copy_from(b.mesh, d) == Status::ok);
  auto expect = [&](const std::string& path, Status want, std::vector<const char*> words) {
    const Status s = read_exodus(path.c_str(), keep, d);
    INFO(path << ": " << d.message());
    CHECK(s == want);
    for (const char* w : words) CHECK_MESSAGE(says(d, w), "expected '" << w << "'");
    CHECK(keep.hexes.size() == 1);  // untouched
  };

  expect(dir + "/missing.exo", Status::file_not_found, {"missing.exo"});
  expect(dir + "/no/dir/missing.exo", Status::file_not_found, {"missing.exo"});
  expect(dir, Status::io_error, {"directory"});
  spit(dir + "/text.exo", "this is a text file, not Exodus\n");
  expect(dir + "/text.exo", Status::not_exodus, {"text.exo", "not an Exodus"});
  spit(dir + "/empty.exo", "");
  expect(dir + "/empty.exo", Status::not_exodus, {"empty"});
  spit(dir + "/cdf.exo", std::string("CDF\x01garbage", 11));
  expect(dir + "/cdf.exo", Status::truncated_file, {"cdf.exo"});

  // A netCDF file that is not an Exodus file.
  {
    int nc = -1, dim = -1, var = -1;
    REQUIRE(nc_create((dir + "/plain.nc").c_str(), NC_CLOBBER, &nc) == NC_NOERR);
    REQUIRE(nc_def_dim(nc, "n", 4, &dim) == NC_NOERR);
    REQUIRE(nc_def_var(nc, "v", NC_DOUBLE, 1, &dim, &var) == NC_NOERR);
    REQUIRE(nc_close(nc) == NC_NOERR);
    expect(dir + "/plain.nc", Status::not_exodus, {"plain.nc", "Exodus"});
  }

  // Truncated copies of valid files, classic and netCDF-4, cut at many points.
  for (bool nc4 : {false, true}) {
    Box big = make_box(3);
    BoxRequest r(big);
    r.w.netcdf4 = nc4;
    const std::string full = dir + (nc4 ? "/full4.exo" : "/full.exo");
    REQUIRE(write_exodus(full.c_str(), r.w, d) == Status::ok);
    const std::string bytes = slurp(full);
    const std::string half = dir + (nc4 ? "/half4.exo" : "/half.exo");
    spit(half, bytes.substr(0, bytes.size() / 2));
    expect(half, Status::truncated_file, {"half"});
    for (int pct = 5; pct < 100; pct += 5) {
      spit(half, bytes.substr(0, bytes.size() * pct / 100));
      INFO(pct << "% of " << bytes.size() << " bytes, netcdf4 " << nc4);
      expect(half, Status::truncated_file, {});
    }
    spit(half, bytes.substr(0, bytes.size() - 1));
    expect(half, Status::truncated_file, {"bytes"});
  }

  TwoHexes t;
  // Other element types.
  {
    std::vector<int> tet = {1, 2, 4, 7, 2, 3, 5, 8};
    write_raw(dir + "/tet.exo", "TETRA4", 4, tet, t.x, t.y, t.z, 2);
    expect(dir + "/tet.exo", Status::wrong_element_type, {"block 2", "TETRA4"});
    std::vector<int> hex20(40);
    for (int i = 0; i < 40; ++i) hex20[i] = 1 + i % 12;
    write_raw(dir + "/hex20.exo", "HEX20", 20, hex20, t.x, t.y, t.z, 7);
    expect(dir + "/hex20.exo", Status::wrong_element_type, {"block 7", "HEX20", "20 nodes"});
  }
  // Connectivity out of range: element 2, node 5 is 99 (and 0 elsewhere).
  {
    std::vector<int> c = t.conn;
    c[8 + 4] = 99;
    write_raw(dir + "/range.exo", "HEX8", 8, c, t.x, t.y, t.z, 2);
    expect(dir + "/range.exo", Status::index_out_of_range,
           {"block 2", "element 2", "node 5", "99", "1..12"});
    c = t.conn;
    c[3] = 0;
    write_raw(dir + "/zero.exo", "HEX8", 8, c, t.x, t.y, t.z, 3);
    expect(dir + "/zero.exo", Status::index_out_of_range, {"block 3", "element 1", "node 4"});
  }
  // A hex repeating a node.
  {
    std::vector<int> c = t.conn;
    c[8 + 6] = c[8 + 1];
    write_raw(dir + "/repeat.exo", "HEX8", 8, c, t.x, t.y, t.z, 4);
    expect(dir + "/repeat.exo", Status::repeated_node, {"block 4", "element 2", "repeats node"});
  }
  // Non-finite coordinates.
  {
    std::vector<double> y = t.y;
    y[2] = std::numeric_limits<double>::quiet_NaN();
    write_raw(dir + "/nan.exo", "HEX8", 8, t.conn, t.x, y, t.z);
    expect(dir + "/nan.exo", Status::nonfinite_coordinate, {"node 3", "nan"});
    std::vector<double> z = t.z;
    z[10] = -std::numeric_limits<double>::infinity();
    write_raw(dir + "/inf.exo", "HEX8", 8, t.conn, t.x, t.y, z);
    expect(dir + "/inf.exo", Status::nonfinite_coordinate, {"node 11", "inf"});
  }
  // No elements at all.
  {
    write_raw(dir + "/empty_mesh.exo", "HEX8", 8, {}, t.x, t.y, t.z);
    expect(dir + "/empty_mesh.exo", Status::empty_mesh, {"no elements", "12 nodes"});
  }
  // The HEX type names other tools use are accepted; a good file still reads after all this.
  {
    write_raw(dir + "/hexname.exo", "hexahedron", 8, t.conn, t.x, t.y, t.z, 5);
    Mesh m;
    REQUIRE_MESSAGE(read_exodus((dir + "/hexname.exo").c_str(), m, d) == Status::ok, d.message());
    CHECK(m.hexes.size() == 2);
    CHECK(m.blocks[0].exodus_id == 5);
  }
}

TEST_CASE("writing: existing files are kept, failures leave nothing behind") {
  const std::string dir = test_dir("write");
  Box b = make_box(3);
  BoxRequest r(b);
  Diag d;
  const std::string p = dir + "/box.exo";
  spit(p, "precious old contents\n");
  CHECK(write_exodus(p.c_str(), r.w, d) == Status::file_exists);
  CHECK(says(d, "box.exo"));
  CHECK(slurp(p) == "precious old contents\n");
  CHECK(list_dir(dir).size() == 1);
  r.w.overwrite = true;
  REQUIRE_MESSAGE(write_exodus(p.c_str(), r.w, d) == Status::ok, d.message());
  Mesh m;
  REQUIRE(read_exodus(p.c_str(), m, d) == Status::ok);
  CHECK(m.hexes.size() == 27);
  CHECK(list_dir(dir).size() == 1);
  r.w.overwrite = false;

  // Into a directory that does not exist.
  CHECK(write_exodus((dir + "/nope/box.exo").c_str(), r.w, d) == Status::io_error);
  CHECK(says(d, "nope/box.exo"));
  CHECK(!file_exists(dir + "/nope"));
  // Over a non-empty directory (fails at the final rename, after the data is written).
  REQUIRE(system(("mkdir -p '" + dir + "/full/sub'").c_str()) == 0);
  r.w.overwrite = true;
  CHECK(write_exodus((dir + "/full").c_str(), r.w, d) == Status::io_error);
  r.w.overwrite = false;
  CHECK(list_dir(dir).size() == 2);  // box.exo and full/, no temporary

  // Bad requests are refused before any file is created.
  const std::string q = dir + "/bad.exo";
  std::vector<SideRef> bad = b.sides[0];
  bad[3].side = 7;
  r.sets[0] = bad.data();
  CHECK(write_exodus(q.c_str(), r.w, d) == Status::invalid_argument);
  CHECK(says(d, "side set 1 entry 4"));
  bad[3].side = 5;
  bad[3].elem = 27;
  CHECK(write_exodus(q.c_str(), r.w, d) == Status::invalid_argument);
  CHECK(says(d, "element 28"));
  r.sets[0] = b.sides[0].data();
  r.var.name = "a_variable_name_longer_than_32_chars";
  CHECK(write_exodus(q.c_str(), r.w, d) == Status::invalid_argument);
  r.var.name = "layer";
  Mesh broken;
  REQUIRE(broken.copy_from(b.mesh, d) == Status::ok);
  broken.hexes[HexId(4)].n[2] = NodeId(1000);
  r.w.mesh = &broken;
  CHECK(write_exodus(q.c_str(), r.w, d) == Status::index_out_of_range);
  CHECK(says(d, "hex 5"));
  broken.blocks[1].first = 10;
  broken.hexes[HexId(4)].n[2] = b.mesh.hexes[HexId(4)].n[2];
  CHECK(write_exodus(q.c_str(), r.w, d) == Status::invalid_argument);
  CHECK(says(d, "block 20"));
  Mesh empty;
  r.w.mesh = &empty;
  CHECK(write_exodus(q.c_str(), r.w, d) == Status::empty_mesh);
  CHECK(list_dir(dir).size() == 2);
}

// ---- The scaled_jacobian element variable and the "stc:" info records, through the C API ------

namespace {

// Scaled Jacobian of a hex, computed here from its definition (stc/geom/quality.h): at corner c
// the frame e_i = p[n_i] - p[c] towards its three edge neighbours, right-handed for a positive
// Exodus HEX8; det(e1 e2 e3) / (|e1| |e2| |e3|); the minimum over the 8 corners.
double sj_of(const double p[8][3]) {
  static const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                               {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
  double worst = 1.0;
  for (int c = 0; c < 8; ++c) {
    double e[3][3], len[3];
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) e[i][k] = p[nb[c][i]][k] - p[c][k];
      len[i] = std::sqrt(e[i][0] * e[i][0] + e[i][1] * e[i][1] + e[i][2] * e[i][2]);
    }
    const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                       e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                       e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    worst = std::min(worst, det / (len[0] * len[1] * len[2]));
  }
  return worst;
}

// An n x n x n grid of unit cells sheared by x += shear * z, with node (1,1,1) moved by `bump`:
// hexes away from that node are parallelepipeds with scaled Jacobian 1 / sqrt(1 + shear^2).
struct ShearedGrid {
  int n;
  std::vector<double> xyz;
  std::vector<uint32_t> hexes;
  std::vector<bool> touches_bump;  // per hex: node (1,1,1) is a corner
  ShearedGrid(int n_, double shear, const double bump[3]) : n(n_) {
    const int m = n + 1;
    for (int k = 0; k < m; ++k)
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
          double p[3] = {i + shear * k, double(j), double(k)};
          if (i == 1 && j == 1 && k == 1)
            for (int c = 0; c < 3; ++c) p[c] += bump[c];
          xyz.insert(xyz.end(), p, p + 3);
        }
    auto node = [m](int i, int j, int k) { return uint32_t(i + m * (j + m * k)); };
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const uint32_t h[8] = {node(i, j, k),         node(i + 1, j, k),
                                 node(i + 1, j + 1, k), node(i, j + 1, k),
                                 node(i, j, k + 1),     node(i + 1, j, k + 1),
                                 node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)};
          hexes.insert(hexes.end(), h, h + 8);
          touches_bump.push_back(i <= 1 && j <= 1 && k <= 1);
        }
  }
  size_t num_nodes() const { return xyz.size() / 3; }
  size_t num_hexes() const { return hexes.size() / 8; }
  double sj(size_t h) const {
    double p[8][3];
    for (int c = 0; c < 8; ++c)
      for (int k = 0; k < 3; ++k) p[c][k] = xyz[3 * hexes[8 * h + c] + k];
    return sj_of(p);
  }
};

// The element variables of a file, in order: name and values over all blocks (block order).
struct FileVars {
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;
  std::vector<std::string> info;
  int64_t num_elem = 0;
};

FileVars read_vars(const std::string& path) {
  FileVars f;
  int cws = 8, iows = 0;
  float version = 0;
  ex_opts(EX_DEFAULT);
  const int id = ex_open(path.c_str(), EX_READ, &cws, &iows, &version);
  REQUIRE(id >= 0);
  f.num_elem = ex_inquire_int(id, EX_INQ_ELEM);
  int nv = 0;
  REQUIRE(ex_get_variable_param(id, EX_ELEM_BLOCK, &nv) >= 0);
  if (nv > 0) {
    std::vector<std::vector<char>> buf(nv, std::vector<char>(MAX_STR_LENGTH + 1, '\0'));
    std::vector<char*> ptrs;
    for (auto& b : buf) ptrs.push_back(b.data());
    REQUIRE(ex_get_variable_names(id, EX_ELEM_BLOCK, nv, ptrs.data()) >= 0);
    const int64_t nb = ex_inquire_int(id, EX_INQ_ELEM_BLK);
    std::vector<int> ids(nb);
    REQUIRE(ex_get_ids(id, EX_ELEM_BLOCK, ids.data()) >= 0);
    for (int v = 0; v < nv; ++v) {
      f.names.push_back(ptrs[v]);
      std::vector<double> all;
      for (int b : ids) {
        ex_block blk;
        memset(&blk, 0, sizeof blk);
        blk.type = EX_ELEM_BLOCK;
        blk.id = b;
        REQUIRE(ex_get_block_param(id, &blk) >= 0);
        std::vector<double> vals(blk.num_entry);
        if (blk.num_entry)
          REQUIRE(ex_get_var(id, 1, EX_ELEM_BLOCK, v + 1, b, blk.num_entry, vals.data()) >= 0);
        all.insert(all.end(), vals.begin(), vals.end());
      }
      f.values.push_back(all);
    }
  }
  const int ni = (int)ex_inquire_int(id, EX_INQ_INFO);
  if (ni > 0) {
    std::vector<std::vector<char>> buf(ni, std::vector<char>(MAX_LINE_LENGTH + 1, '\0'));
    std::vector<char*> ptrs;
    for (auto& b : buf) ptrs.push_back(b.data());
    REQUIRE(ex_get_info(id, ptrs.data()) >= 0);
    for (char* p : ptrs) f.info.push_back(p);
  }
  ex_close(id);
  return f;
}

// The value of info record "stc: <key> <value>", or "" when there is none.
std::string stc_fact(const FileVars& f, const std::string& key) {
  const std::string prefix = "stc: " + key + " ";
  std::string found;
  int times = 0;
  for (const std::string& line : f.info)
    if (line.compare(0, prefix.size(), prefix) == 0 &&
        line.find(' ', prefix.size()) == std::string::npos) {
      found = line.substr(prefix.size());
      ++times;
    }
  CHECK_MESSAGE(times <= 1, "info record 'stc: " << key << "' appears " << times << " times");
  return found;
}

int var_index(const FileVars& f, const char* name) {
  for (size_t i = 0; i < f.names.size(); ++i)
    if (f.names[i] == name) return int(i);
  return -1;
}

stc_write_options write_options() {
  stc_write_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  return o;
}

}  // namespace

TEST_CASE("C API: scaled_jacobian and the stc: info records, read back with ex_get_var/ex_get_info") {
  const std::string dir = test_dir("quality_var");
  const double bump[3] = {0.25, -0.15, 0.2};
  const double shear = 0.5;
  ShearedGrid g(3, shear, bump);
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  REQUIRE_MESSAGE(stc_load_hex_mesh(ctx, g.num_nodes(), g.xyz.data(), g.num_hexes(),
                                    g.hexes.data()) == STC_OK,
                  stc_errmsg(ctx));
  stc_dual_counts dc;
  memset(&dc, 0, sizeof dc);
  dc.struct_size = sizeof dc;
  REQUIRE(stc_get_dual_counts(ctx, &dc) == STC_OK);

  stc_write_options o = write_options();
  o.dual_variables = 1;
  o.quality_variables = 1;
  o.summary_info = 1;
  const std::string p = dir + "/sheared.exo";
  REQUIRE_MESSAGE(stc_write_exodus(ctx, p.c_str(), &o) == STC_OK, stc_errmsg(ctx));
  const FileVars f = read_vars(p);
  REQUIRE(f.num_elem == int64_t(g.num_hexes()));
  const std::vector<std::string> want = {"sheet_1", "sheet_2", "sheet_3", "chord_1",
                                         "chord_2", "chord_3", "scaled_jacobian"};
  CHECK(f.names == want);
  const int v = var_index(f, "scaled_jacobian");
  REQUIRE(v >= 0);
  REQUIRE(f.values[v].size() == g.num_hexes());
  const double parallelepiped = 1.0 / std::sqrt(1.0 + shear * shear);
  double lowest = 2;
  size_t away = 0;
  for (size_t h = 0; h < g.num_hexes(); ++h) {
    const double got = f.values[v][h];
    CHECK_MESSAGE(std::fabs(got - g.sj(h)) <= 1e-12, "hex " << h + 1);
    if (!g.touches_bump[h]) {
      CHECK_MESSAGE(std::fabs(got - parallelepiped) <= 1e-12, "hex " << h + 1);
      ++away;
    } else {
      CHECK_MESSAGE(got < parallelepiped - 1e-3, "hex " << h + 1 << " is distorted by the bump");
    }
    lowest = std::min(lowest, got);
  }
  CHECK(away == 19);
  // The figure `stc check` reports is the minimum of the variable.
  stc_mesh_check mc;
  memset(&mc, 0, sizeof mc);
  mc.struct_size = sizeof mc;
  REQUIRE(stc_check_mesh_file(ctx, p.c_str(), nullptr, &mc) == STC_OK);
  CHECK(mc.min_scaled_jacobian == lowest);

  // The summary records: mesh facts from the context, history unknown without a weave report.
  CHECK(stc_fact(f, "hexes") == std::to_string(g.num_hexes()));
  CHECK(stc_fact(f, "sheets") == std::to_string(dc.sheets));
  CHECK(stc_fact(f, "chords") == std::to_string(dc.chords));
  CHECK(dc.sheets == 9);   // 3 x 3 x 3 cells: 3 sheets along each axis
  CHECK(dc.chords == 27);  // 9 chords along each axis
  CHECK(stc_fact(f, "wedges formed") == "unknown");
  CHECK(stc_fact(f, "wedges resolved") == "unknown");
  CHECK(stc_fact(f, "degree-2 2-cells removed") == "unknown");
  CHECK(stc_fact(f, "surface changed") == "unknown");

  // Only the quality variable, no summary: no "stc:" records.
  o = write_options();
  o.quality_variables = 1;
  const std::string pq = dir + "/quality_only.exo";
  REQUIRE_MESSAGE(stc_write_exodus(ctx, pq.c_str(), &o) == STC_OK, stc_errmsg(ctx));
  const FileVars fq = read_vars(pq);
  REQUIRE(fq.names == std::vector<std::string>{"scaled_jacobian"});
  CHECK(fq.values[0] == f.values[v]);
  for (const std::string& line : fq.info) CHECK(line.compare(0, 5, "stc: ") != 0);
  stc_context_destroy(ctx);
}

TEST_CASE("C API: stc_write_options from a caller built against the first, shorter struct") {
  const std::string dir = test_dir("write_options_v1");
  const double bump[3] = {0, 0, 0};
  ShearedGrid g(2, 0.0, bump);
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  REQUIRE(stc_load_hex_mesh(ctx, g.num_nodes(), g.xyz.data(), g.num_hexes(), g.hexes.data()) ==
          STC_OK);
  // The old struct ends at title; what lies beyond its struct_size is not read, whatever it is.
  stc_write_options o;
  memset(&o, 0xff, sizeof o);
  o.struct_size = offsetof(stc_write_options, quality_variables);
  o.netcdf4 = 0;
  o.overwrite = 0;
  o.qa_timestamp = 0;
  o.dual_variables = 1;
  o.title = "old caller";
  const std::string p = dir + "/old.exo";
  REQUIRE_MESSAGE(stc_write_exodus(ctx, p.c_str(), &o) == STC_OK, stc_errmsg(ctx));
  const FileVars f = read_vars(p);
  CHECK(f.names.size() == 6);
  CHECK(var_index(f, "scaled_jacobian") == -1);
  for (const std::string& line : f.info) CHECK(line.compare(0, 5, "stc: ") != 0);
  // Shorter than the first version: refused, nothing written.
  o.struct_size = offsetof(stc_write_options, quality_variables) - 1;
  const std::string p2 = dir + "/short.exo";
  CHECK(stc_write_exodus(ctx, p2.c_str(), &o) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(stc_errmsg(ctx), "struct_size") != nullptr);
  CHECK(!file_exists(p2));
  stc_context_destroy(ctx);
}

TEST_CASE("C API: a weave report gives the history records; another mesh's report is refused") {
  const std::string dir = test_dir("weave_info");
  // The surface of a 2 x 1 x 1 block of unit cubes (12 nodes, 10 quads, outward).
  std::vector<double> xyz;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) xyz.insert(xyz.end(), {double(i), double(j), double(k)});
  auto n = [](int i, int j, int k) { return uint32_t(i + 3 * (j + 2 * k)); };
  std::vector<uint32_t> quads;
  for (int i = 0; i < 2; ++i) {
    quads.insert(quads.end(), {n(i, 0, 0), n(i, 1, 0), n(i + 1, 1, 0), n(i + 1, 0, 0)});  // z-
    quads.insert(quads.end(), {n(i, 0, 1), n(i + 1, 0, 1), n(i + 1, 1, 1), n(i, 1, 1)});  // z+
    quads.insert(quads.end(), {n(i, 0, 0), n(i + 1, 0, 0), n(i + 1, 0, 1), n(i, 0, 1)});  // y-
    quads.insert(quads.end(), {n(i, 1, 0), n(i, 1, 1), n(i + 1, 1, 1), n(i + 1, 1, 0)});  // y+
  }
  quads.insert(quads.end(), {n(0, 0, 0), n(0, 0, 1), n(0, 1, 1), n(0, 1, 0)});  // x-
  quads.insert(quads.end(), {n(2, 0, 0), n(2, 1, 0), n(2, 1, 1), n(2, 0, 1)});  // x+
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  REQUIRE(stc_load_surface(ctx, xyz.size() / 3, xyz.data(), quads.size() / 4, quads.data()) ==
          STC_OK);
  stc_weave_report wr;
  memset(&wr, 0, sizeof wr);
  wr.struct_size = sizeof wr;
  REQUIRE_MESSAGE(stc_weave(ctx, nullptr, &wr) == STC_OK, stc_errmsg(ctx));
  stc_mesh_info mi;
  memset(&mi, 0, sizeof mi);
  mi.struct_size = sizeof mi;
  REQUIRE(stc_get_mesh_info(ctx, &mi) == STC_OK);
  REQUIRE(mi.hexes == wr.hexes);

  stc_write_options o = write_options();
  o.quality_variables = 1;
  o.summary_info = 1;
  o.weave_report = &wr;
  const std::string p = dir + "/woven.exo";
  REQUIRE_MESSAGE(stc_write_exodus(ctx, p.c_str(), &o) == STC_OK, stc_errmsg(ctx));
  const FileVars f = read_vars(p);
  CHECK(stc_fact(f, "hexes") == std::to_string(wr.hexes));
  CHECK(stc_fact(f, "sheets") == std::to_string(wr.sheets));
  CHECK(stc_fact(f, "chords") == std::to_string(wr.chords));
  CHECK(stc_fact(f, "wedges formed") == std::to_string(wr.wedges_formed));
  CHECK(stc_fact(f, "wedges resolved") ==
        std::to_string(wr.wedges_collapsed + wr.wedges_driven + wr.wedges_met));
  CHECK(stc_fact(f, "degree-2 2-cells removed") == std::to_string(wr.degree2_removed));
  CHECK(stc_fact(f, "surface changed") == (wr.surface_changed ? "yes" : "no"));
  // A box of two cubes weaves without wedges and keeps its surface.
  CHECK(wr.wedges_formed == 0);
  CHECK(wr.surface_changed == 0);
  const int v = var_index(f, "scaled_jacobian");
  REQUIRE(v >= 0);
  REQUIRE(f.values[v].size() == wr.hexes);
  // Each value is the scaled Jacobian of that hex as the C API returns the mesh.
  std::vector<double> nodes(3 * mi.nodes);
  std::vector<uint32_t> hexes(8 * mi.hexes);
  size_t count = 0;
  REQUIRE(stc_get_nodes(ctx, nodes.data(), mi.nodes, &count) == STC_OK);
  REQUIRE(stc_get_hexes(ctx, hexes.data(), mi.hexes, &count) == STC_OK);
  for (size_t h = 0; h < mi.hexes; ++h) {
    double pts[8][3];
    for (int c = 0; c < 8; ++c)
      for (int k = 0; k < 3; ++k) pts[c][k] = nodes[3 * hexes[8 * h + c] + k];
    CHECK_MESSAGE(std::fabs(f.values[v][h] - sj_of(pts)) <= 1e-12, "hex " << h + 1);
  }

  // A report that does not describe the current mesh: refused, naming both, nothing written.
  stc_weave_report other = wr;
  other.hexes = wr.hexes + 1;
  o.weave_report = &other;
  const std::string p2 = dir + "/wrong.exo";
  CHECK(stc_write_exodus(ctx, p2.c_str(), &o) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(stc_errmsg(ctx), "weave_report") != nullptr);
  CHECK(strstr(stc_errmsg(ctx), std::to_string(wr.hexes + 1).c_str()) != nullptr);
  CHECK(!file_exists(p2));
  CHECK(list_dir(dir).size() == 1);
  // A report from a caller built before the resolution fields: those lines say "unknown".
  stc_weave_report old_report = wr;
  old_report.struct_size = offsetof(stc_weave_report, wedges_collapsed);
  old_report.wedges_collapsed = 99;  // beyond its struct_size: never read
  old_report.surface_changed = 1;
  o.weave_report = &old_report;
  const std::string p3 = dir + "/old_report.exo";
  REQUIRE_MESSAGE(stc_write_exodus(ctx, p3.c_str(), &o) == STC_OK, stc_errmsg(ctx));
  const FileVars f3 = read_vars(p3);
  CHECK(stc_fact(f3, "wedges formed") == std::to_string(wr.wedges_formed));
  CHECK(stc_fact(f3, "wedges resolved") == "unknown");
  CHECK(stc_fact(f3, "degree-2 2-cells removed") == "unknown");
  CHECK(stc_fact(f3, "surface changed") == "unknown");
  old_report.struct_size = 1;
  CHECK(stc_write_exodus(ctx, p2.c_str(), &o) == STC_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(stc_errmsg(ctx), "struct_size") != nullptr);
  CHECK(!file_exists(p2));
  o.weave_report = &wr;
  // Without summary_info the report is not used (and so not checked).
  o.summary_info = 0;
  REQUIRE_MESSAGE(stc_write_exodus(ctx, p2.c_str(), &o) == STC_OK, stc_errmsg(ctx));
  for (const std::string& line : read_vars(p2).info) CHECK(line.compare(0, 5, "stc: ") != 0);
  stc_context_destroy(ctx);
}
