// Union-find over a parent array (p[x] == x at a root): the one root lookup the dual build, the
// wedge surgery and the cavity's boundary check share.
#pragma once
#include <cstdint>

namespace stc {

// The root of x, halving the path on the way (every visited node then points two steps up).
inline uint32_t uf_find(uint32_t* p, uint32_t x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

}  // namespace stc
