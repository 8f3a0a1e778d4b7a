// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/inspect.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace recur3d::pipeline {
namespace {

Eigen::Matrix3d from_rpy(double roll, double pitch, double yaw) {
    return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
}

TEST(RollPitchYaw, RecoversAnglesOfRzRyRx) {
    for (double roll : {-3.0, -1.0, 0.0, 0.4, 2.5})
        for (double pitch : {-1.5, -0.7, 0.0, 0.3, 1.5})
            for (double yaw : {-3.1, -0.2, 0.0, 1.0, 3.0}) {
                const Eigen::Vector3d rpy = roll_pitch_yaw(from_rpy(roll, pitch, yaw));
                EXPECT_NEAR(rpy.x(), roll, 1e-9);
                EXPECT_NEAR(rpy.y(), pitch, 1e-9);
                EXPECT_NEAR(rpy.z(), yaw, 1e-9);
            }
}

TEST(RollPitchYaw, GimbalLockGivesSameRotation) {
    const Eigen::Matrix3d r = from_rpy(0.3, M_PI / 2, 0.5);
    const Eigen::Vector3d rpy = roll_pitch_yaw(r);
    EXPECT_DOUBLE_EQ(rpy.x(), 0.0);
    EXPECT_NEAR(rpy.y(), M_PI / 2, 1e-6);
    EXPECT_TRUE(from_rpy(rpy.x(), rpy.y(), rpy.z()).isApprox(r, 1e-9));
}

TEST(InspectReport, ListsCountsBoxPoseAlphaAndTotals) {
    Dataset data;
    data.name = "hand";
    Scan s;
    s.name = "s0";
    s.source = "a.pcd";
    s.points = {Point3f(1, -2, 3), Point3f(-4, 5, 0.5f), Point3f(2, 0, -1)};
    s.raw_points = 10;
    s.dropped = {1, 2, 4, 3, 1};
    s.T_world_sensor =
        Eigen::Translation3d(0.5, 0, 1.25) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
    s.alpha_h_rad = M_PI / 180.0;
    s.alpha_v_rad = 0.5 * M_PI / 180.0;
    s.alpha_source = "estimated";
    data.scans.push_back(s);
    Scan empty;
    empty.name = "e";
    data.scans.push_back(empty);

    const std::string report = inspect_report(data, "x.h5");
    const auto has = [&](const std::string& text) {
        EXPECT_NE(report.find(text), std::string::npos) << "missing '" << text << "' in\n"
                                                        << report;
    };
    has("x.h5: data set 'hand', 2 scans\n");
    has("scan 0 's0' from a.pcd\n");
    has("points   3 of 10 read; dropped 11 (non-finite 1, zero range 2, below min_range_m 4, "
        "beyond max_range_m 3, duplicates 1)\n");
    has("min (-4.000, -2.000, -1.000) m, max (2.000, 5.000, 3.000) m, size 6.000 × 7.000 × 4.000");
    has("at (0.500, 0.000, 1.250) m, roll 0.00 pitch 0.00 yaw 90.00 deg\n");
    has("alpha    h 1.0000 deg, v 0.5000 deg (estimated)\n");
    has("scan 1 'e'\n");
    has("bbox     (no points)\n");
    has("alpha    unknown\n");
    has("total: 2 scans, 3 points of 10 read; dropped 11 (non-finite 1, zero range 2, below "
        "min_range_m 4, beyond max_range_m 3, duplicates 1)\n");
}

}  // namespace
}  // namespace recur3d::pipeline
