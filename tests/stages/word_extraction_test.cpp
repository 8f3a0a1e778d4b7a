// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/word_extraction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

}  // namespace
}  // namespace recur3d
