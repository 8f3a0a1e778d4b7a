// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/feature_points.hpp"

#include <gtest/gtest.h>

#include <random>

namespace recur3d {
namespace {

TEST(FeaturePoints, PoissonCoverBruteForce) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0F, 1.0F);
    PointCloud pts;
    for (int i = 0; i < 4000; ++i) pts.emplace_back(u(rng), u(rng), 0.1F * u(rng));
    const std::vector<std::uint32_t> pre = {5, 17, 4000 - 1};
    const double rho = 0.05;
    const auto chosen = poisson_disk_cover(pts, pre, rho);
    std::vector<std::uint32_t> all = pre;
    all.insert(all.end(), chosen.begin(), chosen.end());
    // Every point within ρ of a chosen one.
    for (const auto& p : pts) {
        double best = 1e9;
        for (auto j : all) best = std::min(best, static_cast<double>((pts[j] - p).norm()));
        ASSERT_LE(best, rho + 1e-6);
    }
    // Newly chosen points are farther than ρ from everything chosen before them, ascending.
    for (std::size_t k = 0; k < chosen.size(); ++k) {
        if (k > 0) {
            EXPECT_LT(chosen[k - 1], chosen[k]);
        }
        for (std::size_t j = 0; j < pre.size() + k; ++j)
            ASSERT_GT((pts[all[j]] - pts[chosen[k]]).cast<double>().norm(), rho - 1e-6);
    }
}

// The greedy cover itself, by brute force: in index order, a point is chosen if nothing chosen
// so far (the given points first, a repeated one too) lies within ρ; the grid's answer must be
// this sequence exactly.
TEST(FeaturePoints, PoissonCoverIsTheGreedySequence) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0F, 1.0F);
    PointCloud pts;
    for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), 0.5F * u(rng), 0.05F * u(rng));
    for (int i = 0; i < 200; ++i) pts.push_back(pts[static_cast<std::size_t>(7 * i)]);  // repeats
    const std::vector<std::uint32_t> pre = {3, 3, 250, 2999};
    const double rho = 0.04;
    std::vector<std::uint32_t> all(pre), expected;
    for (std::uint32_t i = 0; i < pts.size(); ++i) {
        bool covered = false;
        for (const std::uint32_t j : all)
            covered = covered || (pts[j] - pts[i]).cast<double>().squaredNorm() <= rho * rho;
        if (covered) continue;
        all.push_back(i);
        expected.push_back(i);
    }
    ASSERT_GT(expected.size(), 100U);
    EXPECT_EQ(poisson_disk_cover(pts, pre, rho), expected);
}

TEST(FeaturePoints, EmptyAndSingle) {
    EXPECT_TRUE(poisson_disk_cover({}, {}, 0.05).empty());
    const PointCloud one = {{1.0F, 2.0F, 3.0F}};
    EXPECT_EQ(poisson_disk_cover(one, {}, 0.05), std::vector<std::uint32_t>{0});
    const std::vector<std::uint32_t> pre = {0};
    EXPECT_TRUE(poisson_disk_cover(one, pre, 0.05).empty());
}

}  // namespace
}  // namespace recur3d
