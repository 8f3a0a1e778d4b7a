// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The range image against brute force: points are placed in known pixels (sensor-frame azimuth
// and elevation bands), and every pixel must keep the nearest of its points (ties: the lower
// index); on a simulated scan, every point must lie in the angular band of its pixel.
#include "stages/range_image.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "sim/simulator.hpp"

namespace recur3d {
namespace {

constexpr double kPi = std::numbers::pi;

struct Polar {
    double azimuth, elevation, range;
};

// Sensor-frame angles of a world point, computed independently of the image.
Polar polar_of(const Scan& scan, const Point3f& p) {
    const Eigen::Vector3d s = scan.T_world_sensor.inverse() * p.cast<double>();
    return {std::atan2(s.y(), s.x()), std::atan2(s.z(), std::hypot(s.x(), s.y())), s.norm()};
}

Eigen::Isometry3d tilted_pose() {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(1.5, -2.0, 0.8);
    return T;
}

// A scan whose points are drawn inside chosen pixels: azimuth band i_az covers
// [−π + i_az·α_h, −π + (i_az+1)·α_h), elevation band i_el covers [i_el·α_v, (i_el+1)·α_v).
// Each point stays 0.1 pixel away from its band's edges, so its pixel is unambiguous.
struct PlacedScan {
    Scan scan;
    std::vector<std::pair<int, int>> band;  // (i_el, i_az) of each point
};

PlacedScan placed_scan(double alpha_h, double alpha_v, std::uint32_t seed) {
    PlacedScan out;
    out.scan.name = "placed";
    out.scan.T_world_sensor = tilted_pose();
    out.scan.alpha_h_rad = alpha_h;
    out.scan.alpha_v_rad = alpha_v;
    const int width = static_cast<int>(std::ceil(2.0 * kPi / alpha_h));
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> el_band(-7, 9);
    std::uniform_int_distribution<int> az_band(0, width - 1);
    std::uniform_int_distribution<int> per_pixel(1, 4);
    std::uniform_real_distribution<double> inside(0.1, 0.9);
    std::uniform_real_distribution<double> range(0.5, 20.0);
    auto add = [&](int i_el, int i_az) {
        // The last azimuth band runs past +π; only its part up to π exists.
        const double az_hi = std::min(kPi, -kPi + (i_az + 1) * alpha_h);
        const double az_lo = -kPi + i_az * alpha_h;
        const double az = az_lo + inside(rng) * (az_hi - az_lo);
        const double el = (i_el + inside(rng)) * alpha_v;
        const double r = range(rng);
        const Eigen::Vector3d s(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az),
                                r * std::sin(el));
        out.scan.points.push_back((out.scan.T_world_sensor * s).cast<float>());
        out.band.emplace_back(i_el, i_az);
    };
    for (int pixel = 0; pixel < 400; ++pixel) {
        const int i_el = el_band(rng);
        const int i_az = az_band(rng);
        const int n = per_pixel(rng);
        for (int k = 0; k < n; ++k) add(i_el, i_az);
    }
    // Both ends of the ring and the lowest and highest band.
    add(-7, 0);
    add(9, width - 1);
    add(0, width - 1);
    // Exact duplicates of earlier points: equal ranges, the lower index must win.
    for (std::size_t i = 0; i < 60; i += 3) {
        out.scan.points.push_back(out.scan.points[i]);
        out.band.push_back(out.band[i]);
    }
    out.scan.raw_points = out.scan.points.size();
    return out;
}

float range_of(const Scan& scan, const Point3f& p) {
    return static_cast<float>((p.cast<double>() - sensor_origin(scan)).norm());
}

TEST(RangeImage, EveryPixelKeepsItsNearestPoint) {
    const double alpha_h = 0.0171;  // 2π/α_h = 367.4: the last column is partly past +π
    const double alpha_v = 0.013;
    const PlacedScan placed = placed_scan(alpha_h, alpha_v, 3);
    const Scan& scan = placed.scan;
    const RangeImage image(scan);
    ASSERT_EQ(image.width(), 368);
    ASSERT_EQ(image.height(), 9 - (-7) + 1);  // only the rows the scan covers
    EXPECT_EQ(image.alpha_h_rad(), alpha_h);
    EXPECT_EQ(image.alpha_v_rad(), alpha_v);

    // Brute force: the nearest point of every pixel, ties to the lower index.
    std::map<std::pair<int, int>, std::uint32_t> nearest;
    for (std::uint32_t i = 0; i < scan.points.size(); ++i) {
        const std::pair<int, int> pixel{placed.band[i].first + 7, placed.band[i].second};
        const auto it = nearest.find(pixel);
        if (it == nearest.end() ||
            range_of(scan, scan.points[i]) < range_of(scan, scan.points[it->second]))
            nearest[pixel] = i;
    }
    EXPECT_EQ(image.occupied(), nearest.size());
    std::size_t occupied = 0;
    for (int row = 0; row < image.height(); ++row) {
        for (int col = 0; col < image.width(); ++col) {
            const auto it = nearest.find({row, col});
            if (it == nearest.end()) {
                EXPECT_EQ(image.point(row, col), RangeImage::kNoPoint) << row << "," << col;
                EXPECT_EQ(image.range(row, col), std::numeric_limits<float>::infinity());
                continue;
            }
            ++occupied;
            ASSERT_EQ(image.point(row, col), it->second) << row << "," << col;
            EXPECT_FLOAT_EQ(image.range(row, col), range_of(scan, scan.points[it->second]));
            EXPECT_EQ(image.range(row, col), image.point_range(it->second));
        }
    }
    EXPECT_EQ(occupied, nearest.size());
    // Every point knows its pixel and range, including those that lost their pixel.
    for (std::uint32_t i = 0; i < scan.points.size(); ++i) {
        EXPECT_EQ(image.row_of_point(i), placed.band[i].first + 7) << i;
        EXPECT_EQ(image.col_of_point(i), placed.band[i].second) << i;
        EXPECT_FLOAT_EQ(image.point_range(i), range_of(scan, scan.points[i]));
        int row = -1, col = -1;
        ASSERT_TRUE(image.pixel_of(scan.points[i], row, col));
        EXPECT_EQ(row, image.row_of_point(i));
        EXPECT_EQ(col, image.col_of_point(i));
    }
    // The duplicates (appended last) never hold a pixel: their originals come first.
    for (std::uint32_t i = static_cast<std::uint32_t>(scan.points.size()) - 20;
         i < scan.points.size(); ++i)
        EXPECT_NE(image.point(image.row_of_point(i), image.col_of_point(i)), i);
}

TEST(RangeImage, ColumnsWrapAndRowsDoNot) {
    const PlacedScan placed = placed_scan(0.0171, 0.013, 4);
    const RangeImage image(placed.scan);
    for (int row = 0; row < image.height(); ++row)
        for (int col = 0; col < image.width(); ++col) {
            EXPECT_EQ(image.point(row, col + image.width()), image.point(row, col));
            EXPECT_EQ(image.point(row, col - image.width()), image.point(row, col));
        }
    EXPECT_TRUE(image.valid_row(0));
    EXPECT_TRUE(image.valid_row(image.height() - 1));
    EXPECT_FALSE(image.valid_row(-1));
    EXPECT_FALSE(image.valid_row(image.height()));
    // A point above the highest row, or at the sensor, has no pixel.
    int row = 0, col = 0;
    const Eigen::Vector3d up(std::cos(0.5), 0.0, std::sin(0.5));  // 0.5 rad above the horizon
    EXPECT_FALSE(image.pixel_of((placed.scan.T_world_sensor * (3.0 * up)).cast<float>(), row, col));
    EXPECT_FALSE(image.pixel_of(sensor_origin(placed.scan).cast<float>(), row, col));
}

TEST(RangeImage, WindowMatchesBruteForce) {
    const PlacedScan placed = placed_scan(0.0171, 0.013, 5);
    const RangeImage image(placed.scan);
    auto brute = [&](int row, int col, int half_rows, int half_cols) {
        std::vector<std::uint32_t> out;
        const int w = image.width();
        std::set<int> cols_seen;  // the ring has w columns: none may come twice
        for (int r = row - half_rows; r <= row + half_rows; ++r) {
            if (r < 0 || r >= image.height()) continue;
            for (int dc = -half_cols; dc <= half_cols; ++dc) {
                if (2 * std::abs(dc) > w - 1) continue;
                const int c = ((col + dc) % w + w) % w;
                const std::uint32_t i = image.point(r, c);
                if (i != RangeImage::kNoPoint) out.push_back(i);
            }
        }
        return out;
    };
    for (const auto& [row, col] : std::vector<std::pair<int, int>>{
             {0, 0}, {5, 367}, {16, 100}, {8, 2}, {3, 366}, {-2, 10}, {20, 10}}) {
        for (const int half : {0, 1, 3, 12}) {
            EXPECT_EQ(image.window(row, col, half, half), brute(row, col, half, half))
                << row << "," << col << " ±" << half;
        }
    }
    // A window wider than the ring: (width − 1)/2 columns each side, none visited twice.
    for (const int row : {2, 8, 11}) {
        const std::vector<std::uint32_t> all = image.window(row, 0, 0, 10000);
        EXPECT_EQ(all, brute(row, 0, 0, 10000));
        EXPECT_EQ(std::set<std::uint32_t>(all.begin(), all.end()).size(), all.size());
    }
}

// On a simulated scan: each point lies in the angular band of its pixel, the bands of all rows
// share one origin, and each pixel holds the nearest point that falls into it.
void expect_consistent(const Scan& scan, const RangeImage& image) {
    const double ah = image.alpha_h_rad();
    const double av = image.alpha_v_rad();
    double origin_lo = std::numeric_limits<double>::infinity();
    double origin_hi = -std::numeric_limits<double>::infinity();
    std::map<std::pair<int, int>, std::uint32_t> nearest;
    for (std::uint32_t i = 0; i < scan.points.size(); ++i) {
        const Polar p = polar_of(scan, scan.points[i]);
        const int row = image.row_of_point(i);
        const int col = image.col_of_point(i);
        ASSERT_TRUE(image.valid_row(row)) << i;
        ASSERT_TRUE(col >= 0 && col < image.width()) << i;
        const double az_offset = p.azimuth + kPi - col * ah;
        EXPECT_GE(az_offset, -1e-9) << i;
        EXPECT_LT(az_offset, ah + 1e-9) << i;
        origin_lo = std::min(origin_lo, p.elevation - row * av);
        origin_hi = std::max(origin_hi, p.elevation - row * av);
        const auto it = nearest.find({row, col});
        const float r = static_cast<float>(p.range);
        if (it == nearest.end() || r < image.point_range(it->second)) nearest[{row, col}] = i;
    }
    EXPECT_LT(origin_hi - origin_lo, av + 1e-9);  // every row is one α_v band of one grid
    EXPECT_EQ(image.occupied(), nearest.size());
    for (const auto& [pixel, i] : nearest) {
        EXPECT_EQ(image.point(pixel.first, pixel.second), i);
        EXPECT_EQ(image.range(pixel.first, pixel.second), image.point_range(i));
    }
}

TEST(RangeImage, SimulatedScanPointsLieInTheirPixels) {
    const Dataset d = simulate_preset("tiny_multi", 1, SimulatorConfig{});
    for (const Scan& scan : d.scans) {
        const RangeImage image(scan);
        EXPECT_EQ(image.width(), 720);
        // One simulated ray per α step, but the simulator's rays lie exactly on the image's
        // pixel edges (azimuth −fov/2 + kα vs edges at −π + jα, elevation likewise), so float
        // rounding of each point picks the side: about 30 % of the points share a pixel with a
        // neighbour and hold none (reported with issue 11; changing either grid would change
        // every reference output). The pixels still hold most points.
        EXPECT_GE(image.occupied(), scan.points.size() * 6 / 10);
        expect_consistent(scan, image);
    }
}

TEST(RangeImage, CoarsensBothAxesToStayWithinThePixelBudget) {
    const Dataset d = simulate_preset("tiny", 1, SimulatorConfig{});
    const Scan& scan = d.scans[0];
    RangeImageConfig config;
    config.max_pixels = 4096;
    const RangeImage image(scan, config);
    EXPECT_LE(static_cast<std::size_t>(image.width()) * static_cast<std::size_t>(image.height()),
              config.max_pixels);
    EXPECT_GT(image.alpha_h_rad(), scan.alpha_h_rad);
    EXPECT_NEAR(image.alpha_h_rad() / image.alpha_v_rad(), scan.alpha_h_rad / scan.alpha_v_rad,
                1e-12);
    // Several points per pixel now; the nearest must win.
    EXPECT_LT(image.occupied(), scan.points.size() / 2);
    expect_consistent(scan, image);
}

TEST(RangeImage, EmptyAndDegenerateScans) {
    Scan empty;
    empty.alpha_h_rad = empty.alpha_v_rad = 0.01;
    const RangeImage e(empty);
    EXPECT_EQ(e.height(), 1);
    EXPECT_EQ(e.width(), static_cast<int>(std::ceil(2.0 * kPi / 0.01)));
    EXPECT_EQ(e.occupied(), 0u);
    for (int c = 0; c < e.width(); ++c) EXPECT_EQ(e.point(0, c), RangeImage::kNoPoint);
    EXPECT_TRUE(e.window(0, 0, 2, 2).empty());

    // A point at the sensor has range 0: no pixel, and it does not shape the rows.
    Scan one = empty;
    one.points = {Point3f::Zero(), Point3f(2.0F, 0.0F, 0.0F)};
    const RangeImage o(one);
    EXPECT_EQ(o.height(), 1);
    EXPECT_EQ(o.occupied(), 1u);
    EXPECT_EQ(o.row_of_point(0), -1);
    EXPECT_EQ(o.col_of_point(0), -1);
    EXPECT_EQ(o.point_range(0), 0.0F);
    EXPECT_EQ(o.point(o.row_of_point(1), o.col_of_point(1)), 1u);
    EXPECT_FLOAT_EQ(o.point_range(1), 2.0F);

    Scan no_alpha;
    no_alpha.points = {Point3f(1.0F, 0.0F, 0.0F)};
    EXPECT_THROW(RangeImage{no_alpha}, std::invalid_argument);
    no_alpha.alpha_h_rad = 0.01;
    EXPECT_THROW(RangeImage{no_alpha}, std::invalid_argument);
}

}  // namespace
}  // namespace recur3d
