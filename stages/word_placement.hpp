// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Encoding with a known alphabet without the learner: every feature's best word (descriptor
// match) is placed at the feature's frame and kept only if it fits the data and explains enough
// points no kept instance explains yet to pay for its bits. The paper's scene rebuilding runs
// the whole learner (R̂, ln L over every data point, instance reduction) for the same question;
// this asks it of the word's own points through a spherical bucket grid of the scan, so its cost
// is a few lookups a word point (docs/learning.md, "Encoding with a known alphabet").
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/model.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// How instances are chosen and priced.
struct PlacementConfig {
    /// A data point counts as explained by an instance within this many σ_i of one of its word
    /// points (below 1, so that the quantised instance still explains it at σ); (0, 1].
    double coverage_sigmas = 0.9;
    /// A word point fits where a data point lies within this many σ of it; > 0.
    double fit_sigmas = 2.0;
    /// Share of an instance's word points that must fit (else its decoded points would be
    /// outliers); [0, 1].
    double min_fit = 0.9;
    /// The price of a data point coded directly, and of an instance, in bits; > 0.
    double bits_per_point = 4.0;
    double bits_per_instance = 44.0;

    void validate() const {
        if (!(coverage_sigmas > 0.0 && coverage_sigmas <= 1.0))
            throw std::invalid_argument("placement: coverage_sigmas must be in (0, 1]");
        if (!(fit_sigmas > 0.0)) throw std::invalid_argument("placement: fit_sigmas must be > 0");
        if (!(min_fit >= 0.0 && min_fit <= 1.0))
            throw std::invalid_argument("placement: min_fit must be in [0, 1]");
        if (!(bits_per_point > 0.0) || !(bits_per_instance > 0.0))
            throw std::invalid_argument("placement: bits_per_point and bits_per_instance > 0");
    }
};

/// atan2(y, x) to within kBucketAngleError radians, several times faster than the library's:
/// the buckets need angles only that closely (their windows add the error). 0 for (0, 0).
double bucket_angle(double y, double x);
inline constexpr double kBucketAngleError = 1e-7;

/// The scan's points in buckets of its angular grid (α_h × α_v around the sensor, all points
/// of a cell kept), for "which data points lie within r of q" when r is a few σ.
class SphericalBuckets {
public:
    /// `sigmas`: σ_i of every point (they set how many cells around a query are visited).
    SphericalBuckets(const Scan& scan, std::span<const double> sigmas);
    /// A point as the buckets keep it, in cell order (so that a visit reads memory in order).
    struct Entry {
        Point3f point;        ///< scan.points[index]
        std::uint32_t index;  ///< in the scan
        double sigma;         ///< σ_index
    };
    /// Calls visit(entry) for every point in the cells around q's cell that an angle of
    /// `sigmas_out`·σ/range reaches (σ/range the scan's largest), in a fixed order: the
    /// candidates for "within sigmas_out·σ_i of q", which the caller tests.
    template <class F>
    void for_each_near(const Point3f& q, double sigmas_out, F&& visit) const;

    /// The cells for_each_near visits: rows [row_begin, row_end] (inside the grid) and columns
    /// [col_begin, col_end], which wrap around the turn (taken modulo the grid's width).
    struct Window {
        int row_begin = 0, row_end = -1, col_begin = 0, col_end = -1;
        std::size_t cells() const {
            return row_end < row_begin || col_end < col_begin
                       ? 0
                       : static_cast<std::size_t>(row_end - row_begin + 1) *
                             static_cast<std::size_t>(col_end - col_begin + 1);
        }
    };
    /// The window around q's cell that holds every point within sigmas_out·σ_i of q; empty
    /// when q is at the sensor. The angle it spans is bounded from the largest σ/range: at
    /// least one cell either side of q's, at most 1 + ⌊reach/cell⌋.
    Window window(const Point3f& q, double sigmas_out) const;

private:
    struct Polar {
        int row = 0, col = 0;
        double elevation = 0.0, azimuth = 0.0, range = 0.0, horizontal = 0.0;
    };
    bool cell_of(const Eigen::Vector3d& sensor_point, Polar& at) const;
    Eigen::Isometry3d T_sensor_world_;
    double alpha_h_ = 0.0, alpha_v_ = 0.0, elevation_min_ = 0.0;
    double sigma_per_range_ = 0.0;  // max σ_i / range_i over the scan
    int width_ = 1, height_ = 1;
    std::vector<std::uint32_t> begin_;  // CSR over cells, row-major
    std::vector<Entry> entries_;
};

/// What place_words chose and why.
struct Placement {
    std::vector<Instance> instances;  ///< kept, in the order they were chosen
    std::vector<std::uint32_t> gain;  ///< per kept instance: the points it newly explains
    std::size_t candidates = 0;       ///< features with a best word
    std::size_t fitting = 0;          ///< of those, instances whose word points fit the data
    std::size_t explained = 0;        ///< data points explained by the kept instances
};

/// The fewest points an instance must newly explain to pay for itself:
/// ⌊bits_per_instance / bits_per_point⌋ + 1.
std::uint32_t min_gain(const PlacementConfig& config);

/// Chooses the instances of `alphabet`'s words for one scan. Every feature (of this scan; its
/// `point_index` indexes `scan.points`) takes its best word (assign_words under `model`) at
/// T_world_feature; an instance is kept if at least min_fit of its word points have a data
/// point within fit_sigmas·σ, in the order of the most points newly explained first (lazy
/// greedy, ties to the lower feature index), while those points pay for it:
/// gain·bits_per_point > bits_per_instance. Deterministic whatever the thread count.
/// `buckets`: the scan's points already in buckets (built from `scan` and `sigmas`), for a
/// caller that uses them again (compress --alphabet finds what the coded instances explain);
/// built here if null.
Placement place_words(const Scan& scan,
                      std::span<const double> sigmas,
                      const std::vector<Feature>& features,
                      const Alphabet& alphabet,
                      const ModelConfig& model,
                      const PlacementConfig& config,
                      const SphericalBuckets* buckets = nullptr);

// ---- inline ----

template <class F>
void SphericalBuckets::for_each_near(const Point3f& q, double sigmas_out, F&& visit) const {
    const Window w = window(q, sigmas_out);
    const bool wraps = w.col_begin < 0 || w.col_end >= width_;
    for (int r = w.row_begin; r <= w.row_end; ++r) {
        const std::size_t row = static_cast<std::size_t>(r) * static_cast<std::size_t>(width_);
        if (!wraps) {  // the row's cells are one run of entries
            const std::uint32_t end = begin_[row + static_cast<std::size_t>(w.col_end) + 1];
            for (std::uint32_t k = begin_[row + static_cast<std::size_t>(w.col_begin)]; k != end;
                 ++k)
                visit(entries_[k]);
            continue;
        }
        for (int c = w.col_begin; c <= w.col_end; ++c) {
            int cc = c % width_;
            if (cc < 0) cc += width_;
            const std::size_t cell = row + static_cast<std::size_t>(cc);
            for (std::uint32_t k = begin_[cell]; k != begin_[cell + 1]; ++k) visit(entries_[k]);
        }
    }
}

}  // namespace recur3d
