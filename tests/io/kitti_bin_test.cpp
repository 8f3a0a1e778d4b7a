// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/kitti_bin.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "tests/support/io_fixtures.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::keep_all;
using test::write_bytes;

fs::path temp_dir() { return test::fresh_temp_dir("recur3d_kitti_test_"); }

TEST(KittiBin, RoundTripBitExactAndLayout) {
    const fs::path dir = temp_dir();
    const PointCloud pts = {{1.0F, 2.0F, 3.0F}, {-0.1F, 1e-7F, 123456.789F}};
    const std::vector<float> intensity = {0.25F, 0.99F};
    const std::string path = (dir / "000000.bin").string();
    write_kitti_bin(path, pts, &intensity);
    EXPECT_EQ(fs::file_size(path), 32u);
    // Record layout: x y z intensity, float32 little-endian.
    std::ifstream in(path, std::ios::binary);
    float rec[8];
    in.read(reinterpret_cast<char*>(rec), 32);
    EXPECT_EQ(rec[3], 0.25F);
    EXPECT_EQ(rec[4], -0.1F);
    const Scan s = read_kitti_bin(path, keep_all());
    ASSERT_EQ(s.points.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i)
        EXPECT_EQ(std::memcmp(s.points[i].data(), pts[i].data(), 12), 0);
    EXPECT_EQ(s.name, "000000");
    EXPECT_TRUE(s.T_world_sensor.isApprox(Eigen::Isometry3d::Identity()));
    fs::remove_all(dir);
}

TEST(KittiBin, NanAndZeroDroppedAndCounted) {
    const fs::path dir = temp_dir();
    const PointCloud pts = {{1.0F, 2.0F, 3.0F},
                            {std::numeric_limits<float>::quiet_NaN(), 0.0F, 1.0F},
                            {0.0F, 0.0F, 0.0F}};
    const std::string path = (dir / "n.bin").string();
    write_kitti_bin(path, pts);
    const Scan s = read_kitti_bin(path, keep_all());
    EXPECT_EQ(s.points.size(), 1u);
    EXPECT_EQ(s.raw_points, 3u);
    EXPECT_EQ(s.dropped.non_finite, 1u);
    EXPECT_EQ(s.dropped.zero_range, 1u);
    fs::remove_all(dir);
}

TEST(KittiBin, MalformedFilesGiveExactErrors) {
    const fs::path dir = temp_dir();
    const std::string p = (dir / "m.bin").string();
    { std::ofstream out(p, std::ios::binary); }
    EXPECT_EQ(error_of([&] { read_kitti_bin(p, keep_all()); }),
              p + ": empty file, expected float32 records x y z intensity (16 bytes each)");
    {
        std::ofstream out(p, std::ios::binary);
        out << std::string(16 * 3 + 5, '\0');
    }
    EXPECT_EQ(error_of([&] { read_kitti_bin(p, keep_all()); }),
              p + ": file size 53 is not a multiple of 16 (float32 x y z intensity); the record "
                  "at byte offset 48 is truncated (5 of 16 bytes)");
    const std::vector<float> one = {1.0F};
    EXPECT_EQ(error_of([&] {
                  write_kitti_bin(p, {{1, 2, 3}, {4, 5, 6}}, &one);
              }),
              p + ": expected 2 intensities (one per point), found 1");
    EXPECT_EQ(error_of([&] { write_kitti_bin(p, {}); }),
              p + ": refusing to write an empty KITTI .bin (no points)");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
