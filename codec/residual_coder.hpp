// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The residual of one scan: its data points that nothing decoded so far explains within σ_i,
// coded with the spherical coder on the coarsest grid that still meets the inlier target (rate
// control), in bands of rows that decode independently (so decoding runs on every core).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "codec/spherical_coder.hpp"
#include "stages/types.hpp"

namespace recur3d::codec {

/// Rate control of the residual.
struct ResidualConfig {
    /// Share of each scan's data points that must have a decoded point within σ_i; (0, 1].
    double target_inliers = 0.95;
    /// Cells per independently decodable band (rows are never split); >= 1024.
    std::size_t band_cells = 65536;
    /// Angular steps tried, as multiples of α (finest first).
    std::vector<double> angle_factors{0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2};
    /// Log-range steps tried, as multiples of tan(α/2) (finest first).
    std::vector<double> range_factors{0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0};

    template <class V>
    void visit(V& v) {
        v("target_inliers", target_inliers);
        v("band_cells", band_cells);
    }
    void validate() const {
        if (!(target_inliers > 0.0 && target_inliers <= 1.0))
            throw std::invalid_argument("target_inliers must be in (0, 1]");
        if (band_cells < 1024) throw std::invalid_argument("band_cells must be >= 1024");
    }
};

/// One independently decodable band of rows.
struct ResidualBand {
    std::uint32_t cells = 0;          ///< cells in the band
    std::vector<std::uint8_t> bytes;  ///< encode_cells stream
};

/// The coded residual of one scan.
struct ResidualScan {
    SphericalGrid grid;               ///< the grid rate control chose (steps 0 when empty)
    std::vector<ResidualBand> bands;  ///< in row order
    std::size_t cells() const {
        std::size_t n = 0;
        for (const auto& b : bands) n += b.cells;
        return n;
    }
    std::size_t bytes() const {
        std::size_t n = 0;
        for (const auto& b : bands) n += b.bytes.size();
        return n;
    }
};

/// What rate control found, for the log and the report.
struct ResidualReport {
    std::size_t points = 0;           ///< points of the scan
    std::size_t already_covered = 0;  ///< explained before the residual (instances, earlier scans)
    std::size_t coded_points = 0;     ///< points given to the coder
    std::size_t inliers = 0;          ///< points within σ_i of a decoded point, counted by rate
                                      ///< control (own cell only: a lower bound of the metric)
    double angle_factor = 0.0;        ///< chosen steps, multiples of α and tan(α/2)
    double range_factor = 0.0;
    bool target_met = false;  ///< false: even the finest grid missed the target
    double price_bits = 0.0;  ///< the coder's count of the grid the estimate chose (0: none
                              ///< met); give_up_bits when given up (the counts stop there)
    bool given_up = false;    ///< every price reached give_up_bits: nothing was coded
};

/// A point in the sensor frame as the residual coder sees it: range (at least 1 mm, as
/// cell_of), its logarithm, azimuth and elevation, and the elevation's sine and cosine.
struct PolarPoint {
    double range;
    double log_range;
    double azimuth;
    double elevation;
    double cos_elevation;
    double sin_elevation;
};

/// encode_residual's inlier estimate: of the points `pts` (σ_i in `sigmas`), how many lie within
/// σ_i of their own cell's centre at each angular step angle_factors[a]·α and range step
/// range_factors[s]·tan(α/2): counts[a·|range_factors| + s]. An estimate for choosing the steps
/// (the decoded positions decide after): the distance from a point to its cell's centre to the
/// fourth order in the angles and the third in the range step. Integer counts, the same whatever
/// the thread count.
std::vector<std::size_t> inliers_per_step(std::span<const PolarPoint> pts,
                                          std::span<const double> sigmas,
                                          double alpha_rad,
                                          std::span<const double> angle_factors,
                                          std::span<const double> range_factors);

/// What an encode_residual of a whole scan (nothing covered) keeps for a later one that codes
/// what instances leave of the same scan: every point's polar coordinates and the inlier
/// estimate's counts per step. The counts are sums over the points, so the later coding
/// computes both only for the covered points and gets the same result as without (the steps,
/// prices and bytes). Made for one scan: the points and σ (their addresses and size), the pose,
/// α and the range steps must be the same, and the later angular steps among the earlier ones;
/// otherwise it is not used.
struct ResidualReuse {
    const Point3f* points = nullptr;
    std::size_t size = 0;
    const double* sigmas = nullptr;
    Eigen::Matrix4d T_world_sensor = Eigen::Matrix4d::Zero();
    double alpha_rad = 0.0;
    std::vector<double> angle_factors;
    std::vector<double> range_factors;
    std::vector<PolarPoint> polar;    ///< of every point
    std::vector<std::size_t> counts;  ///< [a·|range_factors| + s]: points inside at those steps
};

/// Codes the points of one scan whose `covered` flag is 0, choosing the coarsest grid (least
/// bytes) with which covered + coded points within σ_i of their decoded cell reach
/// target_inliers of all points; the finest grid if none does. `sigmas` are the σ_i of
/// `world_points`, `alpha_rad` the α that σ uses. Deterministic whatever the thread count.
/// If `decoded` is given, it receives the points decode_residual will give (the chosen cells'
/// positions, in cell order), so that an encoder need not decode what it has just coded.
/// A caller that only wants the residual if it is cheaper than something else gives
/// `give_up_bits`: when the grid the inlier estimate chooses is priced (the coder's own count
/// over all cells) at least that, the scan is not coded (an empty result, report->given_up).
/// The coded bands take at least that count (their models restart), so a residual given up
/// would not have been cheaper, unless the exact inlier count had stepped to a finer grid.
/// `reuse`: used if it was made for this scan (ResidualReuse), else filled when nothing is
/// covered. `on_priced`, if given, is called with the price (bits) of the grid the estimate
/// chose as soon as that is known, before the exact inlier count and the coding: a caller can
/// start what needs only the price. It is not called when no grid meets the target (none is
/// priced), when nothing is to be coded, or when the residual is given up.
ResidualScan encode_residual(const PointCloud& world_points,
                             std::span<const std::uint8_t> covered,
                             std::span<const double> sigmas,
                             const Eigen::Isometry3d& T_world_sensor,
                             double alpha_rad,
                             const ResidualConfig& config,
                             ResidualReport* report = nullptr,
                             PointCloud* decoded = nullptr,
                             double give_up_bits = std::numeric_limits<double>::infinity(),
                             ResidualReuse* reuse = nullptr,
                             const std::function<void(double)>& on_priced = {});

/// The decoded points of a coded residual, bands in parallel, in cell order. Throws
/// std::runtime_error naming the band if a stream is inconsistent.
PointCloud decode_residual(const ResidualScan& scan, const Eigen::Isometry3d& T_world_sensor);

}  // namespace recur3d::codec
