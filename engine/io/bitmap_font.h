// A 5 x 7 pixel bitmap font for the labels of pictures (ASCII letters, digits, punctuation).
#pragma once

#include <array>
#include <cstdint>

namespace mpstopo {

// Rows of the glyph, top first; bit 4 is the leftmost pixel. Unknown characters are blank.
std::array<std::uint8_t, 7> glyph(char c);

inline constexpr int glyph_width = 5, glyph_height = 7;

}  // namespace mpstopo
