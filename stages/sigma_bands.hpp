// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "stages/cell_map.hpp"
#include "stages/reconstruction.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Data points grouped into bands of similar σ, each band bucketed in a uniform grid whose cell
/// edge is the band's search radius, to find the data points within window·σ_i of a
/// reconstructed point without searching the largest σ everywhere. A query scans the (at most
/// 2×2×2) cells that its ball overlaps: no tree descent, no allocation, no sort. The learner's
/// index for ΔQ_i, the change of the fixed-point weight sums when representatives of R̂ move.
class SigmaBands {
public:
    /// Indexes `points` with their σ_i (same order) for the window window·σ_i.
    SigmaBands(const PointCloud& points, std::span<const double> sigmas, double window);

    /// Appends (data index, sign·quantized_weight) for every data point i with
    /// ||d_i − r|| ≤ window·σ_i, in (band, cell, index) order.
    void gather(const Point3f& r,
                std::int64_t sign,
                std::vector<std::pair<std::uint32_t, std::int64_t>>& out) const;

    /// One search for a representative that moves from `from` to `to` (either may be absent):
    /// appends (data index, w(to) − w(from)) for every data point whose weight changes.
    void gather_move(const Point3f* from,
                     const Point3f* to,
                     std::vector<std::pair<std::uint32_t, std::int64_t>>& out) const;

    /// For moves that lie close together (their points span a small box, e.g. one block of a few
    /// ε-voxels): appends (data index, Σ_moves w(to) − w(from)) for every data point whose
    /// weight sum changes, in (band, cell, index) order. The points near the box are collected
    /// once and tested against every move, instead of one search per move.
    void gather_moves(std::span<const RepresentativeMove> moves,
                      std::vector<std::pair<std::uint32_t, std::int64_t>>& out) const;

    /// ΔQ_i = Σ_moves w(to) − w(from) of every data point whose weight sum changes, as (data
    /// index, ΔQ_i ≠ 0) in ascending index. `block_starts` cuts `moves` into blocks of nearby
    /// moves (ascending offsets, first 0, last moves.size()), one gather_moves each. Parallel
    /// over blocks; exact integer sums, so the result does not depend on the thread count.
    std::vector<std::pair<std::uint32_t, std::int64_t>> weight_changes(
        std::span<const RepresentativeMove> moves, std::span<const std::size_t> block_starts) const;

    /// The smallest search radius of any band (window·σ_min, slightly enlarged), metres.
    double finest_radius() const { return bands_.empty() ? 0.0 : bands_.front().radius; }

private:
    struct Band {
        PointCloud points;                 // in cell order
        std::vector<std::uint32_t> index;  // data index of each band point
        std::vector<double> sigma;
        double max_sigma = 0.0;
        double radius = 0.0;  // search radius = cell edge, metres
        CellMap cells;        // cell → (begin << 32) | end in the arrays above
    };
    /// Calls f(band, k) for every band point that can be within the band's radius of the box
    /// [min(a, b), max(a, b)] (a superset of the window pairs; f applies the exact test).
    template <class F>
    void for_each_near(const Point3f& a, const Point3f& b, F&& f) const;

    std::vector<Band> bands_;
    double window_;
    std::size_t n_points_ = 0;  // N, the data points indexed
    // Which bands have points within reach of a coarse cell (its own and the 26 around it): a
    // query searches only those, usually one or two of them.
    double coarse_size_ = 1.0;
    CellMap band_mask_;
};

}  // namespace recur3d
