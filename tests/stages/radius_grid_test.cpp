// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// RadiusGrid against brute force (random clouds with duplicates, far from the world origin, radii
// below, at and above the cell, the empty cloud; sorted and unsorted queries) and against KdTree,
// result for result, on the real scans the feature sites use it on.
#include "stages/radius_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>
#include <vector>

#include "io/dataset_reader.hpp"

namespace recur3d {
namespace {

// Every point with float distance below r, as nanoflann's L2_Simple_Adaptor sums it, sorted.
std::vector<Neighbor> brute_force(const PointCloud& cloud, const Point3f& q, float r) {
    std::vector<Neighbor> out;
    for (std::uint32_t i = 0; i < cloud.size(); ++i) {
        float s = 0.0F;
        for (int d = 0; d < 3; ++d) {
            const float diff = q[d] - cloud[i][d];
            s += diff * diff;
        }
        if (s < r * r) out.push_back({i, s});
    }
    std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
        return a.squared_dist < b.squared_dist ||
               (a.squared_dist == b.squared_dist && a.index < b.index);
    });
    return out;
}

void expect_same(const std::vector<Neighbor>& a, const std::vector<Neighbor>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].index, b[k].index) << k;
        ASSERT_EQ(a[k].squared_dist, b[k].squared_dist) << k;
    }
}

TEST(RadiusGrid, EqualsBruteForceOnRandomCloudsFarFromTheOrigin) {
    std::mt19937 rng(5);
    for (const Eigen::Vector3f& offset :
         {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(512345.0F, -4321.5F, 88.0F)}) {
        std::uniform_real_distribution<float> u(-2.0F, 2.0F);
        PointCloud cloud;
        for (int i = 0; i < 3000; ++i) cloud.push_back(offset + Point3f(u(rng), u(rng), u(rng)));
        for (int i = 0; i < 200; ++i) cloud.push_back(cloud[static_cast<std::size_t>(i) * 7]);
        const RadiusGrid grid(cloud, 0.3);
        std::vector<Neighbor> hits;
        for (int t = 0; t < 300; ++t) {
            const Point3f q = t % 3 == 0 ? cloud[static_cast<std::size_t>(t)]
                                         : Point3f(offset + Point3f(u(rng), u(rng), u(rng)));
            for (const float r : {0.0F, 0.05F, 0.15F, 0.3F, 0.7F}) {
                grid.radius_search(q, r, hits);
                expect_same(hits, brute_force(cloud, q, r));
                // Unsorted: the same neighbours and distances once sorted.
                grid.radius_search_unsorted(q, r, hits);
                std::sort(hits.begin(), hits.end(), nearer);
                expect_same(hits, brute_force(cloud, q, r));
            }
        }
    }
    // A stray point kilometres out (coarser cells) and non-finite points (never an answer).
    PointCloud odd = {Point3f(0.0F, 0.0F, 0.0F), Point3f(0.05F, 0.0F, 0.0F),
                      Point3f(9.0e6F, 0.0F, 0.0F),
                      Point3f(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F),
                      Point3f(0.0F, std::numeric_limits<float>::infinity(), 0.0F)};
    const RadiusGrid odd_grid(odd, 0.1);
    EXPECT_EQ(odd_grid.size(), 3U);
    std::vector<Neighbor> near;
    for (const float r : {0.01F, 0.1F, 1.0e7F}) {
        odd_grid.radius_search(Point3f(0.01F, 0.0F, 0.0F), r, near);
        expect_same(near, brute_force(odd, Point3f(0.01F, 0.0F, 0.0F), r));
    }
    const PointCloud empty;
    std::vector<Neighbor> hits{{1, 1.0F}};
    RadiusGrid(empty, 0.1).radius_search(Point3f(0, 0, 0), 1.0F, hits);
    EXPECT_TRUE(hits.empty());
    EXPECT_THROW(RadiusGrid(empty, 0.0), std::invalid_argument);
}

// The feature sites' radii (δ/2, δ and 1.5·δ at δ = 0.1 m) around every ninth point of the real
// scans: the same neighbours, distances and order as the kd-tree's.
TEST(RadiusGrid, EqualsTheKdTreeOnRealScans) {
    const std::filesystem::path real =
        std::filesystem::path(RECUR3D_SOURCE_DIR) / ".." / "shared" / "data" / "real";
    const char* scans[] = {"pcl_room_scans/room_scan1.pcd", "3dtk_example_scans/scan000.3d",
                           "kitti_hdl64_patchwork/000000.bin"};
    std::size_t compared = 0;
    for (const char* s : scans) {
        if (!std::filesystem::exists(real / s)) continue;
        const Dataset data = io::read_dataset((real / s).string(), io::InputConfig{});
        const PointCloud& cloud = data.scans.at(0).points;
        const KdTree tree(cloud);
        const RadiusGrid grid(cloud, 0.15);
        std::vector<Neighbor> a, b;
        for (std::size_t i = 0; i < cloud.size(); i += 9) {
            for (const float r : {0.05F, 0.1F, 0.15F}) {
                grid.radius_search(cloud[i], r, a);
                tree.radius_search(cloud[i], r, b);
                expect_same(a, b);
                ++compared;
            }
        }
    }
    if (compared == 0) GTEST_SKIP() << "real data not found at " << real;
}

}  // namespace
}  // namespace recur3d
