// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/radius_grid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>

#include "stages/cell_key.hpp"
#include "stages/radix_sort.hpp"

namespace recur3d {

RadiusGrid::RadiusGrid(const PointCloud& cloud, double cell_m)
    : cell_m_(cell_m), cells_(cloud.size() / 4 + 16) {
    if (!(cell_m > 0.0)) throw std::invalid_argument("RadiusGrid: the cell must be > 0");
    if (!cloud.empty()) {
        Eigen::AlignedBox3f box;
        for (const Point3f& p : cloud) box.extend(p);
        origin_ = box.min().cast<double>();
    }
    std::vector<std::uint64_t> keys(cloud.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 8192),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const Eigen::Vector3d d = cloud[i].cast<double>() - origin_;
                              keys[i] = pack_point_cell_key(
                                  cloud[i], cell_m, cell_coordinate(d.x(), cell_m),
                                  cell_coordinate(d.y(), cell_m), cell_coordinate(d.z(), cell_m));
                          }
                      });
    const std::vector<std::uint32_t> order = order_by_key(keys);
    entries_.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        entries_[k] = {cloud[order[k]], order[k]};
        if (k == 0 || keys[order[k]] != keys[order[k - 1]])
            cells_[keys[order[k]]] = (static_cast<std::uint64_t>(k) << 32) | (k + 1);
        else
            cells_[keys[order[k]]] += 1;  // one more entry in the cell
    }
}

void RadiusGrid::radius_search(const Point3f& q, float radius_m, std::vector<Neighbor>& out) const {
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
        clamp_cell_range(lo[a], hi[a]);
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
    std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
        return a.squared_dist < b.squared_dist ||
               (a.squared_dist == b.squared_dist && a.index < b.index);
    });
}

}  // namespace recur3d
