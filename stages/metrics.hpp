// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/data_cloud.hpp"
#include "stages/reconstruction.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Evaluation of a model (sec. IV, DESIGN.md stage 12).
struct MetricsConfig {
    int gzip_level = 6;  ///< zlib level for the gzip rate (gzip's default 6); 1..9

    template <class V>
    void visit(V& v) {
        v("gzip_level", gzip_level);
    }
    void validate() const {
        if (gzip_level < 1 || gzip_level > 9)
            throw std::invalid_argument("gzip_level must be in 1..9");
    }
};

/// Inlier and outlier shares at one multiple of σ.
struct CoverageAt {
    double sigma_factor = 1.0;  ///< the radius is this times σ
    std::size_t inliers = 0;    ///< data points with an R̂ point within factor·σ_i
    std::size_t outliers = 0;  ///< R̂ points farther than factor·σ_j from their nearest data point j
    double inlier_rate = 0.0;   ///< inliers / N
    double outlier_rate = 0.0;  ///< outliers / |R̂|
};

/// The paper's Table I quantities and the sparsification ceiling.
struct Metrics {
    std::size_t alphabet_size = 0;          ///< |A|
    std::size_t instances = 0;              ///< |M|
    std::size_t word_points = 0;            ///< Σ|s_w|
    std::size_t data_points = 0;            ///< N
    std::size_t sparse_data_points = 0;     ///< N_ε: occupied ε-voxels of the data
    std::size_t reconstruction_points = 0;  ///< |R̂|
    std::uint64_t model_bytes = 0;          ///< 12·Σ|s_w| + 28·|M|
    std::uint64_t original_bytes = 0;       ///< 12·N_ε
    double compression_rate = 0.0;          ///< model_bytes / original_bytes
    std::uint64_t model_gzip_bytes = 0;     ///< zlib size of the binary model
    std::uint64_t original_gzip_bytes = 0;  ///< zlib size of the binary ε-sparsified data
    double gzip_rate = 0.0;                 ///< model_gzip_bytes / original_gzip_bytes
    CoverageAt at_sigma;                    ///< inliers/outliers at σ_i (the paper's definition)
    CoverageAt at_2sigma;                   ///< the same at 2σ_i (one beam spacing)
    double ceiling_inlier_rate = 0.0;       ///< inliers at σ of the data itself sparsified with ε
    double ceiling_inlier_rate_2sigma = 0.0;  ///< the same at 2σ
};

/// The binary model as the byte accounting counts it: all word points as float32 xyz, then per
/// instance a uint32 word id and 6 float32 (translation, rotation vector), little-endian host
/// order.
std::vector<std::uint8_t> model_binary(const Alphabet& alphabet, const Model& model);

/// Points as float32 xyz.
std::vector<std::uint8_t> cloud_binary(const PointCloud& cloud);

/// zlib compress2 size of bytes at level.
std::uint64_t zlib_size(const std::vector<std::uint8_t>& bytes, int level);

/// Inliers at factor·σ_i (nearest R̂ point of each data point) and outliers (nearest data point j
/// of each R̂ point, farther than factor·σ_j); kd-tree queries, parallel, exact counts.
CoverageAt coverage(const PointCloud& data,
                    std::span<const double> sigmas,
                    const PointCloud& reconstruction,
                    double sigma_factor);

/// All metrics of a model of `cloud` whose R̂ is `reconstruction` (ε from it).
Metrics compute_metrics(const DataCloud& cloud,
                        std::span<const double> sigmas,
                        const Alphabet& alphabet,
                        const Model& model,
                        const Reconstruction& reconstruction,
                        const MetricsConfig& config);

}  // namespace recur3d
