// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/feature_points.hpp"

#include <vector>

#include "stages/cell_key.hpp"
#include "stages/cell_map.hpp"

namespace recur3d {
namespace {

/// Chosen points bucketed in cubes of the cover radius, so a coverage test reads 27 cells: an
/// open-addressing map from the cell to its newest chosen point, each chosen point linked to
/// the one chosen before it in its cell (std::unordered_map of vectors was a fifth of a
/// known-alphabet compress; the misses, most of the 26 neighbours of a sparse scan's point, stop
/// at the map's presence filter).
class ChosenGrid {
public:
    ChosenGrid(const PointCloud& points, double cell_m, std::size_t expected)
        : points_(points), cell_m_(cell_m), inverse_cell_(1.0 / cell_m), cells_(expected) {
        members_.reserve(expected);
        previous_.reserve(expected);
    }

    void add(std::uint32_t i) {
        std::uint64_t& newest = cells_[key_of(points_[i])];  // member index + 1; 0 = none
        members_.push_back(i);
        previous_.push_back(newest);
        newest = members_.size();
    }

    bool covered(const Point3f& p, double squared_radius) const {
        // The own cell first: it holds the covering point most of the time. p is a data point,
        // so its cell must fit a key (cell_key.hpp); a neighbour that does not fit holds nothing.
        const std::uint64_t own = key_of(p);
        if (covered_in(own, p, squared_radius)) return true;
        const CellIndex c = unpack_cell_key(own);
        for (std::int64_t dx = -1; dx <= 1; ++dx)
            for (std::int64_t dy = -1; dy <= 1; ++dy)
                for (std::int64_t dz = -1; dz <= 1; ++dz) {
                    if (dx == 0 && dy == 0 && dz == 0) continue;
                    if (!cell_fits(c.x + dx) || !cell_fits(c.y + dy) || !cell_fits(c.z + dz))
                        continue;
                    if (covered_in(pack_cell_key(c.x + dx, c.y + dy, c.z + dz), p, squared_radius))
                        return true;
                }
        return false;
    }

private:
    // Cells by multiplying with the inverse edge (not cell_key's division): any consistent
    // rounding gives the same cover, since covered() tests the exact distances; this one is kept
    // so the buckets stay as they were.
    std::uint64_t key_of(const Point3f& p) const {
        return pack_point_cell_key(p, cell_m_, floor_to_cell(p.x() * inverse_cell_),
                                   floor_to_cell(p.y() * inverse_cell_),
                                   floor_to_cell(p.z() * inverse_cell_));
    }
    bool covered_in(std::uint64_t k, const Point3f& p, double squared_radius) const {
        const std::uint64_t* newest = cells_.find(k);
        if (newest == nullptr) return false;
        for (std::uint64_t m = *newest; m != 0; m = previous_[m - 1])
            if ((points_[members_[m - 1]] - p).cast<double>().squaredNorm() <= squared_radius)
                return true;
        return false;
    }

    const PointCloud& points_;
    double cell_m_;
    double inverse_cell_;
    CellMap cells_;
    std::vector<std::uint32_t> members_;   // chosen points, in the order added
    std::vector<std::uint64_t> previous_;  // per member: the member before it in its cell + 1
};

}  // namespace

std::vector<std::uint32_t> poisson_disk_cover(const PointCloud& points,
                                              std::span<const std::uint32_t> already_chosen,
                                              double radius_m) {
    std::vector<std::uint32_t> chosen;
    if (points.empty()) return chosen;
    ChosenGrid grid(points, radius_m, already_chosen.size() + points.size() / 8);
    for (const std::uint32_t i : already_chosen) grid.add(i);
    const double squared_radius = radius_m * radius_m;
    for (std::uint32_t i = 0; i < points.size(); ++i) {
        if (grid.covered(points[i], squared_radius)) continue;
        grid.add(i);
        chosen.push_back(i);
    }
    return chosen;
}

}  // namespace recur3d
