// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/range_image.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace recur3d {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Angles {
    double azimuth = 0.0;    // [−π, π]
    double elevation = 0.0;  // [−π/2, π/2]
    double range = 0.0;
};

Angles angles_of(const Eigen::Vector3d& s) {
    Angles a;
    a.range = s.norm();
    a.azimuth = std::atan2(s.y(), s.x());
    a.elevation = std::atan2(s.z(), std::hypot(s.x(), s.y()));
    return a;
}

}  // namespace

RangeImage::RangeImage(const Scan& scan, const RangeImageConfig& config)
    : T_sensor_world_(scan.T_world_sensor.inverse()),
      alpha_h_(scan.alpha_h_rad),
      alpha_v_(scan.alpha_v_rad) {
    if (!(alpha_h_ > 0.0 && std::isfinite(alpha_h_)) ||
        !(alpha_v_ > 0.0 && std::isfinite(alpha_v_)))
        throw std::invalid_argument("range image of scan '" + scan.name +
                                    "' needs finite alpha_h_rad and alpha_v_rad > 0");
    const std::size_t n = scan.points.size();
    std::vector<Angles> angles(n);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                angles[i] = angles_of(T_sensor_world_ * scan.points[i].cast<double>());
        });
    double el_min = std::numbers::pi;
    double el_max = -std::numbers::pi;
    for (std::size_t i = 0; i < n; ++i) {
        if (angles[i].range > 0.0) {
            el_min = std::min(el_min, angles[i].elevation);
            el_max = std::max(el_max, angles[i].elevation);
        }
    }
    if (el_min > el_max) el_min = el_max = 0.0;  // no point with a range: one empty row

    // Coarsen both axes alike when the image would exceed the pixel budget. The sizes are
    // worked out in double: a tiny α (1e-9°) gives more columns than an int holds, and the
    // cast must come only after coarsening has brought them within the budget.
    double width = 0.0, height = 0.0;
    auto layout = [&] {
        width = std::max(1.0, std::ceil(kTwoPi / alpha_h_ - 1e-9));
        elevation_min_ = std::floor(el_min / alpha_v_) * alpha_v_;
        height = std::floor((el_max - elevation_min_) / alpha_v_) + 1.0;
    };
    layout();
    // Sides stay below 2^30 too, so that they fit an int whatever max_pixels allows.
    const double budget = std::min(static_cast<double>(config.max_pixels), 0x1p30);
    // Each pass shrinks the pixel count by at least 1.01²; a few passes reach any budget.
    while (width * height > budget) {
        const double f = std::sqrt(width * height / budget) * 1.01;
        alpha_h_ *= f;
        alpha_v_ *= f;
        layout();
    }
    width_ = static_cast<int>(width);
    height_ = static_cast<int>(height);

    const std::size_t pixels = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
    range_.assign(pixels, std::numeric_limits<float>::infinity());
    index_.assign(pixels, kNoPoint);
    point_row_.assign(n, -1);
    point_col_.assign(n, -1);
    point_range_.assign(n, 0.0F);
    for (std::size_t i = 0; i < n; ++i) {
        const Angles& a = angles[i];
        point_range_[i] = static_cast<float>(a.range);
        if (!(a.range > 0.0)) continue;
        const int row =
            std::clamp(static_cast<int>(std::floor((a.elevation - elevation_min_) / alpha_v_)), 0,
                       height_ - 1);
        int col = static_cast<int>(std::floor((a.azimuth + std::numbers::pi) / alpha_h_)) % width_;
        if (col < 0) col += width_;
        point_row_[i] = row;
        point_col_[i] = col;
        const std::size_t o = offset(row, col);
        const float r = point_range_[i];
        // Strictly nearer wins, so equal ranges keep the lower index seen first.
        if (r < range_[o]) {
            if (index_[o] == kNoPoint) ++occupied_;
            range_[o] = r;
            index_[o] = static_cast<std::uint32_t>(i);
        }
    }
}

bool RangeImage::pixel_of(const Point3f& world_point, int& row, int& col) const {
    const Angles a = angles_of(T_sensor_world_ * world_point.cast<double>());
    if (!(a.range > 0.0)) return false;
    row = static_cast<int>(std::floor((a.elevation - elevation_min_) / alpha_v_));
    if (!valid_row(row)) return false;
    col = static_cast<int>(std::floor((a.azimuth + std::numbers::pi) / alpha_h_)) % width_;
    if (col < 0) col += width_;
    return true;
}

std::vector<std::uint32_t> RangeImage::window(int row,
                                              int col,
                                              int half_rows,
                                              int half_cols) const {
    std::vector<std::uint32_t> out;
    // A window wider than the ring would visit columns twice.
    half_cols = std::min(half_cols, (width_ - 1) / 2);
    for (int r = std::max(0, row - half_rows); r <= std::min(height_ - 1, row + half_rows); ++r) {
        for (int c = col - half_cols; c <= col + half_cols; ++c) {
            const std::uint32_t i = point(r, c);
            if (i != kNoPoint) out.push_back(i);
        }
    }
    return out;
}

}  // namespace recur3d
