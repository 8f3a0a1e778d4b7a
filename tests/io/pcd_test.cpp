// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/pcd.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

fs::path temp_dir() { return test::fresh_temp_dir("recur3d_pcd_test_"); }

// The exact message of the std::runtime_error that f throws ("" if none).
Scan sample_scan() {
    Scan s;
    s.points = {{1.0F, 2.0F, 3.0F},
                {-0.1F, 1e-7F, 123456.789F},
                {3.14159265F, -2.7182817F, 0.33333334F},
                {5.0F, 5.0F, 5.0F}};
    s.T_world_sensor.translation() = Eigen::Vector3d(0.5, -1.25, 2.0);
    s.T_world_sensor.linear() =
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    return s;
}

std::string header(const std::string& fields,
                   const std::string& size,
                   const std::string& type,
                   const std::string& count,
                   std::size_t n,
                   const std::string& data) {
    return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type +
           "\nCOUNT " + count + "\nWIDTH " + std::to_string(n) +
           "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data +
           "\n";
}

// An LZF stream of literal runs only (≤ 32 bytes each): valid input for any LZF decoder,
// made without liblzf so that the test does not share the reader's compressor.
std::string lzf_literal(const std::string& raw) {
    std::string out;
    for (std::size_t i = 0; i < raw.size(); i += 32) {
        const std::size_t len = std::min<std::size_t>(32, raw.size() - i);
        out += static_cast<char>(len - 1);
        out += raw.substr(i, len);
    }
    return out;
}

template <class T>
std::string bytes_of(T v) {
    std::string s(sizeof v, '\0');
    std::memcpy(s.data(), &v, sizeof v);
    return s;
}

class PcdRoundTrip : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdRoundTrip, CoordinatesBitExactAndViewpointKept) {
    const fs::path dir = temp_dir();
    const Scan s = sample_scan();
    const std::string path = (dir / "a.pcd").string();
    write_pcd(path, s, GetParam());
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    const Scan r = read_pcd(path, keep_all());
    ASSERT_EQ(r.points.size(), s.points.size());
    for (std::size_t i = 0; i < s.points.size(); ++i)
        for (int a = 0; a < 3; ++a)
            EXPECT_EQ(std::memcmp(&r.points[i][a], &s.points[i][a], 4), 0) << i << " " << a;
    EXPECT_TRUE(r.T_world_sensor.isApprox(s.T_world_sensor, 1e-12));
    EXPECT_EQ(r.raw_points, 4u);
    EXPECT_EQ(r.name, "a");
    fs::remove_all(dir);
}

TEST_P(PcdRoundTrip, NanPointsDroppedAndCounted) {
    const fs::path dir = temp_dir();
    Scan s = sample_scan();
    s.T_world_sensor = Eigen::Isometry3d::Identity();
    s.points.push_back({std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F});
    s.points.push_back({0.0F, 0.0F, 0.0F});  // zero range from the viewpoint
    s.points.push_back({1.0F, 2.0F, 3.0F});  // duplicate of point 0
    const std::string path = (dir / "n.pcd").string();
    write_pcd(path, s, GetParam());
    InputConfig c = keep_all();
    c.drop_duplicates = true;
    const Scan r = read_pcd(path, c);
    EXPECT_EQ(r.raw_points, 7u);
    EXPECT_EQ(r.points.size(), 4u);
    EXPECT_EQ(r.dropped.non_finite, 1u);
    EXPECT_EQ(r.dropped.zero_range, 1u);
    EXPECT_EQ(r.dropped.duplicates, 1u);
    fs::remove_all(dir);
}

TEST_P(PcdRoundTrip, EmptyScan) {
    const fs::path dir = temp_dir();
    Scan s;
    const std::string path = (dir / "e.pcd").string();
    write_pcd(path, s, GetParam());
    const Scan r = read_pcd(path, keep_all());
    EXPECT_TRUE(r.points.empty());
    EXPECT_EQ(r.raw_points, 0u);
    fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Encodings,
                         PcdRoundTrip,
                         ::testing::Values(PcdEncoding::kAscii,
                                           PcdEncoding::kBinary,
                                           PcdEncoding::kBinaryCompressed));

TEST(Pcd, OtherFieldsSkippedAsciiBinaryCompressed) {
    const fs::path dir = temp_dir();
    // Fields: rgb (U4), x (F8), normal (F4 x3), y (F8), z (F4), label (I2).
    const std::string fields = "rgb x normal y z label";
    const std::string size = "4 8 4 8 4 2", type = "U F F F F I", count = "1 1 3 1 1 1";
    const double xs[2] = {1.5, -2.25};
    const double ys[2] = {1e-3, 7.0};
    const float zs[2] = {0.5F, -9.0F};
    // ascii
    std::string a = header(fields, size, type, count, 2, "ascii");
    a += "4278190080 1.5 0 0 1 0.001 0.5 7\n\n4278190080 -2.25 1 0 0 7 -9 -3\n";
    write_bytes(dir / "a.pcd", a);
    // binary (interleaved records) and binary_compressed (structure of arrays)
    std::string rec[2], soa_rgb, soa_x, soa_n, soa_y, soa_z, soa_l;
    for (int i = 0; i < 2; ++i) {
        const std::string n = bytes_of(0.25F) + bytes_of(0.5F) + bytes_of(0.75F);
        rec[i] = bytes_of(std::uint32_t{7}) + bytes_of(xs[i]) + n + bytes_of(ys[i]) +
                 bytes_of(zs[i]) + bytes_of(std::int16_t{-1});
        soa_rgb += bytes_of(std::uint32_t{7});
        soa_x += bytes_of(xs[i]);
        soa_n += n;
        soa_y += bytes_of(ys[i]);
        soa_z += bytes_of(zs[i]);
        soa_l += bytes_of(std::int16_t{-1});
    }
    write_bytes(dir / "b.pcd", header(fields, size, type, count, 2, "binary") + rec[0] + rec[1]);
    const std::string soa = soa_rgb + soa_x + soa_n + soa_y + soa_z + soa_l;
    const std::string lzf = lzf_literal(soa);
    write_bytes(dir / "c.pcd", header(fields, size, type, count, 2, "binary_compressed") +
                                   bytes_of(static_cast<std::uint32_t>(lzf.size())) +
                                   bytes_of(static_cast<std::uint32_t>(soa.size())) + lzf);
    for (const char* f : {"a.pcd", "b.pcd", "c.pcd"}) {
        const Scan r = read_pcd((dir / f).string(), keep_all());
        ASSERT_EQ(r.points.size(), 2u) << f;
        for (int i = 0; i < 2; ++i) {
            EXPECT_EQ(r.points[i].x(), static_cast<float>(xs[i])) << f;
            EXPECT_EQ(r.points[i].y(), static_cast<float>(ys[i])) << f;
            EXPECT_EQ(r.points[i].z(), zs[i]) << f;
        }
    }
    fs::remove_all(dir);
}

TEST(Pcd, ViewpointIsSensorPosePointsNotMoved) {
    const fs::path dir = temp_dir();
    std::string a =
        "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
        "HEIGHT 1\nVIEWPOINT 1 2 3 0.7071067811865476 0 0 0.7071067811865476\n"
        "POINTS 1\nDATA ascii\n4 2 3\n";
    write_bytes(dir / "v.pcd", a);
    const Scan r = read_pcd((dir / "v.pcd").string(), keep_all());
    ASSERT_EQ(r.points.size(), 1u);
    EXPECT_EQ(r.points[0], Point3f(4, 2, 3));
    EXPECT_NEAR((r.T_world_sensor.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-15);
    // 90° about z: the sensor's x axis points along world y.
    EXPECT_NEAR((r.T_world_sensor.linear().col(0) - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-12);
    fs::remove_all(dir);
}

TEST(Pcd, MalformedFilesGiveExactErrors) {
    const fs::path dir = temp_dir();
    const std::string p = (dir / "m.pcd").string();
    const InputConfig c = keep_all();
    auto err = [&](const std::string& bytes) {
        write_bytes(p, bytes);
        return error_of([&] { read_pcd(p, c); });
    };
    const std::string xyz = header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary");
    const std::string two = std::string(24, '\0');
    EXPECT_EQ(err(""), p + ": empty file, expected a PCD header");
    EXPECT_EQ(err(xyz + two.substr(0, 20)),
              p + ": byte offset " + std::to_string(xyz.size() + 20) +
                  ": expected 2 points x 12 bytes = 24 bytes of binary data, found only 20 (file "
                  "truncated?)");
    EXPECT_EQ(err(xyz + two + "abcd"),
              p + ": byte offset " + std::to_string(xyz.size() + 24) +
                  ": expected the end of the file after 2 points (POINTS), found 4 more bytes");
    EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", "1 1 1", 3, "ascii") + "1 2 3\n4 5 6\n"),
              p + ": expected 3 points (POINTS), found only 2 data lines");
    EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 2 3\n4 5 6\n"),
              p + ": line 13: expected 1 points (POINTS), found more data");
    EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 2\n"),
              p + ": line 12: expected 3 values (one per field column), found 2");
    EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 zz 3\n"),
              p + ": line 12: expected a number for field 'y', found 'zz'");
    EXPECT_EQ(err("VERSION 0.7\nFIELDS x y z\nSIZES 4 4 4\n"),
              p + ": line 3: expected a PCD header keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, "
                  "WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA), found 'SIZES 4 4 4'");
    EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", "1 1 1", 1, "binary_zstd")),
              p + ": line 11: expected DATA ascii, binary or binary_compressed, found "
                  "'binary_zstd'");
    EXPECT_EQ(err(header("x y intensity", "4 4 4", "F F F", "1 1 1", 1, "ascii") + "1 2 3\n"),
              p + ": expected fields x, y and z, found 'x y intensity'");
    EXPECT_EQ(err(header("x y z", "4 4 4", "F F I", "1 1 1", 1, "ascii") + "1 2 3\n"),
              p + ": field 'z' must be float (TYPE F, SIZE 4 or 8, COUNT 1), found TYPE I SIZE 4 "
                  "COUNT 1");
    EXPECT_EQ(err(header("x y z", "4 4", "F F F", "1 1 1", 1, "ascii") + "1 2 3\n"),
              p + ": line 4: expected 3 SIZE values (one per field), found 2");
    EXPECT_EQ(
        err("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n"),
        p + ": POINTS 3 does not equal WIDTH x HEIGHT = 2 x 1");
    EXPECT_EQ(err("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\n"),
              p + ": expected a DATA line ending the PCD header, found none");
    const std::string bc = header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
    EXPECT_EQ(err(bc + "abc"),
              p + ": byte offset " + std::to_string(bc.size() + 3) +
                  ": expected 8 bytes of compressed and uncompressed sizes, found 3");
    EXPECT_EQ(err(bc + bytes_of(std::uint32_t{10}) + bytes_of(std::uint32_t{20})),
              p + ": byte offset " + std::to_string(bc.size() + 4) +
                  ": expected an uncompressed size of 2 points x 12 bytes = 24, found 20");
    EXPECT_EQ(err(bc + bytes_of(std::uint32_t{10}) + bytes_of(std::uint32_t{24}) + "abc"),
              p + ": byte offset " + std::to_string(bc.size() + 11) +
                  ": expected 10 bytes of LZF data, found only 3 (file truncated?)");
    // A literal run that claims 32 bytes but the block holds 4: corrupt.
    EXPECT_EQ(err(bc + bytes_of(std::uint32_t{5}) + bytes_of(std::uint32_t{24}) +
                  "\x1f"
                  "abcd"),
              p + ": byte offset " + std::to_string(bc.size() + 8) +
                  ": expected LZF data that decompresses to 24 bytes, found corrupt data "
                  "(decompressed 0)");
    EXPECT_EQ(error_of([&] { read_pcd((dir / "missing.pcd").string(), c); }),
              (dir / "missing.pcd").string() + ": cannot open file for reading");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
