// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// ASPRS LAS 1.0–1.4, uncompressed (LAZ is refused): point data record formats 0–3 and 6–8.
#pragma once

#include <string>

#include "io/input_config.hpp"
#include "io/reader_util.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// Reads the X Y Z of every point record (int32 × scale + offset, as the public header says)
/// without filtering; other fields and the VLRs are skipped. LAS stores no sensor pose: the
/// sensor is taken to be at the origin of the file frame. Every declared size (header size,
/// offset to the points, record length, point count) is checked against the file before use.
RawScan read_las_raw(const std::string& path, const InputConfig& config);

/// read_las_raw followed by finish_scan.
Scan read_las(const std::string& path, const InputConfig& config = InputConfig{});

/// Writes LAS 1.2, point data record format 0 (20-byte records), no VLRs, via PATH.tmp and a
/// rename. Scale 0.0001 m and the offset at the bounding box's minimum (rounded to the metre),
/// so every coordinate comes back within 0.05 mm; non-finite points are refused.
void write_las(const std::string& path, const PointCloud& points);

}  // namespace recur3d::io
