// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "io/input_config.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// Reads one data set from a scan file (PCD, PLY, XYZ, KITTI .bin, 3DTK scanNNN.3d), a folder of
/// scans (read in name order), a YAML manifest, or an HDF5 data set. Drops non-finite, zero-range
/// and (optionally) duplicate points and counts them in Scan::dropped; fills α from the config,
/// the file, or an estimate from the data (logged). Throws std::runtime_error naming the file.
Dataset read_dataset(const std::string& path, const InputConfig& config = InputConfig{});

/// The formats read_dataset accepts, for help texts.
std::vector<std::string> supported_formats();

}  // namespace recur3d::io
