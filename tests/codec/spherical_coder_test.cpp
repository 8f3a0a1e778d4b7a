// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/spherical_coder.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "codec/det_math.hpp"

namespace recur3d::codec {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(DetMath, AgreesWithLibmToAFewUlp) {
    for (int i = -20000; i <= 20000; ++i) {
        const double x = i * (4.0 * kPi / 20000.0);
        double s, c;
        det_sincos(x, s, c);
        EXPECT_NEAR(s, std::sin(x), 4e-16) << x;
        EXPECT_NEAR(c, std::cos(x), 4e-16) << x;
        const double e = i * (50.0 / 20000.0);
        EXPECT_NEAR(det_exp(e) / std::exp(e), 1.0, 1.2e-15)
            << e;  // a few ulp: the reduction at |x| = 50
    }
    double s, c;
    det_sincos(0.0, s, c);
    EXPECT_EQ(s, 0.0);
    EXPECT_EQ(c, 1.0);
    EXPECT_EQ(det_exp(0.0), 1.0);
}

// A scan of a room-like box from a sensor with pose T: points on the walls, floor and ceiling
// along a regular beam pattern with a little range noise.
PointCloud box_scan(const Eigen::Isometry3d& T, double alpha, std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, 0.004);
    PointCloud pts;
    for (double el = -0.9; el < 0.9; el += alpha)
        for (double az = -kPi; az < kPi; az += alpha) {
            const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                    std::sin(el));
            // Distance to the box [-4,6]×[-3,5]×[-1.2,1.5] around the sensor.
            double t = 1e9;
            const Eigen::Vector3d lo(-4, -3, -1.2), hi(6, 5, 1.5);
            for (int a = 0; a < 3; ++a) {
                if (d[a] > 1e-9) t = std::min(t, hi[a] / d[a]);
                if (d[a] < -1e-9) t = std::min(t, lo[a] / d[a]);
            }
            pts.push_back((T * (d * (t + noise(rng)))).cast<float>());
        }
    return pts;
}

TEST(SphericalCoder, CellsRoundTripAndPositionsStayWithinTheStep) {
    std::mt19937 rng(7);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.1, 1).normalized()));
    T.translation() = Eigen::Vector3d(10, -3, 1.5);
    const double alpha = 0.5 * kPi / 180;
    const PointCloud pts = box_scan(T, alpha, rng);
    const SphericalGrid grid = make_grid(alpha, 0.6, 1.5);
    const QuantizedScan q = quantize_scan(pts, T, grid);
    ASSERT_FALSE(q.cells.empty());
    const auto bytes = encode_cells(q.cells, grid);
    EXPECT_EQ(decode_cells(bytes, grid, q.cells.size()), q.cells);
    // The stream costs what the counter priced (within the flush bytes).
    const double priced = cells_cost_bits(q.cells, grid);
    EXPECT_NEAR(8.0 * static_cast<double>(bytes.size()), priced, 0.001 * priced + 64.0);
    // A smooth scene is cheap: well under 4 bits a cell.
    EXPECT_LT(8.0 * static_cast<double>(bytes.size()) / static_cast<double>(q.cells.size()), 4.0);

    // Each point's decoded cell lies within the quantisation bound of the point: the angle to
    // the pixel centre is at most half the pixel diagonal, the range within half a bin.
    const PointCloud decoded = cell_positions(q.cells, T, grid);
    const double beta = 0.5 * std::hypot(grid.azimuth_step_rad, grid.elevation_step_rad);
    const double grow = std::exp(0.5 * grid.log_range_step);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const double r = (pts[i].cast<double>() - T.translation()).norm();
        const double bound = r * (grow - 1.0) + r * grow * beta + 1e-5 * (1 + r);
        const double d = (decoded[q.cell_of_point[i]] - pts[i]).cast<double>().norm();
        ASSERT_LE(d, bound) << "point " << i;
    }
}

TEST(SphericalCoder, DecodedPositionsDoNotDependOnThreads) {
    std::mt19937 rng(9);
    const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const double alpha = 0.4 * kPi / 180;
    const PointCloud pts = box_scan(T, alpha, rng);
    const SphericalGrid grid = make_grid(alpha, 0.5, 1.0);
    const QuantizedScan q = quantize_scan(pts, T, grid);
    PointCloud one, four;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = cell_positions(q.cells, T, grid);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 4);
        four = cell_positions(q.cells, T, grid);
    }
    ASSERT_EQ(one.size(), four.size());
    for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], four[i]);
}

// Cells spread over the grid with several returns per pixel and gaps: the worst case of the
// traversal (multi-return pixels, empty rows, the first and last columns and rows).
TEST(SphericalCoder, IrregularCellsRoundTrip) {
    std::mt19937 rng(11);
    const SphericalGrid grid = make_grid(2.0 * kPi / 180, 1.0, 1.0);
    std::vector<Cell> cells;
    for (int i = 0; i < 3000; ++i)
        cells.push_back({static_cast<std::int32_t>(rng() % grid.rows()),
                         static_cast<std::int32_t>(rng() % grid.columns()),
                         static_cast<std::int32_t>(rng() % 400) - 200});
    cells.push_back({0, 0, -5000});
    cells.push_back({grid.rows() - 1, grid.columns() - 1, 5000});
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    EXPECT_EQ(decode_cells(encode_cells(cells, grid), grid, cells.size()), cells);
    EXPECT_TRUE(decode_cells(encode_cells({}, grid), grid, 0).empty());
}

// The counter's shortcut over empty runs prices every image as pricing each pixel does, to the
// bit: fine grids (sparse rows, long runs between beams), coarse ones, random cells with
// several returns, cells in the first and last columns, one cell, none.
TEST(SphericalCoder, PricingSkipsEmptyRunsExactly) {
    std::mt19937 rng(19);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1, 2, 0.5);
    const double alpha = 0.5 * kPi / 180;
    const PointCloud pts = box_scan(T, alpha, rng);
    for (double f : {0.3, 0.4, 0.7, 1.0, 2.5}) {
        const SphericalGrid grid = make_grid(alpha, f, 1.5);
        const QuantizedScan q = quantize_scan(pts, T, grid);
        const double fast = cells_cost_bits(q.cells, grid);
        EXPECT_EQ(fast, cells_cost_bits_every_pixel(q.cells, grid)) << "angle factor " << f;
        EXPECT_GT(fast, 0.0);
    }
    const SphericalGrid grid = make_grid(1.0 * kPi / 180, 1.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<Cell> cells;
        const int n = trial == 0 ? 1 : static_cast<int>(rng() % 5000);
        for (int i = 0; i < n; ++i) {
            const auto row = static_cast<std::int32_t>(rng() % 40);
            const auto col = static_cast<std::int32_t>(
                i % 7 == 0 ? (rng() % 2) * (grid.columns() - 1) : rng() % grid.columns());
            const auto k = static_cast<std::int32_t>(rng() % 50);
            cells.push_back({row, col, k});
            if (i % 5 == 0)
                cells.push_back({row, col, k + 1 + static_cast<std::int32_t>(rng() % 9)});
        }
        std::sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
        EXPECT_EQ(cells_cost_bits(cells, grid), cells_cost_bits_every_pixel(cells, grid))
            << "trial " << trial << ", " << cells.size() << " cells";
    }
    EXPECT_EQ(cells_cost_bits({}, grid), 0.0);
}

// A count with a bound: the full count when the bound is at least that (or infinite), else a
// partial count above the bound and at most the full one, stopped before the end (a bound far
// below gives less than the full count).
TEST(SphericalCoder, BoundedPricingIsFullUpToTheBoundAndStopsAboveIt) {
    std::mt19937 rng(11);
    const double alpha = 1.0 * kPi / 180;
    const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const PointCloud pts = box_scan(T, alpha, rng);
    for (double f : {0.5, 1.0}) {
        SCOPED_TRACE(f);
        const SphericalGrid grid = make_grid(alpha, f, 1.5);
        const QuantizedScan q = quantize_scan(pts, T, grid);
        const double full = cells_cost_bits(q.cells, grid);
        ASSERT_GT(full, 100.0);
        const std::atomic<double> inf{std::numeric_limits<double>::infinity()}, at{full},
            half{0.5 * full}, tiny{1.0};
        EXPECT_EQ(cells_cost_bits(q.cells, grid, inf), full);
        EXPECT_EQ(cells_cost_bits(q.cells, grid, at), full);
        for (const std::atomic<double>* b : {&half, &tiny}) {
            const double part = cells_cost_bits(q.cells, grid, *b);
            EXPECT_GT(part, b->load());
            EXPECT_LE(part, full);
        }
        EXPECT_LT(cells_cost_bits(q.cells, grid, tiny), 0.5 * full);
    }
}

// Damaged streams throw or decode to cells inside the grid; they never read out of bounds.
TEST(SphericalCoder, DamagedStreamsAreRejectedOrStayInTheGrid) {
    std::mt19937 rng(13);
    const double alpha = 1.0 * kPi / 180;
    const PointCloud pts = box_scan(Eigen::Isometry3d::Identity(), alpha, rng);
    const SphericalGrid grid = make_grid(alpha, 0.7, 1.5);
    const QuantizedScan q = quantize_scan(pts, Eigen::Isometry3d::Identity(), grid);
    const auto bytes = encode_cells(q.cells, grid);
    int rejected = 0;
    for (int trial = 0; trial < 200; ++trial) {
        auto bad = bytes;
        if (trial % 2 == 0)
            bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
        else
            bad.resize(rng() % bad.size());
        try {
            for (const Cell& c : decode_cells(bad, grid, q.cells.size())) {
                ASSERT_GE(c.row, 0);
                ASSERT_LT(c.row, grid.rows());
                ASSERT_GE(c.col, 0);
                ASSERT_LT(c.col, grid.columns());
            }
        } catch (const std::runtime_error&) {
            ++rejected;
        }
    }
    EXPECT_GT(rejected, 150);  // almost every damage changes the cell count
}

}  // namespace
}  // namespace recur3d::codec
