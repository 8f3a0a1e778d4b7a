// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Radius queries over one scan's points through a hashed voxel grid: the same answers as the
// kd-tree's (KdTree::radius_search: every point with squared distance < r², the distance in
// float as nanoflann computes it, sorted by (distance, index)), for the feature sites, where
// all queries have radii up to the grid's cell. Building it is a radix sort of the points' cell
// keys, where nanoflann 1.4.3 builds its tree on one core in O(n log n).
#pragma once

#include <cstdint>
#include <vector>

#include "stages/cell_map.hpp"
#include "stages/knn.hpp"
#include "stages/types.hpp"

namespace recur3d {

class RadiusGrid final : public RadiusIndex {
public:
    /// `cloud`'s finite points in cells of `cell_m` > 0 counted from the cloud's least corner
    /// (so that world coordinates far from the origin fit the keys; a cloud wider than 2^20
    /// cells gets coarser ones).
    RadiusGrid(const PointCloud& cloud, double cell_m);

    std::size_t size() const { return entries_.size(); }

    /// All points with squared distance < radius_m², sorted by (distance, index), into `out`
    /// (cleared first). Any radius works, but it is meant for radii up to the cell (3 × 3 × 3
    /// cells a query): a radius of k cells visits (2k + 1)³ of the grid's box.
    void radius_search(const Point3f& query,
                       float radius_m,
                       std::vector<Neighbor>& out) const override;
    /// The same points in the grid's order (cells, then point index), unsorted.
    void radius_search_unsorted(const Point3f& query,
                                float radius_m,
                                std::vector<Neighbor>& out) const override;

private:
    struct Entry {
        Point3f point;
        std::uint32_t index;
    };
    double cell_m_ = 1.0;
    // The cloud's least corner (cells count from it) and the highest cell coordinate per axis.
    Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
    std::int64_t last_[3] = {-1, -1, -1};
    std::vector<Entry> entries_;  // in cell-key order, by point index within a cell
    CellMap cells_;               // key → (first entry << 32) | end entry
};

}  // namespace recur3d
