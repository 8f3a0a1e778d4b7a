// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/radius_grid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages/cell_key.hpp"
#include "stages/radix_sort.hpp"

namespace recur3d {

RadiusGrid::RadiusGrid(const PointCloud& cloud, double cell_m) : cell_m_(cell_m) {
    if (!(cell_m > 0.0) || !std::isfinite(cell_m))
        throw std::invalid_argument("RadiusGrid: the cell must be finite and > 0");
    // Non-finite points are within no radius of anything (nor are they in a kd-tree's answer).
    std::vector<std::uint32_t> finite;
    finite.reserve(cloud.size());
    Eigen::AlignedBox3d box;
    for (std::uint32_t i = 0; i < cloud.size(); ++i)
        if (cloud[i].allFinite()) {
            finite.push_back(i);
            box.extend(cloud[i].cast<double>());
        }
    if (finite.empty()) return;
    origin_ = box.min();
    // A cloud wider than the keys' 2^20 cells (a stray point kilometres out) gets coarser cells:
    // the answers stay exact, only slower.
    while (box.sizes().maxCoeff() / cell_m_ >= static_cast<double>(kCellCoordMax)) cell_m_ *= 2.0;
    for (int a = 0; a < 3; ++a) last_[a] = cell_coordinate(box.sizes()[a], cell_m_);
    cells_ = CellMap(finite.size() / 4 + 16);
    std::vector<std::uint64_t> keys(finite.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, finite.size(), 8192),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k) {
                              const Point3f& p = cloud[finite[k]];
                              const Eigen::Vector3d d = p.cast<double>() - origin_;
                              keys[k] = pack_point_cell_key(
                                  p, cell_m_, cell_coordinate(d.x(), cell_m_),
                                  cell_coordinate(d.y(), cell_m_), cell_coordinate(d.z(), cell_m_));
                          }
                      });
    const std::vector<std::uint32_t> order = order_by_key(keys);
    entries_.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        const std::uint64_t key = keys[order[k]];
        entries_[k] = {cloud[finite[order[k]]], finite[order[k]]};
        if (k == 0 || key != keys[order[k - 1]])
            cells_[key] = (static_cast<std::uint64_t>(k) << 32) | (k + 1);
        else
            cells_[key] += 1;  // one more entry in the cell
    }
}

void RadiusGrid::radius_search(const Point3f& q, float radius_m, std::vector<Neighbor>& out) const {
    radius_search_unsorted(q, radius_m, out);
    std::sort(out.begin(), out.end(), nearer);
}

void RadiusGrid::radius_search_unsorted(const Point3f& q,
                                        float radius_m,
                                        std::vector<Neighbor>& out) const {
    out.clear();
    if (entries_.empty()) return;
    const float r2 = radius_m * radius_m;
    // The cells a point with float distance below r can lie in (a little wider: the float
    // distance can round below r for a point just beyond it).
    const double reach = static_cast<double>(radius_m) * (1.0 + 1e-5) + 1e-6;
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = cell_coordinate(static_cast<double>(q[a]) - origin_[a] - reach, cell_m_);
        hi[a] = cell_coordinate(static_cast<double>(q[a]) - origin_[a] + reach, cell_m_);
        lo[a] = std::max<std::int64_t>(lo[a], 0);  // the grid's box: no cell outside it
        hi[a] = std::min(hi[a], last_[a]);
    }
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
            for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
                const std::uint64_t* span = cells_.find(pack_cell_key(x, y, z));
                if (span == nullptr) continue;
                const auto end = static_cast<std::uint32_t>(*span);
                for (auto k = static_cast<std::uint32_t>(*span >> 32); k != end; ++k) {
                    const Entry& e = entries_[k];
                    // nanoflann's L2_Simple_Adaptor: ((0 + dx²) + dy²) + dz² in float
                    const float dx = q.x() - e.point.x();
                    const float dy = q.y() - e.point.y();
                    const float dz = q.z() - e.point.z();
                    float d2 = dx * dx;
                    d2 += dy * dy;
                    d2 += dz * dz;
                    if (d2 < r2) out.push_back({e.index, d2});
                }
            }
}

}  // namespace recur3d
