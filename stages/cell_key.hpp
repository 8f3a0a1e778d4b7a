// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "stages/types.hpp"

namespace recur3d {

/// The one packer of uniform-grid cells into 64-bit keys, for the ε-voxels of R̂
/// (reconstruction, voxel_reconstruction), the σ-band cells (sigma_bands) and the feature cover
/// grid (feature_points). A cell (x, y, z) = floor(p / edge) per axis is stored in offset binary,
/// 21 bits per axis: x in bits 42–62, y in 21–41, z in 0–20. So key order is the lexicographic
/// (x, y, z) order of the cells and bit 63 is always clear (~0 is free as an empty hash slot).
///
/// Overflow rule: a cell that holds something (a data point, a voxel of R̂) must fit in
/// [kCellCoordMin, kCellCoordMax] on every axis; pack_cell_key and cell_key throw std::out_of_range
/// naming the axis, the coordinate and the extent that fits. Queries never need to throw: a cell
/// outside the range cannot hold anything, so a query clamps its cell range with clamp_cell_range
/// and skips nothing it could find.
inline constexpr int kCellAxisBits = 21;                                 ///< bits per axis
inline constexpr std::int64_t kCellCoordMin = -(std::int64_t{1} << 20);  ///< lowest cell coordinate
inline constexpr std::int64_t kCellCoordMax =
    (std::int64_t{1} << 20) - 1;  ///< highest cell coordinate

/// Whether a cell coordinate fits a key.
constexpr bool cell_fits(std::int64_t c) { return c >= kCellCoordMin && c <= kCellCoordMax; }

/// floor(v) as a cell coordinate, clamped to [kCellCoordMin − 1, kCellCoordMax + 1] (NaN gives
/// kCellCoordMin − 1): a coordinate that does not fit stays one that does not fit, and the
/// conversion to an integer is always defined.
inline std::int64_t floor_to_cell(double v) {
    v = std::floor(v);
    if (!(v >= static_cast<double>(kCellCoordMin))) return kCellCoordMin - 1;  // also NaN
    if (v > static_cast<double>(kCellCoordMax)) return kCellCoordMax + 1;
    return static_cast<std::int64_t>(v);
}

/// The cell coordinate of x_m (metres) in cells of edge cell_m > 0: floor_to_cell(x_m / cell_m).
inline std::int64_t cell_coordinate(double x_m, double cell_m) {
    return floor_to_cell(x_m / cell_m);
}

/// Clamps a query's cell range [lo, hi] on one axis to the packable range; lo > hi afterwards
/// means nothing on that axis can be found (the cells outside hold nothing: see the rule above).
inline void clamp_cell_range(std::int64_t& lo, std::int64_t& hi) {
    lo = std::max(lo, kCellCoordMin);
    hi = std::min(hi, kCellCoordMax);
}

namespace detail {
/// Throws std::out_of_range for the first of x, y, z that does not fit; names p's coordinate on
/// that axis and the grid's extent in metres too when p is given.
[[noreturn]] void throw_cell_out_of_range(
    std::int64_t x, std::int64_t y, std::int64_t z, const Point3f* p, double cell_m);
}  // namespace detail

/// The key of cell (x, y, z); throws std::out_of_range naming the axis, the coordinate and
/// [kCellCoordMin, kCellCoordMax] if one does not fit.
inline std::uint64_t pack_cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
    if (!(cell_fits(x) && cell_fits(y) && cell_fits(z)))
        detail::throw_cell_out_of_range(x, y, z, nullptr, 0.0);
    const auto bits = [](std::int64_t v) { return static_cast<std::uint64_t>(v - kCellCoordMin); };
    return (bits(x) << (2 * kCellAxisBits)) | (bits(y) << kCellAxisBits) | bits(z);
}

/// pack_cell_key of the cell (x, y, z) that the caller computed for point p in cells of edge
/// cell_m; the error also names p's coordinate and the extent ±2^20·cell_m in metres.
inline std::uint64_t pack_point_cell_key(
    const Point3f& p, double cell_m, std::int64_t x, std::int64_t y, std::int64_t z) {
    if (!(cell_fits(x) && cell_fits(y) && cell_fits(z)))
        detail::throw_cell_out_of_range(x, y, z, &p, cell_m);
    return pack_cell_key(x, y, z);
}

/// The key of the cell of edge cell_m (metres, > 0) holding p, floor(p/cell_m) per axis; throws
/// std::out_of_range naming the axis, the coordinate in metres and the extent that fits.
inline std::uint64_t cell_key(const Point3f& p, double cell_m) {
    return pack_point_cell_key(p, cell_m, cell_coordinate(p.x(), cell_m),
                               cell_coordinate(p.y(), cell_m), cell_coordinate(p.z(), cell_m));
}

/// A cell's coordinates.
struct CellIndex {
    std::int64_t x = 0;  ///< in [kCellCoordMin, kCellCoordMax]
    std::int64_t y = 0;  ///< in [kCellCoordMin, kCellCoordMax]
    std::int64_t z = 0;  ///< in [kCellCoordMin, kCellCoordMax]
};

/// The inverse of pack_cell_key.
inline CellIndex unpack_cell_key(std::uint64_t key) {
    const std::uint64_t axis = (std::uint64_t{1} << kCellAxisBits) - 1;
    const auto coordinate = [](std::uint64_t bits) {
        return static_cast<std::int64_t>(bits) + kCellCoordMin;
    };
    return {coordinate((key >> (2 * kCellAxisBits)) & axis),
            coordinate((key >> kCellAxisBits) & axis), coordinate(key & axis)};
}

}  // namespace recur3d
