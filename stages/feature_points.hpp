// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/types.hpp"

namespace recur3d {

/// The uniform cover of a scan with feature points (paper III-C) and the support filter.
struct FeaturePointConfig {
    double radius_factor = 0.5;  ///< cover radius ρ = radius_factor · δ; > 0 (0.5: DESIGN.md)
    /// A feature needs at least this many scan points within δ (itself included); 0 = off, as in
    /// the paper (DESIGN.md, last section). Rejected features leave their points uncovered.
    unsigned min_support = 0;

    template <class V>
    void visit(V& v) {
        v("radius_factor", radius_factor);
        v("min_support", min_support);
    }
    void validate() const {
        if (!(radius_factor > 0.0)) throw std::invalid_argument("radius_factor must be > 0");
    }
};

/// Greedy Poisson-disk cover: visits the points in index order and chooses each one that has no
/// chosen point within radius_m (distance <= radius_m counts as covered); `already_chosen`
/// (e.g. interest points) are chosen before the visit. Afterwards every point lies within
/// radius_m of a chosen point. Returns the newly chosen indices in the order they were chosen
/// (ascending). Serial and deterministic; needs no thread-dependent order.
std::vector<std::uint32_t> poisson_disk_cover(const PointCloud& points,
                                              std::span<const std::uint32_t> already_chosen,
                                              double radius_m);

}  // namespace recur3d
