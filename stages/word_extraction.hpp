// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "stages/data_cloud.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// How a word's points are taken from the data (Eq. 1).
struct WordConfig {
    bool thin_to_epsilon = false;  ///< thin each word to one point per ε-voxel of its own frame
    /// Denoised words: each word point is projected onto the plane fitted (PCA) to the data
    /// points within this factor times δ of it, so a word carries the surface rather than one
    /// draw of the sensor noise. 0 = off (the paper: words are raw data points); [0, 1].
    double smooth_radius_factor = 0.0;
    /// At most this many points a word: a word with more is thinned to one point per voxel of
    /// the smallest edge (ε·√2^k, or δ/64·√2^k without thin_to_epsilon) that keeps at most this
    /// many. Bounds the learner's work and memory per instance, which otherwise grow with the
    /// density of the merged scans. 0 = no bound (the paper: every data point within δ).
    std::uint32_t max_points = 0;

    template <class V>
    void visit(V& v) {
        v("thin_to_epsilon", thin_to_epsilon);
        v("smooth_radius_factor", smooth_radius_factor);
        v("max_points", max_points);
    }
    void validate() const {
        if (!(smooth_radius_factor >= 0.0 && smooth_radius_factor <= 1.0))
            throw std::invalid_argument("smooth_radius_factor must be in [0, 1] (0 = off)");
    }
};

/// The word of feature `feature` (Eq. 1): the data's points within δ of the feature point (all
/// scans, world frame, strict <), expressed in the feature's frame, in ascending data-index
/// order; with thin_epsilon_m > 0 only the lowest-index point per ε-voxel of the word frame is
/// kept; with smooth_radius_m > 0 every kept point is first moved onto the least-squares plane
/// of the data points within smooth_radius_m of it (if there are at least 5; kept as is
/// otherwise); with max_points > 0 a word of more points is thinned as WordConfig::max_points
/// says. Descriptor and source are the feature's.
Word extract_word(const DataCloud& cloud,
                  const std::vector<Feature>& features,
                  std::uint32_t feature,
                  double delta_m,
                  double thin_epsilon_m = 0.0,
                  double smooth_radius_m = 0.0,
                  std::size_t max_points = 0);

}  // namespace recur3d
