// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "io/input_config.hpp"

namespace recur3d::io {

/// One scan of a manifest, with the input settings that apply to it.
struct ManifestScan {
    std::string file;    ///< absolute or relative to the working folder (resolved already)
    InputConfig config;  ///< caller's config, then the manifest's input:, then this entry's keys
    /// Replaces the pose from the file (maps the file frame to the world, metres).
    std::optional<Eigen::Isometry3d> T_world_file;
};

/// A parsed data set manifest (YAML): name, input: section, scans: list.
struct Manifest {
    std::string name;                 ///< `name:`, else the manifest's file stem
    std::vector<ManifestScan> scans;  ///< in the order listed
};

/// Parses a manifest:
///   name: corridor                 # optional
///   input: {min_range_m: 0.48}     # optional InputConfig keys for every scan
///   scans:
///     - file: scan000.3d           # relative to the manifest's folder
///       format: 3dtk               # optional, else by extension
///       pose: [16 numbers]         # optional row-major 4x4, metres
///       alpha_h_deg: 0.5           # optional; also alpha_v_deg, unit_scale, min/max_range_m
/// Unknown keys, bad values and invalid settings throw std::runtime_error naming the key and
/// the manifest file. `base` supplies the settings the manifest leaves out (format ignored).
Manifest read_manifest(const std::string& path, const InputConfig& base = InputConfig{});

}  // namespace recur3d::io
