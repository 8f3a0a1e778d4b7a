// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "io/r3d_file.hpp"
#include "stages/types.hpp"

namespace recur3d::pipeline {

/// Roll, pitch, yaw in radians with R = Rz(yaw)·Ry(pitch)·Rx(roll); pitch in [−π/2, π/2], and
/// roll = 0 at the gimbal lock (|pitch| = π/2).
Eigen::Vector3d roll_pitch_yaw(const Eigen::Matrix3d& rotation);

/// Human-readable summary of a data set read from path: per scan name, points, dropped points by
/// kind, bounding box (m), sensor pose (translation m, roll/pitch/yaw deg), α_h/α_v (deg) and
/// where α came from; then a totals line. Ends with a newline.
std::string inspect_report(const Dataset& data, const std::string& path);

/// Human-readable summary of a compact file: format version and writer, per scan the name,
/// points, sensor pose, α, instances and directly coded cells with their grid; the bytes of
/// every section (and their share); the stored config. Ends with a newline.
std::string r3d_report(const io::R3dFile& file,
                       const std::vector<io::R3dSection>& sections,
                       std::uint64_t file_bytes,
                       const std::string& path);

}  // namespace recur3d::pipeline
