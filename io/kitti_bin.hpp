// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "io/input_config.hpp"
#include "io/reader_util.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// Reads a KITTI velodyne .bin (little-endian float32 x y z intensity, 16 bytes per point,
/// no header) without filtering; the sensor is at the origin. Intensities are not kept.
RawScan read_kitti_bin_raw(const std::string& path, const InputConfig& config);

/// read_kitti_bin_raw followed by finish_scan.
Scan read_kitti_bin(const std::string& path, const InputConfig& config = InputConfig{});

/// Writes x y z and intensity (0 if none given; else one per point, any float) per point.
/// An empty cloud is refused: the reader treats an empty file as an error.
void write_kitti_bin(const std::string& path,
                     const PointCloud& points,
                     const std::vector<float>* intensity = nullptr);

}  // namespace recur3d::io
