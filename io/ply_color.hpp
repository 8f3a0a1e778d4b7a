// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "stages/types.hpp"

namespace recur3d::io {

/// The vertices of a PLY file with their colours, as the renderer needs them.
struct ColoredPly {
    PointCloud points;                             ///< x y z as stored (file frame, file units)
    std::vector<std::array<std::uint8_t, 3>> rgb;  ///< one per point; empty if has_colour false
    bool has_colour = false;                       ///< the vertices carry red, green and blue
    std::vector<std::string> comments;             ///< header comment lines, without "comment "
};

/// Reads vertex x y z (float or double) and, if all three are present, red green blue (uchar;
/// other integer types are clamped to 0..255) from an ascii, binary_little_endian or
/// binary_big_endian PLY; other properties and elements are skipped, points are not filtered.
/// Throws std::runtime_error naming the file and what was expected on any malformed input.
ColoredPly read_ply_colored(const std::string& path);

}  // namespace recur3d::io
