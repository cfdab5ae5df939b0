// Small helpers for tests of the C API (header-only, doctest): contexts holding a surface (from
// a file, from an in-memory mesh, or a box), stc_weave options and reports written over.
#pragma once
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "stc/mesh/mesh.h"
#include "stc/stc.h"
#include "tests/support/weave_surfaces.h"

namespace capi_test {

// A context holding the surface at path; null (the case is skipped) when the file is absent.
inline stc_context* load(const std::string& path) {
  FILE* probe = fopen(path.c_str(), "r");
  if (!probe) {
    MESSAGE("skipped: " << path << " is absent");
    return nullptr;
  }
  fclose(probe);
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(nullptr, &ctx) == STC_OK);
  REQUIRE(stc_read_mesh(ctx, path.c_str(), STC_FORMAT_AUTO) == STC_OK);
  return ctx;
}

// A context (created with `options`, NULL for the defaults) holding the quad surface `mesh`.
inline stc_context* surface_context(const stc::Mesh& mesh, const stc_context_options* options = nullptr) {
  std::vector<double> xyz;
  std::vector<uint32_t> quads;
  for (stc::NodeId v : mesh.xyz.ids()) xyz.insert(xyz.end(), {mesh.xyz[v].x, mesh.xyz[v].y, mesh.xyz[v].z});
  for (stc::QuadId q : mesh.quads.ids())
    for (int i = 0; i < 4; ++i) quads.push_back(mesh.quads[q].n[i].idx());
  stc_context* ctx = nullptr;
  REQUIRE(stc_context_create(options, &ctx) == STC_OK);
  REQUIRE(stc_load_surface(ctx, xyz.size() / 3, xyz.data(), quads.size() / 4, quads.data()) == STC_OK);
  return ctx;
}

// A context holding the surface of an n x n x n box of unit cells.
inline stc_context* box_context(int n) {
  stc::Mesh mesh;
  weave_test::make_box_surface(n, n, n, mesh);
  return surface_context(mesh);
}

// stc_weave options: all zero (the defaults) but struct_size and allow_wedges.
inline stc_weave_options weave_options() {
  stc_weave_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.allow_wedges = 1;
  return o;
}

// A report whose every byte but struct_size is 0xab, so that what stc_weave writes shows.
inline stc_weave_report dirty_report(size_t struct_size = sizeof(stc_weave_report)) {
  stc_weave_report r;
  memset(&r, 0xab, sizeof r);
  r.struct_size = struct_size;
  return r;
}

}  // namespace capi_test
