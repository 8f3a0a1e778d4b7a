// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/scan3d.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/io_fixtures.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::keep_all;
using test::write_bytes;

fs::path temp_dir() { return test::fresh_temp_dir("recur3d_scan3d_test_"); }

void expect_near(const Point3f& a, const Eigen::Vector3d& b) {
    EXPECT_NEAR((a.cast<double>() - b).norm(), 0.0, 1e-6)
        << a.transpose() << " vs " << b.transpose();
}

// Worked by hand: R = Ry(90°) = [[0,0,1],[0,1,0],[-1,0,0]], t = (10, 20, 30) cm (3DTK frame).
// p = (100, 0, 0): R·p + t = (10, 20, -70) → (z, -x, y) = (-70, -10, 20) cm.
// p = (0, 50, 0):  R·p + t = (10, 70, 30)  → (30, -10, 70) cm. Sensor: t → (30, -10, 20) cm.
void expect_hand_worked(const Scan& s) {
    ASSERT_EQ(s.points.size(), 2u);
    expect_near(s.points[0], {-0.7, -0.1, 0.2});
    expect_near(s.points[1], {0.3, -0.1, 0.7});
    EXPECT_NEAR((s.T_world_sensor.translation() - Eigen::Vector3d(0.3, -0.1, 0.2)).norm(), 0.0,
                1e-12);
    EXPECT_NEAR(s.T_world_sensor.linear().determinant(), 1.0, 1e-12);
}

TEST(Scan3d, PoseFileHandWorked) {
    const fs::path dir = temp_dir();
    write_bytes(dir / "scan001.3d", "2 x 1\n100 0 0 17.5\n0 50 0 3 4\n\n");
    write_bytes(dir / "scan001.pose", "10 20 30\n0 90 0\n");
    const Scan s = read_scan3d((dir / "scan001.3d").string(), keep_all(0.5));
    EXPECT_EQ(s.name, "scan001");
    EXPECT_EQ(s.raw_points, 2u);
    expect_hand_worked(s);
    fs::remove_all(dir);
}

TEST(Scan3d, FramesLastLineColumnMajor) {
    const fs::path dir = temp_dir();
    write_bytes(dir / "scan001.3d", "100 0 0\n0 50 0\n");
    write_bytes(dir / "scan001.pose", "0 0 0\n0 0 0\n");
    write_bytes(dir / "scan001.frames",
                "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 2\n"
                "0 0 -1 0 0 1 0 0 1 0 0 0 10 20 30 1 2\n");
    InputConfig c = keep_all(0.5);
    c.pose = PoseSource::kFrames;
    expect_hand_worked(read_scan3d((dir / "scan001.3d").string(), c));
    fs::remove_all(dir);
}

TEST(Scan3d, MissingPoseIsIdentityAndGatesApply) {
    const fs::path dir = temp_dir();
    // 10 cm (self-hit), 100 cm, 3276 cm (no return): gates 48 cm ≤ r < 3270 cm keep one.
    write_bytes(dir / "scan000.3d", "0 0 10\n0 0 100\n0 0 3276\n");
    InputConfig c = keep_all(0.5);
    c.min_range_m = 0.48;
    c.max_range_m = 32.7;
    const Scan s = read_scan3d((dir / "scan000.3d").string(), c);
    ASSERT_EQ(s.points.size(), 1u);
    EXPECT_EQ(s.points[0], Point3f(1.0F, 0.0F, 0.0F));  // 3DTK z forward → world x
    EXPECT_EQ(s.dropped.too_near, 1u);
    EXPECT_EQ(s.dropped.zero_range, 0u);
    EXPECT_EQ(s.dropped.out_of_range, 1u);
    EXPECT_TRUE(s.T_world_sensor.isApprox(Eigen::Isometry3d::Identity()));
    fs::remove_all(dir);
}

TEST(Scan3d, WriteReadRoundTrip) {
    const fs::path dir = temp_dir();
    Scan s;
    s.points = {{1.0F, 2.0F, 0.5F}, {-3.0F, 0.25F, 1.0F}};
    s.T_world_sensor.linear() =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
    s.T_world_sensor.translation() = Eigen::Vector3d(1.5, -2.0, 0.3);
    const std::string path = (dir / "scan007.3d").string();
    write_scan3d(path, s);
    const Scan r = read_scan3d(path, keep_all(0.5));
    ASSERT_EQ(r.points.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) expect_near(r.points[i], s.points[i].cast<double>());
    EXPECT_TRUE(r.T_world_sensor.isApprox(s.T_world_sensor, 1e-12));
    fs::remove_all(dir);
}

TEST(Scan3d, MalformedFilesGiveExactErrors) {
    const fs::path dir = temp_dir();
    const std::string p = (dir / "scan000.3d").string();
    const std::string pose = (dir / "scan000.pose").string();
    auto err = [&](const std::string& bytes) {
        write_bytes(p, bytes);
        return error_of([&] { read_scan3d(p, keep_all(0.5)); });
    };
    EXPECT_EQ(err(""), p + ": empty file, expected lines of 'x y z'");
    EXPECT_EQ(err("\n\n"), p + ": expected lines of 'x y z', found no points");
    EXPECT_EQ(err("1 2 3\n1 2\n"), p + ": line 2: expected at least 3 numbers (x y z), found 2");
    EXPECT_EQ(err("1 2 3\n1 2 z\n"), p + ": line 2: column 3: expected a number, found 'z'");
    write_bytes(pose, "1 2 3\n4 5\n");
    EXPECT_EQ(err("1 2 3\n"),
              pose + ": expected 6 numbers (tx ty tz, then rx ry rz in degrees), found 5");
    write_bytes(pose, "1 2 3\n4 5 six\n");
    EXPECT_EQ(err("1 2 3\n"), pose + ": line 2: expected a number, found 'six'");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
