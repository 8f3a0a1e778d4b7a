// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The direct coder of data points (the "residual" of the compact file): every point is put into
// a cell of its scan's spherical grid, azimuth × elevation × log range, seen from the sensor.
// The cell sizes are proportional to the range, like σ_i = λ·r·tan(α/2) (Eq. 13), so the
// quantisation error follows the accuracy the metric asks for: fine near the sensor, coarse far
// away. The occupied cells are coded as a range image: per row of elevation, an occupancy bit
// per column (context: the neighbours already coded), and per occupied pixel the number of
// returns and their range bins, predicted from the left and upper neighbours (the median
// predictor of LOCO-I) with the residual's model chosen by the local gradient.
#pragma once

#include <Eigen/Geometry>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "stages/types.hpp"

namespace recur3d::codec {

/// The quantisation grid of one scan, in its sensor frame.
struct SphericalGrid {
    double azimuth_step_rad = 0.0;    ///< column width Δθ; > 0
    double elevation_step_rad = 0.0;  ///< row height Δφ; > 0
    double log_range_step = 0.0;      ///< range bins r_k = exp(k·Δρ); > 0
    /// Columns of a full turn, ceil(2π/Δθ).
    std::int32_t columns() const;
    /// Rows from −π/2 to π/2, ceil(π/Δφ).
    std::int32_t rows() const;
};

/// A grid whose steps are `angle_factor`·α and `range_factor`·tan(α/2), α the scan's angular
/// resolution that σ uses.
SphericalGrid make_grid(double alpha_rad, double angle_factor, double range_factor);

/// One occupied cell: row (elevation), column (azimuth), range bin.
struct Cell {
    std::int32_t row = 0;
    std::int32_t col = 0;
    std::int32_t k = 0;
    friend bool operator==(const Cell&, const Cell&) = default;
    friend auto operator<=>(const Cell&, const Cell&) = default;  ///< (row, col, k) order
};

/// Points quantised to cells.
struct QuantizedScan {
    std::vector<Cell> cells;                   ///< unique, ascending
    std::vector<std::uint32_t> cell_of_point;  ///< cell index of each input point
};

/// The cells of world-frame points seen from T_world_sensor (points at the sensor origin go to
/// range bin of 1 mm). Parallel, deterministic.
QuantizedScan quantize_scan(const PointCloud& world_points,
                            const Eigen::Isometry3d& T_world_sensor,
                            const SphericalGrid& grid);

/// The centre of a cell in the sensor frame, in double precision (det_math: the same bits on every
/// machine).
Eigen::Vector3d cell_center(const Cell& cell, const SphericalGrid& grid);

/// The cell of a sensor-frame point.
Cell cell_of(const Eigen::Vector3d& p_sensor, const SphericalGrid& grid);

/// T·p written out in a fixed order of operations (unlike a SIMD product): the same bits on
/// every machine.
inline Eigen::Vector3d transform_fixed(const Eigen::Isometry3d& T, const Eigen::Vector3d& p) {
    const auto& M = T.matrix();
    return {((M(0, 0) * p.x() + M(0, 1) * p.y()) + M(0, 2) * p.z()) + M(0, 3),
            ((M(1, 0) * p.x() + M(1, 1) * p.y()) + M(1, 2) * p.z()) + M(1, 3),
            ((M(2, 0) * p.x() + M(2, 1) * p.y()) + M(2, 2) * p.z()) + M(2, 3)};
}

/// Decoded world-frame position of every cell: the centre of its angular pixel at range
/// exp(k·Δρ), through det_math (the same bits on every machine).
PointCloud cell_positions(std::span<const Cell> cells,
                          const Eigen::Isometry3d& T_world_sensor,
                          const SphericalGrid& grid);

/// Codes sorted unique cells (all in rows [first_row, last_row]) as one independent stream.
std::vector<std::uint8_t> encode_cells(std::span<const Cell> cells, const SphericalGrid& grid);

/// The ideal cost in bits of encode_cells (same models, no bytes), for pricing choices.
double cells_cost_bits(std::span<const Cell> cells, const SphericalGrid& grid);

/// As cells_cost_bits, but the count stops once it exceeds `stop_above` (read at every row, so
/// another thread may lower it): the result is the full cost if that is at most the bound at
/// the end, else a partial cost above the bound it passed. The cost only grows row by row, so a
/// choice of the least cost is the same as with full counts.
double cells_cost_bits(std::span<const Cell> cells,
                       const SphericalGrid& grid,
                       const std::atomic<double>& stop_above);

/// cells_cost_bits pricing every pixel one by one, as the encoder codes them: the reference the
/// counter's shortcut over empty runs is tested against.
double cells_cost_bits_every_pixel(std::span<const Cell> cells, const SphericalGrid& grid);

/// Decodes `count` cells from encode_cells' stream. Throws std::runtime_error if the stream is
/// inconsistent (a cell outside the grid, more cells than the grid has, a stream cut short).
std::vector<Cell> decode_cells(std::span<const std::uint8_t> bytes,
                               const SphericalGrid& grid,
                               std::size_t count);

}  // namespace recur3d::codec
