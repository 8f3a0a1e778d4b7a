// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

// The only include of nanoflann. Debian 12 ships nanoflann 1.4.3, whose API (SearchParams,
// radius hits as std::pair<index, squared distance>) differs from 1.5+; this file is the one
// place that knows.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <utility>
#include <vector>

#include "stages/types.hpp"

namespace recur3d {

/// A neighbour: the index of a point in the indexed cloud and its squared distance (m²).
struct Neighbor {
    std::uint32_t index = 0;
    float squared_dist = 0.0F;
};

/// The order of every neighbour list: by squared distance, ties by index. A function object,
/// not a function: std::sort given a function's pointer calls it for every comparison (5 % of
/// compress --alphabet's CPU on 3DTK scan000), given this type it inlines it.
struct Nearer {
    bool operator()(const Neighbor& a, const Neighbor& b) const {
        return a.squared_dist < b.squared_dist ||
               (a.squared_dist == b.squared_dist && a.index < b.index);
    }
};
inline constexpr Nearer nearer{};

/// Radius queries over a point cloud: KdTree, or RadiusGrid (stages/radius_grid.hpp) where all
/// radii are known to be small.
class RadiusIndex {
public:
    virtual ~RadiusIndex() = default;
    /// All points with squared distance < radius_m² (float, ((0 + dx²) + dy²) + dz²), sorted by
    /// (distance, index), into `out` (cleared first).
    virtual void radius_search(const Point3f& query,
                               float radius_m,
                               std::vector<Neighbor>& out) const = 0;
    /// The same points in any order (an index's own, fixed for a given query): for a caller
    /// whose use of them does not depend on the order, or that sorts only some lists. By
    /// default the sorted ones.
    virtual void radius_search_unsorted(const Point3f& query,
                                        float radius_m,
                                        std::vector<Neighbor>& out) const {
        radius_search(query, radius_m, out);
    }
};

/// A 3D kd-tree over a point cloud that the caller keeps alive and unchanged.
/// Queries are const and may run concurrently. Results are sorted by (distance, index), so
/// they do not depend on the order nanoflann visits the leaves.
class KdTree final : public RadiusIndex {
public:
    explicit KdTree(const PointCloud& cloud, std::size_t leaf_size = 16)
        : adaptor_(std::make_unique<Adaptor>(Adaptor{&cloud})),
          index_(std::make_unique<Index>(
              3, *adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size))) {
        if (!cloud.empty()) index_->buildIndex();
    }

    std::size_t size() const { return adaptor_->cloud->size(); }

    /// All points with squared distance < radius_m², sorted by (distance, index).
    std::vector<Neighbor> radius_search(const Point3f& query, float radius_m) const {
        std::vector<Neighbor> out;
        radius_search(query, radius_m, out);
        return out;
    }

    /// As above into a reused buffer (cleared first).
    void radius_search(const Point3f& query,
                       float radius_m,
                       std::vector<Neighbor>& out) const override {
        out.clear();
        if (size() == 0) return;
        auto& hits = hit_buffer();
        nanoflann::SearchParams params(32, 0.0F, false);
        index_->radiusSearch(query.data(), radius_m * radius_m, hits, params);
        out.reserve(hits.size());
        for (const auto& [i, d2] : hits) out.push_back({i, d2});
        std::sort(out.begin(), out.end(), nearer);
    }

    /// Number of points with squared distance < radius_m² (no sorting, no index list kept).
    std::size_t radius_count(const Point3f& query, float radius_m) const {
        if (size() == 0) return 0;
        nanoflann::SearchParams params(32, 0.0F, false);
        return index_->radiusSearch(query.data(), radius_m * radius_m, hit_buffer(), params);
    }

    /// The k nearest points, sorted by (distance, index); fewer if the cloud is smaller.
    std::vector<Neighbor> knn(const Point3f& query, std::size_t k) const {
        std::vector<Neighbor> out;
        if (size() == 0 || k == 0) return out;
        k = std::min(k, size());
        std::vector<std::uint32_t> idx(k);
        std::vector<float> d2(k);
        nanoflann::KNNResultSet<float, std::uint32_t> result(k);
        result.init(idx.data(), d2.data());
        index_->findNeighbors(result, query.data(), nanoflann::SearchParams());
        const std::size_t found = result.size();
        out.reserve(found);
        for (std::size_t i = 0; i < found; ++i) out.push_back({idx[i], d2[i]});
        std::sort(out.begin(), out.end(), nearer);
        return out;
    }

    /// The nearest point; false if the cloud is empty.
    bool nearest(const Point3f& query, Neighbor& out) const {
        auto hits = knn(query, 1);
        if (hits.empty()) return false;
        out = hits.front();
        return true;
    }

private:
    // nanoflann's result list, kept per thread: a radius query then allocates nothing once the
    // buffer has grown to its neighbourhoods (queries run by the million in feature extraction).
    static std::vector<std::pair<std::uint32_t, float>>& hit_buffer() {
        thread_local std::vector<std::pair<std::uint32_t, float>> hits;
        return hits;
    }

    struct Adaptor {
        const PointCloud* cloud;
        std::size_t kdtree_get_point_count() const { return cloud->size(); }
        float kdtree_get_pt(std::size_t i, std::size_t dim) const {
            return (*cloud)[i][static_cast<Eigen::Index>(dim)];
        }
        template <class BBox>
        bool kdtree_get_bbox(BBox&) const {
            return false;
        }
    };
    using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>,
                                                      Adaptor,
                                                      3,
                                                      std::uint32_t>;
    std::unique_ptr<Adaptor> adaptor_;  // heap-held so that the index's reference survives a move
    std::unique_ptr<Index> index_;
};

}  // namespace recur3d
