// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/manifest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/dataset_reader.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::keep_all;
using test::write_bytes;

fs::path temp_dir() {
    const fs::path d = test::fresh_temp_dir("recur3d_manifest_test_");
    fs::create_directories(d / "sub");
    return d;
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(Manifest, ScansPosesAlphaAndInputSection) {
    const fs::path dir = temp_dir();
    write_bytes(dir / "sub" / "a.xyz", "1 0 0\n2 0 0\n0.1 0 0\n");
    write_bytes(dir / "sub" / "b.txt", "1000 0 0\n0 2000 0\n");
    write_bytes(dir / "m.yaml",
                "name: two\n"
                "input: {min_range_m: 0.5, alpha_h_deg: 0.25, alpha_v_deg: 0.75}\n"
                "scans:\n"
                "  - file: sub/a.xyz\n"
                "    pose: [0, -1, 0, 10,  1, 0, 0, 20,  0, 0, 1, 30,  0, 0, 0, 1]\n"
                "  - file: sub/b.txt\n"
                "    format: xyz\n"
                "    unit_scale: 0.001\n"
                "    alpha_h_deg: 2\n");
    const Dataset d = read_dataset((dir / "m.yaml").string());
    EXPECT_EQ(d.name, "two");
    ASSERT_EQ(d.scans.size(), 2u);
    // Scan a: 90° about z then (10, 20, 30); the 0.1 m point is below min_range_m.
    ASSERT_EQ(d.scans[0].points.size(), 2u);
    EXPECT_EQ(d.scans[0].points[0], Point3f(10.0F, 21.0F, 30.0F));
    EXPECT_EQ(d.scans[0].points[1], Point3f(10.0F, 22.0F, 30.0F));
    EXPECT_EQ(d.scans[0].dropped.too_near, 1u);
    EXPECT_EQ(d.scans[0].dropped.zero_range, 0u);
    EXPECT_NEAR((d.scans[0].T_world_sensor.translation() - Eigen::Vector3d(10, 20, 30)).norm(), 0,
                1e-12);
    EXPECT_NEAR(d.scans[0].alpha_h_rad, 0.25 * kDeg, 1e-15);
    EXPECT_NEAR(d.scans[0].alpha_v_rad, 0.75 * kDeg, 1e-15);
    // Scan b: millimetres, its own α_h, the manifest's α_v.
    ASSERT_EQ(d.scans[1].points.size(), 2u);
    EXPECT_EQ(d.scans[1].points[1], Point3f(0.0F, 2.0F, 0.0F));
    EXPECT_NEAR(d.scans[1].alpha_h_rad, 2.0 * kDeg, 1e-15);
    EXPECT_NEAR(d.scans[1].alpha_v_rad, 0.75 * kDeg, 1e-15);
    fs::remove_all(dir);
}

TEST(Manifest, ErrorsNameTheKeyAndTheFile) {
    const fs::path dir = temp_dir();
    const std::string m = (dir / "m.yaml").string();
    auto err = [&](const std::string& text) {
        write_bytes(m, text);
        return error_of([&] { read_manifest(m); });
    };
    EXPECT_EQ(err("scans:\n  - file: a.xyz\n    colour: red\n"),
              m + ": scans[0]: unknown key 'colour' (expected file, format, pose, alpha_h_deg, "
                  "alpha_v_deg, unit_scale, min_range_m, max_range_m)");
    EXPECT_EQ(err("scan:\n  - file: a.xyz\n"),
              m + ": unknown key 'scan' (expected name, input, scans)");
    EXPECT_EQ(err("input: {min_range: 1}\nscans:\n  - file: a.xyz\n"),
              m + ": input: unknown key 'min_range'");
    EXPECT_EQ(err("scans:\n  - format: xyz\n"), m + ": scans[0]: expected key 'file'");
    EXPECT_EQ(err("scans: []\n"), m + ": expected 'scans:' with a list of at least one scan");
    EXPECT_EQ(err("scans:\n  - file: a.xyz\n    alpha_h_deg: wide\n"),
              m + ": scans[0]: key 'alpha_h_deg': expected a number, found 'wide'");
    EXPECT_EQ(err("scans:\n  - file: a.xyz\n    format: h5\n"),
              m + ": scans[0]: key 'format': expected auto, pcd, ply, xyz, kitti or 3dtk, found "
                  "'h5'");
    EXPECT_EQ(err("scans:\n  - file: a.xyz\n    pose: [1, 0, 0]\n"),
              m + ": scans[0]: key 'pose': expected a list of 16 numbers (row-major 4x4, metres)");
    EXPECT_EQ(err("scans:\n  - file: a.xyz\n    pose: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n"),
              m + ": scans[0]: key 'pose': expected a rotation (orthonormal, det +1) in the "
                  "upper-left 3x3");
    EXPECT_EQ(err("scans:\n  - file: a.xyz\n    min_range_m: 2\n    max_range_m: 1\n"),
              m + ": scans[0]: max_range_m must exceed min_range_m");
    EXPECT_EQ(err(""), m + ": expected a YAML map with 'scans:', found an empty file");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
