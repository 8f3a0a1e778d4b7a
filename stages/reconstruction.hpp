// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/cell_key.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Sparsification of the reconstruction (Eq. 3).
struct ReconstructionConfig {
    double epsilon_m = 0.0;  ///< ε-voxel size, metres; 0 = min(δ/10, σ₅) (default_epsilon); >= 0

    template <class V>
    void visit(V& v) {
        v("epsilon_m", epsilon_m);
    }
    void validate() const {
        if (!(epsilon_m >= 0.0 && std::isfinite(epsilon_m)))
            throw std::invalid_argument("epsilon_m must be >= 0 (0 = automatic)");
    }
};

/// The q-quantile (0..1) of the σ_i, by the nearest-rank element floor(q·(N−1)); 0 if empty.
double sigma_quantile(std::span<const double> sigmas, double q);

/// ε = min(δ/10, σ₅), σ₅ the 5th percentile of σ_i (DESIGN.md, Notation).
double default_epsilon(double delta_m, std::span<const double> sigmas);

/// config.epsilon_m if set, else default_epsilon.
double resolve_epsilon(const ReconstructionConfig& config,
                       double delta_m,
                       std::span<const double> sigmas);

/// R̂: one real point per occupied ε-voxel, with the word it came from.
struct Reconstruction {
    PointCloud points;                ///< world frame, metres; in ascending voxel-key order
    std::vector<std::uint32_t> word;  ///< word id of each point (for colouring)
    double epsilon_m = 0.0;           ///< voxel size used
};

/// Key of the ε-voxel holding p: cell_key(p, ε), floor(p/ε) per axis, 21 bits each. Throws
/// std::out_of_range naming the coordinate if it is beyond ±2^20 voxels of the origin.
inline std::uint64_t voxel_key(const Point3f& p, double epsilon_m) {
    return cell_key(p, epsilon_m);
}

/// T·s rounded to float: the one way a word point is placed in the world (Eq. 2).
inline Point3f place(const Eigen::Isometry3d& T, const Point3f& s) {
    return (T * s.cast<double>()).cast<float>();
}

/// Contributor order inside a voxel: (instance feature index, word point index) packed in 64 bits.
inline std::uint64_t contributor_key(std::uint32_t feature, std::uint32_t point) {
    return (static_cast<std::uint64_t>(feature) << 32) | point;
}

/// A point of R̂ that leaves it (no `to`), joins it (no `from`) or moves: one voxel's
/// representative before and after a change of the model.
struct RepresentativeMove {
    Point3f from = Point3f::Zero();  ///< old position, world frame, metres
    Point3f to = Point3f::Zero();    ///< new position
    bool has_from = false;           ///< whether there was an old point
    bool has_to = false;             ///< whether there is a new point
};

/// R = ∪ T_j·s_idj (Eq. 2) sparsified to R̂ (Eq. 3) by an ε-voxel grid: of the points falling
/// in one voxel, the one with the smallest (Instance::feature, word point index, instance
/// index) is kept, so R̂ depends only on the set of placed points, not on their order.
Reconstruction reconstruct(const Alphabet& alphabet, const Model& model, double epsilon_m);

/// The cloud sparsified with the same grid, one real point per voxel (the lowest index).
PointCloud sparsify(const PointCloud& cloud, double epsilon_m);

}  // namespace recur3d
