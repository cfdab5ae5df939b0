// The hex table's functions (its values are constexpr in hex_table.h: loops over them fold to
// constants); tests/test_hex_table.cpp checks their consistency.
#include "stc/core/hex_table.h"

namespace stc {
namespace hex {

int face_position(int face, int corner) {
  for (int i = 0; i < 4; ++i)
    if (kFaceCorners[face][i] == corner) return i;
  return -1;
}

}  // namespace hex
}  // namespace stc
