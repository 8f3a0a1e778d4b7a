// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>

namespace recur3d {

/// R = Rx(θx)·Ry(θy)·Rz(θz), angles in radians (3DTK's .pose convention).
Eigen::Matrix3d rotation_xyz(double theta_x, double theta_y, double theta_z);

/// The closest rotation to a (nearly orthonormal) matrix, by SVD; det = +1.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);

/// Angle in radians between two directions (robust near 0 and π).
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace recur3d
