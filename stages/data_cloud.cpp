// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/data_cloud.hpp"

namespace recur3d {

DataCloud::DataCloud(const Dataset& data) : points_(std::make_unique<PointCloud>()) {
    const std::size_t n = data.total_points();
    points_->reserve(n);
    scan_.reserve(n);
    scan_begin_.reserve(data.scans.size() + 1);
    for (std::size_t s = 0; s < data.scans.size(); ++s) {
        scan_begin_.push_back(points_->size());
        for (const auto& p : data.scans[s].points) {
            points_->push_back(p);
            scan_.push_back(static_cast<std::uint32_t>(s));
        }
    }
    scan_begin_.push_back(points_->size());
    tree_ = std::make_unique<KdTree>(*points_);
}

}  // namespace recur3d
