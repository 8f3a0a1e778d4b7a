// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/word_extraction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "stages/reconstruction.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

TEST(WordExtraction, PointsWithinDeltaOfAllScansInFeatureFrame) {
    Dataset d = test::planes_scene(0.02);
    // A second scan of the same corner from elsewhere: words gather points of every scan.
    d.scans.push_back(
        test::make_scan(test::grid_patch(Eigen::Isometry3d::Identity(), 1.2, 1.2, 0.015),
                        Eigen::Vector3d(0.2, 0.9, 1.0), 0.01, "second"));
    const DataCloud cloud(d);
    const double delta = 0.1;
    const auto T = test::upright_frame(Eigen::Vector3d(0.5, 0.5, 0.0), Eigen::Vector3d::UnitZ());
    std::vector<Feature> features{test::make_feature(cloud, T, delta, 8, 1)};
    const Word w = extract_word(cloud, features, 0, delta);
    std::vector<Point3f> expected;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        if ((cloud.points()[i].cast<double>() - T.translation()).norm() < delta)
            expected.push_back((T.inverse() * cloud.points()[i].cast<double>()).cast<float>());
    ASSERT_EQ(w.points.size(), expected.size());
    EXPECT_EQ(w.points, expected);  // data-index order
    EXPECT_EQ(w.descriptor, features[0].descriptor);
    EXPECT_EQ(w.source_scan, 1u);
    EXPECT_EQ(w.source_feature, 0u);
    bool both_scans = false;
    for (std::size_t i = cloud.scan_begin(1); i < cloud.size(); ++i)
        if ((cloud.points()[i].cast<double>() - T.translation()).norm() < delta) both_scans = true;
    EXPECT_TRUE(both_scans);
    for (const auto& p : w.points) EXPECT_LT(p.cast<double>().norm(), delta + 1e-6);
}

TEST(WordExtraction, ThinningKeepsOnePointPerVoxel) {
    const Dataset d = test::planes_scene(0.005);
    const DataCloud cloud(d);
    const auto T = test::upright_frame(Eigen::Vector3d(0.5, 0.5, 0.0), Eigen::Vector3d::UnitZ());
    std::vector<Feature> features{test::make_feature(cloud, T, 0.1, 8)};
    const Word full = extract_word(cloud, features, 0, 0.1);
    const Word thin = extract_word(cloud, features, 0, 0.1, 0.02);
    std::set<std::uint64_t> voxels;
    for (const auto& p : full.points) voxels.insert(voxel_key(p, 0.02));
    EXPECT_EQ(thin.points.size(), voxels.size());
    EXPECT_LT(thin.points.size(), full.points.size());
    for (const auto& p : thin.points)
        EXPECT_NE(std::find(full.points.begin(), full.points.end(), p), full.points.end());
}

// The bound on a word's points: a word within it is left as is; a larger one is thinned to the
// voxels of the first edge of δ/64·√2^k that keeps at most max_points, checked against the voxel
// counts of the full word at that edge and the one before, counted here with std::set.
TEST(WordExtraction, MaxPointsThinsAtTheFirstEdgeThatFits) {
    const Dataset d = test::planes_scene(0.005);
    const DataCloud cloud(d);
    const double delta = 0.1;
    const auto T = test::upright_frame(Eigen::Vector3d(0.5, 0.5, 0.0), Eigen::Vector3d::UnitZ());
    std::vector<Feature> features{test::make_feature(cloud, T, delta, 8)};
    const Word full = extract_word(cloud, features, 0, delta);
    ASSERT_GT(full.points.size(), 200u);
    EXPECT_EQ(extract_word(cloud, features, 0, delta, 0.0, 0.0, full.points.size()).points,
              full.points);
    const std::size_t cap = full.points.size() / 7;
    const Word capped = extract_word(cloud, features, 0, delta, 0.0, 0.0, cap);
    ASSERT_LE(capped.points.size(), cap);
    const auto voxels_at = [&](double edge) {
        std::set<std::uint64_t> v;
        for (const auto& p : full.points) v.insert(voxel_key(p, edge));
        return v.size();
    };
    double edge = delta / 64.0 * std::sqrt(2.0);
    while (voxels_at(edge) > cap) edge *= std::sqrt(2.0);
    EXPECT_EQ(capped.points.size(), voxels_at(edge));
    EXPECT_GT(voxels_at(edge / std::sqrt(2.0)), cap);
    // A subset of the word's points in the same (data-index) order.
    std::size_t at = 0;
    for (const auto& p : capped.points) {
        while (at < full.points.size() && full.points[at] != p) ++at;
        ASSERT_LT(at, full.points.size());
        ++at;
    }
    EXPECT_EQ(capped.descriptor, full.descriptor);
}

// Smoothing moves each word point onto the local plane of the data: on a noisy plane the word
// lies closer to the true surface than the raw points; on an exact plane nothing moves.
TEST(WordExtraction, SmoothingProjectsNoisePointsOntoTheLocalPlane) {
    const auto T = test::upright_frame(Eigen::Vector3d(0.5, 0.5, 0.0), Eigen::Vector3d::UnitZ());
    const auto rms_height = [&](const PointCloud& word) {  // world z of the points, z = 0 plane
        double s = 0.0;
        for (const auto& p : word) s += std::pow((T * p.cast<double>()).z(), 2);
        return std::sqrt(s / static_cast<double>(word.size()));
    };
    Dataset noisy;
    noisy.scans.push_back(
        test::make_scan(test::grid_patch(Eigen::Isometry3d::Identity(), 1.0, 1.0, 0.01),
                        Eigen::Vector3d(0.5, 0.5, 1.0), 0.01));
    test::add_noise(noisy.scans[0].points, 0.003, 5);
    const DataCloud noisy_cloud(noisy);
    std::vector<Feature> f{test::make_feature(noisy_cloud, T, 0.1, 8)};
    const Word raw = extract_word(noisy_cloud, f, 0, 0.1);
    const Word smooth = extract_word(noisy_cloud, f, 0, 0.1, 0.0, 0.03);
    ASSERT_EQ(raw.points.size(), smooth.points.size());
    EXPECT_GT(rms_height(raw.points), 0.002);
    EXPECT_LT(rms_height(smooth.points), 0.4 * rms_height(raw.points));

    Dataset exact;
    exact.scans.push_back(
        test::make_scan(test::grid_patch(Eigen::Isometry3d::Identity(), 1.0, 1.0, 0.01),
                        Eigen::Vector3d(0.5, 0.5, 1.0), 0.01));
    const DataCloud exact_cloud(exact);
    const Word a = extract_word(exact_cloud, f, 0, 0.1);
    const Word b = extract_word(exact_cloud, f, 0, 0.1, 0.0, 0.03);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i)
        EXPECT_LT((a.points[i] - b.points[i]).norm(), 1e-6) << "point " << i;
}

}  // namespace
}  // namespace recur3d
