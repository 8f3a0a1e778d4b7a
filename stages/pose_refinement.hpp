// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/data_cloud.hpp"
#include "stages/model.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Pose refinement after learning (DESIGN.md, "beyond the paper"): each instance's pose is
/// fitted to the data with a few ICP iterations instead of being the feature's frame as is.
/// Off by default: the paper places every word at its feature's frame.
struct RefinementConfig {
    std::size_t iterations = 0;        ///< ICP iterations per instance; 0 = off (the paper)
    double max_distance_sigmas = 4.0;  ///< pairs farther than this many σ_j are not used; > 0

    template <class V>
    void visit(V& v) {
        v("iterations", iterations);
        v("max_distance_sigmas", max_distance_sigmas);
    }
    void validate() const {
        if (iterations > 100) throw std::invalid_argument("iterations must be <= 100");
        if (!(max_distance_sigmas > 0.0 && std::isfinite(max_distance_sigmas)))
            throw std::invalid_argument("max_distance_sigmas must be > 0");
    }
};

/// The fit of word points placed at T to the data: Σ_j min(d_j²/σ_i², c²) over the word's
/// points, d_j the distance of T·s_j to its nearest data point i and c = max_distance_sigmas.
/// Lower is better; a point beyond c·σ_i costs c² whatever its distance; +∞ for an empty cloud.
double placement_cost(const DataCloud& cloud,
                      std::span<const double> sigmas,
                      const PointCloud& word_points,
                      const Eigen::Isometry3d& T,
                      double max_distance_sigmas);

/// Point-to-point ICP of `word_points` placed at `T` against the data: each iteration pairs
/// every placed point with its nearest data point i, keeps the pairs within
/// max_distance_sigmas·σ_i, and moves T by the rigid motion that best aligns them (Kabsch; a
/// translation only when fewer than 3 pairs). Returns the pose of lowest placement_cost among T
/// and the iterates (T itself on ties), so the fit never gets worse. Deterministic.
Eigen::Isometry3d refine_pose(const DataCloud& cloud,
                              std::span<const double> sigmas,
                              const PointCloud& word_points,
                              const Eigen::Isometry3d& T,
                              const RefinementConfig& config);

/// refine_pose for every feature f with instance_word[f] != kNoWord (parallel over features,
/// each result independent of the others); other features keep their frame. Returns one pose
/// per feature.
std::vector<Eigen::Isometry3d> refine_instance_poses(const DataCloud& cloud,
                                                     std::span<const double> sigmas,
                                                     const Alphabet& alphabet,
                                                     const std::vector<Feature>& features,
                                                     std::span<const std::uint32_t> instance_word,
                                                     const RefinementConfig& config);

}  // namespace recur3d
