// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// A built-in 5×7 bitmap font (printable ASCII) for the labels of the pictures: there is no font
// library among the dependencies, and a fixed font keeps the pictures byte-reproducible.
#pragma once

#include <string_view>

#include "render/render.hpp"

namespace recur3d {

/// Horizontal advance of one character, in font pixels (5 columns and a one-column gap).
inline constexpr int kGlyphAdvance = 6;
/// Height of a glyph, in font pixels.
inline constexpr int kGlyphHeight = 7;

/// Width in image pixels of `text` drawn at `scale` (no trailing gap).
int text_width(std::string_view text, int scale);

/// Draws `text` with its top-left corner at (x0, y0), each font pixel scale × scale image
/// pixels, clipped to the image. Characters outside printable ASCII are drawn as '?'.
void draw_text(Image& image, std::string_view text, int x0, int y0, int scale, Rgb colour);

/// Fills the rectangle [x0, x0 + w) × [y0, y0 + h), clipped to the image.
void fill_rect(Image& image, int x0, int y0, int w, int h, Rgb colour);

}  // namespace recur3d
