// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Writing points in the format an output file's extension names (convert, reconstruct).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "stages/types.hpp"

namespace recur3d::pipeline {

/// The output formats by extension, for --help: ".h5 .ply .pcd .xyz .las".
std::string export_formats();

/// Throws UsageError if `path` has no extension export_dataset/export_cloud can write, naming
/// the path, the extension and the ones that work. Called before any work.
void check_export_format(const std::string& path);

/// Writes `data` as its extension says: .h5 a data set (every scan with its pose, and
/// `config_yaml`); .pcd one scan with its VIEWPOINT (several are merged in the world frame at
/// the identity, with a warning); .ply every scan's points in the world frame with each pose as
/// a header comment; .xyz the points as text; .las LAS 1.2 format 0 (to 0.05 mm).
void export_dataset(const std::string& path, const Dataset& data, const std::string& config_yaml);

/// Writes a world-frame cloud as its extension says; `rgb` (one per point, may be null) is kept
/// in PLY only (the PCD and XYZ writers and data sets hold plain points: logged once), and so
/// are `ply_comments` (header comment lines, may be null; e.g. what the colours mean).
void export_cloud(const std::string& path,
                  const PointCloud& points,
                  const std::vector<std::array<std::uint8_t, 3>>* rgb,
                  const std::string& config_yaml,
                  const std::vector<std::string>* ply_comments = nullptr);

}  // namespace recur3d::pipeline
