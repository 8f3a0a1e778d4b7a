// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/pose_refinement.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <limits>

#include "stages/reconstruction.hpp"

namespace recur3d {
namespace {

// The rigid motion R, t minimising Σ |R·a_k + t − b_k|² (Kabsch with the reflection guard);
// a translation only for fewer than 3 pairs, where the rotation is not determined.
Eigen::Isometry3d best_rigid_motion(const std::vector<Eigen::Vector3d>& a,
                                    const std::vector<Eigen::Vector3d>& b) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const double n = static_cast<double>(a.size());
    Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < a.size(); ++k) {
        ca += a[k];
        cb += b[k];
    }
    ca /= n;
    cb /= n;
    if (a.size() >= 3) {
        Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
        for (std::size_t k = 0; k < a.size(); ++k) h += (a[k] - ca) * (b[k] - cb).transpose();
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
        if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
        T.linear() = svd.matrixV() * d * svd.matrixU().transpose();
    }
    T.translation() = cb - T.linear() * ca;
    return T;
}

}  // namespace

namespace {

// placement_cost of T, and (if `from` is given) the pairs (placed point, nearest data point)
// within the cap; +∞ if the cloud is empty.
double cost_and_pairs(const DataCloud& cloud,
                      std::span<const double> sigmas,
                      const PointCloud& word_points,
                      const Eigen::Isometry3d& T,
                      double c2,
                      std::vector<Eigen::Vector3d>* from,
                      std::vector<Eigen::Vector3d>* to) {
    if (from != nullptr) {
        from->clear();
        to->clear();
    }
    double cost = 0.0;
    Neighbor nn;
    for (const Point3f& s : word_points) {
        const Point3f p = place(T, s);
        if (!cloud.tree().nearest(p, nn)) return std::numeric_limits<double>::infinity();
        const Eigen::Vector3d q = cloud.points()[nn.index].cast<double>();
        const double d2 = (q - p.cast<double>()).squaredNorm();
        const double s2 = sigmas[nn.index] * sigmas[nn.index];
        cost += std::min(d2 / s2, c2);
        if (from != nullptr && d2 <= c2 * s2) {
            from->push_back(p.cast<double>());
            to->push_back(q);
        }
    }
    return cost;
}

}  // namespace

double placement_cost(const DataCloud& cloud,
                      std::span<const double> sigmas,
                      const PointCloud& word_points,
                      const Eigen::Isometry3d& T,
                      double max_distance_sigmas) {
    return cost_and_pairs(cloud, sigmas, word_points, T, max_distance_sigmas * max_distance_sigmas,
                          nullptr, nullptr);
}

Eigen::Isometry3d refine_pose(const DataCloud& cloud,
                              std::span<const double> sigmas,
                              const PointCloud& word_points,
                              const Eigen::Isometry3d& T,
                              const RefinementConfig& config) {
    const double c2 = config.max_distance_sigmas * config.max_distance_sigmas;
    Eigen::Isometry3d best = T;
    Eigen::Isometry3d current = T;
    double best_cost = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Vector3d> from, to;
    for (std::size_t it = 0; it <= config.iterations; ++it) {
        const double cost = cost_and_pairs(cloud, sigmas, word_points, current, c2, &from, &to);
        if (cost < best_cost) {
            best_cost = cost;
            best = current;
        }
        if (it == config.iterations || from.empty()) break;
        current = best_rigid_motion(from, to) * current;
        current.linear() = Eigen::Quaterniond(current.linear()).normalized().toRotationMatrix();
    }
    return best;
}

std::vector<Eigen::Isometry3d> refine_instance_poses(const DataCloud& cloud,
                                                     std::span<const double> sigmas,
                                                     const Alphabet& alphabet,
                                                     const std::vector<Feature>& features,
                                                     std::span<const std::uint32_t> instance_word,
                                                     const RefinementConfig& config) {
    if (instance_word.size() != features.size())
        throw std::invalid_argument("refine_instance_poses: one word per feature expected");
    std::vector<Eigen::Isometry3d> poses(features.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, features.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t f = r.begin(); f != r.end(); ++f) {
                              const std::uint32_t w = instance_word[f];
                              poses[f] =
                                  w == kNoWord || config.iterations == 0
                                      ? features[f].T_world_feature
                                      : refine_pose(cloud, sigmas, alphabet.words.at(w).points,
                                                    features[f].T_world_feature, config);
                          }
                      });
    return poses;
}

}  // namespace recur3d
