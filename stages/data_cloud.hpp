// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "stages/knn.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// All points of a data set in one world-frame cloud (scan 0 first, each scan in its own
/// order), with the scan of each point and a kd-tree over them. This global order is the
/// "data point index" of the learning stages. Movable; the tree stays valid across moves.
class DataCloud {
public:
    /// Flattens the scans of `data` (copied; `data` need not outlive this).
    explicit DataCloud(const Dataset& data);

    /// Number of points N.
    std::size_t size() const { return points_->size(); }
    /// The points, world frame, metres.
    const PointCloud& points() const { return *points_; }
    /// Index of the scan that measured point i.
    std::uint32_t scan_of(std::size_t i) const { return scan_[i]; }
    /// Index of the first point of scan s (s = number of scans gives N).
    std::size_t scan_begin(std::size_t s) const { return scan_begin_[s]; }
    /// A kd-tree over points().
    const KdTree& tree() const { return *tree_; }

private:
    std::unique_ptr<PointCloud> points_;  // heap-held: tree_ keeps a pointer to it
    std::vector<std::uint32_t> scan_;
    std::vector<std::size_t> scan_begin_;
    std::unique_ptr<KdTree> tree_;
};

}  // namespace recur3d
