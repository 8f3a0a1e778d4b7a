// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "stages/types.hpp"

namespace recur3d {

/// How a scan's range image is laid out.
struct RangeImageConfig {
    /// Largest pixel count; a finer α is coarsened (both axes alike) to stay below it; >= 1024.
    std::size_t max_pixels = 16'000'000;

    template <class V>
    void visit(V& v) {
        v("max_pixels", max_pixels);
    }
    void validate() const {
        if (max_pixels < 1024) throw std::invalid_argument("max_pixels must be >= 1024");
    }
};

/// A spherical image around the scan's sensor pose: columns step along azimuth by α_h (a full
/// 360° ring that wraps), rows along elevation by α_v (only the rows the scan covers). Each pixel
/// keeps the nearest range that falls into it and that point's index.
class RangeImage {
public:
    /// Marks a pixel without a point.
    static constexpr std::uint32_t kNoPoint = std::numeric_limits<std::uint32_t>::max();

    /// Builds the image of a scan; α_h and α_v must be > 0 (std::invalid_argument otherwise).
    /// Ties between equal ranges go to the lower point index, so the image is deterministic.
    RangeImage(const Scan& scan, const RangeImageConfig& config = RangeImageConfig{});

    int width() const { return width_; }             ///< columns (azimuth), the full ring
    int height() const { return height_; }           ///< rows (elevation)
    double alpha_h_rad() const { return alpha_h_; }  ///< pixel width along azimuth, radians
    double alpha_v_rad() const { return alpha_v_; }  ///< pixel height along elevation, radians

    /// Range in metres of pixel (row, col); +inf when empty. col is taken modulo the width.
    float range(int row, int col) const { return range_[offset(row, col)]; }
    /// Point index of pixel (row, col); kNoPoint when empty.
    std::uint32_t point(int row, int col) const { return index_[offset(row, col)]; }
    /// True if row is inside the image (columns always are: they wrap).
    bool valid_row(int row) const { return row >= 0 && row < height_; }

    /// The pixel a world-frame point falls into; false if it lies outside the rows or at range 0.
    bool pixel_of(const Point3f& world_point, int& row, int& col) const;
    /// The pixel of point i of the scan the image was built from (as placed when building).
    int row_of_point(std::uint32_t i) const { return point_row_[i]; }
    int col_of_point(std::uint32_t i) const { return point_col_[i]; }
    /// Range of point i of the scan, metres.
    float point_range(std::uint32_t i) const { return point_range_[i]; }

    /// Point indices of the non-empty pixels within ±half_rows × ±half_cols of (row, col),
    /// row-major; out-of-image rows are skipped, columns wrap.
    std::vector<std::uint32_t> window(int row, int col, int half_rows, int half_cols) const;

    /// Pixels that hold a point.
    std::size_t occupied() const { return occupied_; }

private:
    std::size_t offset(int row, int col) const {
        int c = col % width_;
        if (c < 0) c += width_;
        return static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
               static_cast<std::size_t>(c);
    }

    Eigen::Isometry3d T_sensor_world_;
    double alpha_h_ = 0.0;
    double alpha_v_ = 0.0;
    double elevation_min_ = 0.0;  // elevation of the lower edge of row 0
    int width_ = 1;
    int height_ = 1;
    std::size_t occupied_ = 0;
    std::vector<float> range_;
    std::vector<std::uint32_t> index_;
    std::vector<int> point_row_;
    std::vector<int> point_col_;
    std::vector<float> point_range_;
};

}  // namespace recur3d
