// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "io/input_config.hpp"
#include "io/reader_util.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// How write_pcd encodes the body (PCL's three DATA kinds).
enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Reads a PCD file (v0.5–0.7; DATA ascii, binary or binary_compressed) without filtering:
/// fields x y z (float or double), others skipped; VIEWPOINT (tx ty tz qw qx qy qz) becomes
/// T_file_sensor, the points stay in the frame they are stored in (the viewpoint's parent).
RawScan read_pcd_raw(const std::string& path, const InputConfig& config);

/// read_pcd_raw followed by finish_scan: points in metres, filtered and counted, α set.
Scan read_pcd(const std::string& path, const InputConfig& config = InputConfig{});

/// Writes x y z float32 and VIEWPOINT = scan.T_world_sensor, via PATH.tmp and a rename.
void write_pcd(const std::string& path, const Scan& scan, PcdEncoding encoding);

}  // namespace recur3d::io
