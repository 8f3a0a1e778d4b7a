// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/geometry.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace recur3d {

Eigen::Matrix3d rotation_xyz(double theta_x, double theta_y, double theta_z) {
    return (Eigen::AngleAxisd(theta_x, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(theta_y, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(theta_z, Eigen::Vector3d::UnitZ()))
        .toRotationMatrix();
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    return svd.matrixU() * d * svd.matrixV().transpose();
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    // atan2 of |a×b| and a·b keeps precision where acos of the dot product loses it.
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace recur3d
