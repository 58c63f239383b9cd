#pragma once
// A 5 x 7 pixel font for the viewer's on-screen figures (no font library needed): digits,
// capital letters (small ones are drawn as capitals) and " .:/-%()=,".

#include <cstdint>

namespace hapfem::client {

/// The glyph of c: 7 rows, top first, the low 5 bits of each a row (bit 4 the leftmost);
/// a blank glyph for characters it does not have.
const uint8_t* Glyph(char c);

}  // namespace hapfem::client
