// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/input_config.hpp"
#include "io/reader_util.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// How write_ply encodes the body.
enum class PlyEncoding { kAscii, kBinaryLittleEndian };

/// Reads the vertices of a PLY file (ascii, binary_little_endian, binary_big_endian) without
/// filtering: vertex x y z float or double; other properties and elements (faces with list
/// properties too) are skipped. The sensor is taken to be at the origin of the file frame.
RawScan read_ply_raw(const std::string& path, const InputConfig& config);

/// read_ply_raw followed by finish_scan.
Scan read_ply(const std::string& path, const InputConfig& config = InputConfig{});

/// Writes vertices x y z float32 and, if rgb is given (one entry per point), red green blue
/// uchar, and `comments` as header comment lines; one buffered write to PATH.tmp, then a rename.
void write_ply(const std::string& path,
               const PointCloud& points,
               const std::vector<std::array<std::uint8_t, 3>>* rgb,
               PlyEncoding encoding,
               const std::vector<std::string>* comments = nullptr);

}  // namespace recur3d::io
