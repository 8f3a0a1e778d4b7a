// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/knn.hpp"
#include "stages/range_image.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// The scale-adapted Laplacian-of-Gaussian interest detector on the range image (paper III-C).
struct InterestPointConfig {
    bool enabled = true;      ///< false = no interest points, the cover alone places features
    double threshold = 0.15;  ///< smallest |response| kept; the response lies in [−1, 1]; >= 0
    int max_kernel_px = 8;  ///< largest kernel half-width sampled, pixels; wider ones stride; >= 1
    /// Suppression compares each candidate's response averaged over the points within this
    /// fraction of δ (Gaussian weights, σ = half that radius; only responses of the candidate's
    /// sign count), not the response of its pixel alone, so that interest points stay put when
    /// the beams hit the structure a part of a beam apart; 0 = the pixel's own; 0..1.
    double smooth_radius_factor = 0.0;

    template <class V>
    void visit(V& v) {
        v("enabled", enabled);
        v("threshold", threshold);
        v("max_kernel_px", max_kernel_px);
        v("smooth_radius_factor", smooth_radius_factor);
    }
    void validate() const {
        if (!(threshold >= 0.0)) throw std::invalid_argument("threshold must be >= 0");
        if (max_kernel_px < 1) throw std::invalid_argument("max_kernel_px must be >= 1");
        if (!(smooth_radius_factor >= 0.0 && smooth_radius_factor <= 1.0))
            throw std::invalid_argument("smooth_radius_factor must be in [0, 1]");
    }
};

/// Interest points of one scan.
struct InterestPoints {
    std::vector<std::uint32_t> points;  ///< point indices, ascending
    std::vector<float> responses;       ///< response of each kept point, in [−1, 1]
    std::size_t candidates = 0;         ///< pixels at or above the threshold before suppression
};

/// Range-normalised LoG response of every point of the scan, in [−1, 1]; 0 for points that are
/// not the nearest of their pixel. At a pixel of range r the kernel spans δ/2 in metres, i.e.
/// (δ/2)/(r·α) pixels per axis; the response is a difference of Gaussians (σ and σ/2, σ = half
/// the kernel width) of the neighbours' range offsets, each clamped to ±δ/2 so that depth jumps
/// count as edges of bounded strength, divided by δ/2 = r·(angular kernel radius).
std::vector<float> interest_responses(const RangeImage& image,
                                      double delta_m,
                                      const InterestPointConfig& config,
                                      std::size_t point_count);

/// Detects interest points: |response| >= threshold, then non-maximum suppression in 3D: a
/// candidate survives if no point within δ/2 has a larger |response| (ties: lower index), or,
/// with smooth_radius_factor > 0, no candidate within δ/2 a larger smoothed one.
/// `tree` indexes scan.points. Deterministic and parallel.
InterestPoints detect_interest_points(const Scan& scan,
                                      const RangeImage& image,
                                      const RadiusIndex& tree,
                                      double delta_m,
                                      const InterestPointConfig& config);

/// The second half of detect_interest_points: the candidates among interest_responses' values
/// (one per point of `scan`) and their suppression, which needs the tree.
InterestPoints select_interest_points(const Scan& scan,
                                      std::span<const float> response,
                                      const RadiusIndex& tree,
                                      double delta_m,
                                      const InterestPointConfig& config);

}  // namespace recur3d
