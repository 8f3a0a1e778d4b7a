// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "io/input_config.hpp"
#include "io/reader_util.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// 3DTK's left-handed (x right, y up, z forward) coordinates to the right-handed z-up world
/// (x forward, y left, z up): (x, y, z) → (z, −x, y). det = −1, a change of handedness.
Eigen::Matrix3d scan3d_to_world_axes();

/// A 3DTK pose (left-handed, file units) as the right-handed transform C·T·C⁻¹.
Eigen::Isometry3d scan3d_pose_to_world(const Eigen::Isometry3d& T_lh);

/// Reads a 3DTK .pose file: "tx ty tz" then "θx θy θz" in degrees, R = Rx·Ry·Rz; left-handed,
/// translation in file units.
Eigen::Isometry3d read_scan3d_pose(const std::string& path);

/// Reads the last matrix of a 3DTK .frames file: 16 numbers, column-major (translation in
/// elements 13–15), then a type code; left-handed, translation in file units.
Eigen::Isometry3d read_scan3d_frames(const std::string& path);

/// Reads a 3DTK "uos" scanNNN.3d (text "x y z [more columns]", centimetres unless
/// config.unit_scale says otherwise, optional first line "W x H") without filtering, with the
/// pose from scanNNN.pose, or scanNNN.frames when config.pose == "frames" (identity, logged
/// at warn, if the file is missing). Points and pose are converted to metres and the
/// right-handed z-up world; T_world_file places the points.
RawScan read_scan3d_raw(const std::string& path, const InputConfig& config);

/// read_scan3d_raw followed by finish_scan (points in the world frame).
Scan read_scan3d(const std::string& path, const InputConfig& config = InputConfig{});

/// Writes a 3DTK scan: PATH (scanNNN.3d, the points in the scan's sensor frame, converted
/// back to 3DTK's left-handed axes and to centimetres) and the matching .pose file. The
/// pose's rotation is written as Euler angles with 17 significant digits; points go through
/// the inverse pose, so a round trip is exact only to float precision.
void write_scan3d(const std::string& path, const Scan& scan);

}  // namespace recur3d::io
