// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "io/input_config.hpp"
#include "io/reader_util.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// Reads a text file of "x y z [more columns]" lines (spaces, tabs or commas between values;
/// '#' starts a comment; blank lines skipped) without filtering; sensor at the origin.
RawScan read_xyz_raw(const std::string& path, const InputConfig& config);

/// read_xyz_raw followed by finish_scan.
Scan read_xyz(const std::string& path, const InputConfig& config = InputConfig{});

/// Writes one "x y z" line per point, shortest text that reads back bit-exactly. An empty
/// cloud is refused: the reader treats a file without points as an error.
void write_xyz(const std::string& path, const PointCloud& points);

}  // namespace recur3d::io
