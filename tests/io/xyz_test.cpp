// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/xyz.hpp"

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

fs::path temp_dir() { return test::fresh_temp_dir("recur3d_xyz_test_"); }

TEST(Xyz, RoundTripBitExact) {
    const fs::path dir = temp_dir();
    const PointCloud pts = {{1.0F, 2.0F, 3.0F},
                            {-0.1F, 1e-7F, 123456.789F},
                            {3.14159265F, -2.7182817F, 0.33333334F},
                            {std::numeric_limits<float>::denorm_min(), -0.0F, 1e38F}};
    const std::string path = (dir / "r.xyz").string();
    write_xyz(path, pts);
    const Scan s = read_xyz(path, keep_all());
    ASSERT_EQ(s.points.size(), pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
        EXPECT_EQ(std::memcmp(s.points[i].data(), pts[i].data(), 12), 0) << i;
    EXPECT_EQ(error_of([&] { write_xyz(path, {}); }),
              path + ": refusing to write an empty XYZ file (no points)");
    fs::remove_all(dir);
}

TEST(Xyz, CommentsBlankLinesExtraColumnsCommasNanAndUnitScale) {
    const fs::path dir = temp_dir();
    write_bytes(dir / "a.txt",
                "# header comment\n\n1 2 3 0.5 7\n  4\t5\t6 # trailing comment\r\n7,8,9\n"
                "nan 1 1\n0 0 0\n1 2 3\n");
    InputConfig c = keep_all();
    c.drop_duplicates = true;
    c.unit_scale = 0.001;  // millimetres
    const Scan s = read_xyz((dir / "a.txt").string(), c);
    EXPECT_EQ(s.raw_points, 6u);
    ASSERT_EQ(s.points.size(), 3u);
    EXPECT_EQ(s.points[0], Point3f(0.001F, 0.002F, 0.003F));
    EXPECT_EQ(s.points[1], Point3f(0.004F, 0.005F, 0.006F));
    EXPECT_EQ(s.points[2], Point3f(0.007F, 0.008F, 0.009F));
    EXPECT_EQ(s.dropped.non_finite, 1u);
    EXPECT_EQ(s.dropped.zero_range, 1u);
    EXPECT_EQ(s.dropped.duplicates, 1u);
    fs::remove_all(dir);
}

TEST(Xyz, MalformedFilesGiveExactErrors) {
    const fs::path dir = temp_dir();
    const std::string p = (dir / "m.xyz").string();
    auto err = [&](const std::string& bytes) {
        write_bytes(p, bytes);
        return error_of([&] { read_xyz(p, keep_all()); });
    };
    EXPECT_EQ(err(""), p + ": empty file, expected lines of 'x y z'");
    EXPECT_EQ(err("# only\n\n"),
              p + ": expected lines of 'x y z', found no points (only comments or blank lines)");
    EXPECT_EQ(err("1 2 3\n4 5\n"), p + ": line 2: expected at least 3 numbers (x y z), found 2");
    EXPECT_EQ(err("1 2 3\n4 five 6\n"), p + ": line 2: column 2: expected a number, found 'five'");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
