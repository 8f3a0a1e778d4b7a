// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/feature_points.hpp"

#include <cmath>
#include <unordered_map>

namespace recur3d {
namespace {

/// Chosen points bucketed in cubes of the cover radius, so a coverage test reads 27 cells.
class ChosenGrid {
public:
    ChosenGrid(const PointCloud& points, double cell_m)
        : points_(points), inverse_cell_(1.0 / cell_m) {}

    void add(std::uint32_t i) { cells_[key(cell_of(points_[i]))].push_back(i); }

    bool covered(const Point3f& p, double squared_radius) const {
        const Eigen::Vector3i c = cell_of(p);
        // The own cell first: it holds the covering point most of the time.
        if (covered_in(key(c), p, squared_radius)) return true;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    if (dx == 0 && dy == 0 && dz == 0) continue;
                    if (covered_in(key(c + Eigen::Vector3i(dx, dy, dz)), p, squared_radius))
                        return true;
                }
        return false;
    }

private:
    Eigen::Vector3i cell_of(const Point3f& p) const {
        return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inverse_cell_)),
                               static_cast<int>(std::floor(p.y() * inverse_cell_)),
                               static_cast<int>(std::floor(p.z() * inverse_cell_)));
    }
    static std::uint64_t key(const Eigen::Vector3i& c) {
        // 21 bits per axis: ±10^6 cells, i.e. ±50 km at ρ = 5 cm.
        auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFU; };
        return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
    }
    bool covered_in(std::uint64_t k, const Point3f& p, double squared_radius) const {
        const auto it = cells_.find(k);
        if (it == cells_.end()) return false;
        for (const std::uint32_t j : it->second)
            if ((points_[j] - p).cast<double>().squaredNorm() <= squared_radius) return true;
        return false;
    }

    const PointCloud& points_;
    double inverse_cell_;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

std::vector<std::uint32_t> poisson_disk_cover(const PointCloud& points,
                                              std::span<const std::uint32_t> already_chosen,
                                              double radius_m) {
    std::vector<std::uint32_t> chosen;
    if (points.empty()) return chosen;
    ChosenGrid grid(points, radius_m);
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
