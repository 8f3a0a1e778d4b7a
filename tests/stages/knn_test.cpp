// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// KdTree against brute force over every point (nanoflann's L2_vs_bruteforce): random clouds,
// clouds with duplicates and equidistant points, the empty cloud, k > n, radius 0.
#include "stages/knn.hpp"

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

namespace recur3d {
namespace {

// The squared distance as nanoflann's L2_Simple_Adaptor sums it (float, x then y then z), so
// that brute force and tree agree bit for bit on every distance.
float squared_dist(const Point3f& a, const Point3f& b) {
    float s = 0.0F;
    for (int d = 0; d < 3; ++d) {
        const float diff = a[d] - b[d];
        s += diff * diff;
    }
    return s;
}

bool by_dist_then_index(const Neighbor& a, const Neighbor& b) {
    return a.squared_dist < b.squared_dist ||
           (a.squared_dist == b.squared_dist && a.index < b.index);
}

// Every point, sorted by (distance, index).
std::vector<Neighbor> all_sorted(const PointCloud& cloud, const Point3f& q) {
    std::vector<Neighbor> out;
    for (std::uint32_t i = 0; i < cloud.size(); ++i) out.push_back({i, squared_dist(q, cloud[i])});
    std::sort(out.begin(), out.end(), by_dist_then_index);
    return out;
}

std::vector<Neighbor> brute_radius(const PointCloud& cloud, const Point3f& q, float radius) {
    std::vector<Neighbor> out;
    for (const Neighbor& n : all_sorted(cloud, q))
        if (n.squared_dist < radius * radius) out.push_back(n);
    return out;
}

void expect_equal(const std::vector<Neighbor>& got, const std::vector<Neighbor>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].index, want[i].index) << "rank " << i;
        EXPECT_EQ(got[i].squared_dist, want[i].squared_dist) << "rank " << i;
    }
}

// kNN where ties at the k-th distance may be broken either way: the distances must be the k
// smallest, each index must carry its own distance, no index twice, and the list sorted.
void expect_valid_knn(const PointCloud& cloud,
                      const Point3f& q,
                      std::size_t k,
                      const std::vector<Neighbor>& got) {
    const std::vector<Neighbor> all = all_sorted(cloud, q);
    const std::size_t expected = std::min(k, cloud.size());
    ASSERT_EQ(got.size(), expected);
    std::set<std::uint32_t> seen;
    for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].squared_dist, all[i].squared_dist) << "rank " << i;
        ASSERT_LT(got[i].index, cloud.size());
        EXPECT_EQ(got[i].squared_dist, squared_dist(q, cloud[got[i].index])) << "rank " << i;
        EXPECT_TRUE(seen.insert(got[i].index).second) << "index " << got[i].index << " twice";
        if (i > 0) {
            EXPECT_TRUE(by_dist_then_index(got[i - 1], got[i])) << "rank " << i;
        }
    }
}

PointCloud random_cloud(std::size_t n, std::uint32_t seed, float extent = 1.0F) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-extent, extent);
    PointCloud cloud(n);
    for (auto& p : cloud) p = Point3f(u(rng), u(rng), u(rng));
    return cloud;
}

// Queries: some random (inside and outside the cloud's box), some on cloud points.
PointCloud queries_for(const PointCloud& cloud, std::uint32_t seed) {
    PointCloud q = random_cloud(60, seed, 1.3F);
    for (std::size_t i = 0; i < cloud.size(); i += std::max<std::size_t>(1, cloud.size() / 40))
        q.push_back(cloud[i]);
    return q;
}

TEST(KdTree, KnnMatchesBruteForceOnRandomClouds) {
    for (const std::size_t n : {1u, 2u, 17u, 300u, 3000u}) {
        const PointCloud cloud = random_cloud(n, static_cast<std::uint32_t>(n));
        const KdTree tree(cloud, 8);
        ASSERT_EQ(tree.size(), n);
        for (const Point3f& q : queries_for(cloud, 7)) {
            // Random float coordinates: distances are distinct, so the lists must match exactly.
            for (const std::size_t k : {1u, 5u, 16u, 64u}) {
                std::vector<Neighbor> want = all_sorted(cloud, q);
                want.resize(std::min(k, n));
                expect_equal(tree.knn(q, k), want);
            }
            Neighbor nearest;
            ASSERT_TRUE(tree.nearest(q, nearest));
            EXPECT_EQ(nearest.index, all_sorted(cloud, q).front().index);
        }
    }
}

TEST(KdTree, RadiusSearchAndCountMatchBruteForceOnRandomClouds) {
    for (const std::size_t n : {1u, 17u, 300u, 3000u}) {
        const PointCloud cloud = random_cloud(n, static_cast<std::uint32_t>(100 + n));
        const KdTree tree(cloud);
        for (const Point3f& q : queries_for(cloud, 11)) {
            for (const float radius : {0.05F, 0.2F, 0.5F, 4.0F}) {
                const std::vector<Neighbor> want = brute_radius(cloud, q, radius);
                expect_equal(tree.radius_search(q, radius), want);
                EXPECT_EQ(tree.radius_count(q, radius), want.size());
            }
        }
        // radius 4 covers the whole cube [−1, 1]³ from any query inside it.
        EXPECT_EQ(tree.radius_count(Point3f::Zero(), 4.0F), n);
    }
}

// A lattice with spacing 0.1 and every point stored three times: queries on lattice points and
// at cell centres have many neighbours at exactly the same distance.
PointCloud lattice_with_duplicates() {
    PointCloud cloud;
    for (int copy = 0; copy < 3; ++copy)
        for (int z = 0; z < 6; ++z)
            for (int y = 0; y < 6; ++y)
                for (int x = 0; x < 6; ++x)
                    cloud.emplace_back(0.1F * static_cast<float>(x), 0.1F * static_cast<float>(y),
                                       0.1F * static_cast<float>(z));
    return cloud;
}

TEST(KdTree, RadiusSearchOrdersTiesByIndex) {
    const PointCloud cloud = lattice_with_duplicates();
    const KdTree tree(cloud, 4);
    PointCloud queries = {cloud[0], cloud[7], cloud[43], cloud[100]};
    queries.emplace_back(0.25F, 0.25F, 0.25F);  // a cell centre: 8 corners × 3 copies tie
    for (const Point3f& q : queries) {
        for (const float radius : {0.05F, 0.11F, 0.15F, 0.3F}) {
            const std::vector<Neighbor> want = brute_radius(cloud, q, radius);
            expect_equal(tree.radius_search(q, radius), want);
        }
    }
    // A lattice point and its duplicates come first, at distance 0, lowest index first.
    const std::vector<Neighbor> hits = tree.radius_search(cloud[43], 0.05F);
    ASSERT_EQ(hits.size(), 3u);
    EXPECT_EQ(hits[0].index, 43u);
    EXPECT_EQ(hits[1].index, 43u + 216u);
    EXPECT_EQ(hits[2].index, 43u + 432u);
    for (const Neighbor& h : hits) EXPECT_EQ(h.squared_dist, 0.0F);
}

// Only the distances are unique when the k-th distance is tied: KdTree::knn keeps the tied
// points nanoflann visits first (its leaf test is `dist < worst`), not the lowest indices, so
// the set depends on the leaf size (e.g. here, leaf 16: knn(cloud[0], 2) gives {0, 432} where
// (distance, index) order would pick {0, 216}). The header's "do not depend on the order
// nanoflann visits the leaves" holds for radius_search only; this test checks what holds.
TEST(KdTree, KnnWithTiesReturnsTheKSmallestDistances) {
    const PointCloud cloud = lattice_with_duplicates();
    const KdTree tree(cloud, 4);
    PointCloud queries = {cloud[0], cloud[7], cloud[43], cloud[100]};
    queries.emplace_back(0.25F, 0.25F, 0.25F);
    for (const Point3f& q : queries) {
        for (const std::size_t k : {1u, 2u, 3u, 4u, 10u, 24u, 25u, 100u}) {
            const std::vector<Neighbor> got = tree.knn(q, k);
            expect_valid_knn(cloud, q, k, got);
            // Where the k-th distance is not tied with the (k+1)-th, the set is unique and the
            // list must equal brute force exactly.
            const std::vector<Neighbor> all = all_sorted(cloud, q);
            if (k < all.size() && all[k - 1].squared_dist < all[k].squared_dist) {
                std::vector<Neighbor> want(all.begin(), all.begin() + static_cast<long>(k));
                expect_equal(got, want);
            }
        }
    }
}

TEST(KdTree, EmptyCloud) {
    const PointCloud cloud;
    const KdTree tree(cloud);
    EXPECT_EQ(tree.size(), 0u);
    EXPECT_TRUE(tree.knn(Point3f::Zero(), 3).empty());
    EXPECT_TRUE(tree.radius_search(Point3f::Zero(), 10.0F).empty());
    EXPECT_EQ(tree.radius_count(Point3f::Zero(), 10.0F), 0u);
    Neighbor n{5, 1.0F};
    EXPECT_FALSE(tree.nearest(Point3f::Zero(), n));
    EXPECT_EQ(n.index, 5u);  // untouched
    // The buffer overload clears what the caller left in it.
    std::vector<Neighbor> buffer = {{1, 1.0F}};
    tree.radius_search(Point3f::Zero(), 1.0F, buffer);
    EXPECT_TRUE(buffer.empty());
}

TEST(KdTree, KLargerThanTheCloudAndKZero) {
    const PointCloud cloud = random_cloud(9, 5);
    const KdTree tree(cloud);
    const Point3f q(0.1F, -0.2F, 0.3F);
    expect_equal(tree.knn(q, 50), all_sorted(cloud, q));  // all 9, sorted
    EXPECT_TRUE(tree.knn(q, 0).empty());
}

TEST(KdTree, RadiusZeroFindsNothingEvenOnAPoint) {
    // "squared distance < radius²": a point at distance 0 is not < 0.
    const PointCloud cloud = lattice_with_duplicates();
    const KdTree tree(cloud);
    EXPECT_TRUE(tree.radius_search(cloud[10], 0.0F).empty());
    EXPECT_EQ(tree.radius_count(cloud[10], 0.0F), 0u);
    // The smallest positive radius finds exactly the point and its duplicates.
    EXPECT_EQ(tree.radius_count(cloud[10], 1e-6F), 3u);
}

TEST(KdTree, BufferOverloadAndConcurrentQueriesGiveTheSameResults) {
    const PointCloud cloud = random_cloud(2000, 21);
    const KdTree tree(cloud);
    const PointCloud queries = random_cloud(400, 22);
    std::vector<std::vector<Neighbor>> serial(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i)
        serial[i] = tree.radius_search(queries[i], 0.25F);
    const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 4);
    std::vector<std::vector<Neighbor>> parallel(queries.size());
    std::vector<std::vector<Neighbor>> knn(queries.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 8),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<Neighbor> buffer = {{9, 9.0F}};  // stale contents
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              tree.radius_search(queries[i], 0.25F, buffer);
                              parallel[i] = buffer;
                              knn[i] = tree.knn(queries[i], 7);
                          }
                      });
    for (std::size_t i = 0; i < queries.size(); ++i) {
        expect_equal(parallel[i], serial[i]);
        std::vector<Neighbor> want = all_sorted(cloud, queries[i]);
        want.resize(7);
        expect_equal(knn[i], want);
    }
}

TEST(KdTree, SurvivesAMove) {
    // The index refers to its adaptor on the heap, so a moved tree still answers correctly.
    const PointCloud cloud = random_cloud(500, 3);
    KdTree a(cloud);
    const KdTree b(std::move(a));
    const Point3f q(0.3F, 0.3F, -0.3F);
    std::vector<Neighbor> want = all_sorted(cloud, q);
    want.resize(4);
    expect_equal(b.knn(q, 4), want);
}

}  // namespace
}  // namespace recur3d
