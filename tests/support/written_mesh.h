// The C API tests' check of a hex mesh as a user gets it: the current mesh written to Exodus
// and its boundary to OBJ in the build directory, the one checked against the other.
// Header-only: only tests/test_*.cpp are compiled. Tests may use the standard library.
#pragma once
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "stc/stc.h"

namespace stc {
namespace testmesh {

struct WrittenMesh {
  std::string exo, obj;  // left for the caller to read and remove
  stc_mesh_check check;  // the mesh in exo against the boundary in obj
};

// Writes ctx's current mesh to STC_BINARY_DIR/<stem>.exo and its boundary (as
// stc_write_boundary_obj writes it) to <stem>_surface.obj, and checks the one against the other.
inline WrittenMesh write_and_check(stc_context* ctx, const char* stem) {
  WrittenMesh w;
  w.exo = std::string(STC_BINARY_DIR) + "/" + stem + ".exo";
  w.obj = std::string(STC_BINARY_DIR) + "/" + stem + "_surface.obj";
  remove(w.exo.c_str());
  REQUIRE(stc_write_exodus(ctx, w.exo.c_str(), nullptr) == STC_OK);
  REQUIRE(stc_write_boundary_obj(ctx, w.obj.c_str(), 1) == STC_OK);
  memset(&w.check, 0, sizeof w.check);
  w.check.struct_size = sizeof w.check;
  REQUIRE(stc_check_mesh_file(ctx, w.exo.c_str(), w.obj.c_str(), &w.check) == STC_OK);
  return w;
}

}  // namespace testmesh
}  // namespace stc
