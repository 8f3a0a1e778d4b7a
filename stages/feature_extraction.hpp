// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "stages/descriptor.hpp"
#include "stages/feature_points.hpp"
#include "stages/interest_points.hpp"
#include "stages/knn.hpp"
#include "stages/radius_grid.hpp"
#include "stages/range_image.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Feature extraction, DESIGN.md stages 2–5.
struct FeatureConfig {
    double delta_m = 0.10;  ///< word radius δ, metres (0.10 indoor, 0.25 outdoor); > 0
    RangeImageConfig range_image;
    InterestPointConfig interest;
    FeaturePointConfig cover;
    DescriptorConfig descriptor;

    template <class V>
    void visit(V& v) {
        v("delta_m", delta_m);
        v("range_image", range_image);
        v("interest", interest);
        v("cover", cover);
        v("descriptor", descriptor);
    }
    void validate() const {
        if (!(delta_m > 0.0)) throw std::invalid_argument("delta_m must be > 0");
    }
};

/// What extraction did with one scan.
struct FeatureCounts {
    std::size_t points = 0;               ///< points of the scan
    std::size_t interest = 0;             ///< interest-point features kept
    std::size_t uniform = 0;              ///< cover features kept
    std::size_t normal_delta = 0;         ///< kept features whose normal came from PCA within δ
    std::size_t normal_view = 0;          ///< kept features whose normal is the view direction
    std::size_t rejected_support = 0;     ///< features dropped for support < cover.min_support
    std::size_t interest_candidates = 0;  ///< pixels above the threshold before suppression
    std::size_t features() const { return interest + uniform; }
};

/// Features of one scan: interest points (ascending point index), then the cover's points in
/// the order chosen.
struct ScanFeatures {
    std::vector<Feature> features;
    FeatureCounts counts;
};

/// Features of a data set, concatenated in scan order.
struct DatasetFeatures {
    std::vector<Feature> features;
    std::vector<FeatureCounts> scans;     ///< per scan
    std::vector<std::size_t> scan_begin;  ///< features of scan s: [scan_begin[s], scan_begin[s+1])
    /// Totals over all scans.
    FeatureCounts total() const;
};

/// Where the features of one scan sit, before any is described: the scan's points in a grid for
/// radius queries (cells of patch_radius_factor·δ, the largest radius a feature asks), its
/// interest points (ascending point index) and the cover's points (in the order chosen). They
/// do not depend on cover.min_support, so a caller can find them while it works out the
/// support a feature needs (compress --alphabet does, next to the scan's direct coding).
struct FeatureSites {
    RadiusGrid grid;
    std::vector<std::uint32_t> interest;
    std::vector<std::uint32_t> uniform;
    std::size_t interest_candidates = 0;
};

/// The first half of extract_scan_features: the grid, the interest points and the cover.
FeatureSites find_feature_sites(const Scan& scan, const FeatureConfig& config);

/// The second half: the features at `sites` (found on `scan` with the same config but for
/// cover.min_support), those below cover.min_support dropped before their descriptor.
ScanFeatures describe_feature_sites(const Scan& scan,
                                    const FeatureSites& sites,
                                    std::uint32_t scan_index,
                                    const FeatureConfig& config);

/// Extracts the features of one scan (Feature::scan = scan_index). α_h and α_v must be > 0
/// when interest points are enabled (std::invalid_argument otherwise). Parallel inside and
/// bit-identical whatever the thread count.
ScanFeatures extract_scan_features(const Scan& scan,
                                   std::uint32_t scan_index,
                                   const FeatureConfig& config);

/// Extracts the features of every scan, in parallel over scans and over features.
DatasetFeatures extract_features(const Dataset& data, const FeatureConfig& config);

}  // namespace recur3d
