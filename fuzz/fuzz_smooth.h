// The short smoothing run both API fuzzers end with: a few sweeps of every phase of stc_smooth
// on the context's current mesh, so the fuzzers reach the untangler without taking long.
#pragma once
#include <cstdint>
#include <cstring>

#include "stc/stc.h"

inline void fuzz_smooth_briefly(stc_context* ctx, uint32_t max_iterations) {
  stc_smooth_options so;
  memset(&so, 0, sizeof so);
  so.struct_size = sizeof so;
  so.laplacian_iterations = 2;
  so.max_iterations = max_iterations;
  stc_smooth_report sr;
  memset(&sr, 0, sizeof sr);
  sr.struct_size = sizeof sr;
  (void)stc_smooth(ctx, &so, &sr);
}
