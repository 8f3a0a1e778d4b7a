// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/ply.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

fs::path temp_dir() { return test::fresh_temp_dir("recur3d_ply_test_"); }

template <class T>
std::string bytes_of(T v, bool big = false) {
    std::string s(sizeof v, '\0');
    std::memcpy(s.data(), &v, sizeof v);
    if (big) std::reverse(s.begin(), s.end());
    return s;
}

const PointCloud kPoints = {
    {1.0F, 2.0F, 3.0F}, {-0.1F, 1e-7F, 123456.789F}, {3.14159265F, -2.7182817F, 0.33333334F}};

TEST(Ply, RoundTripBothEncodingsWithAndWithoutColour) {
    const fs::path dir = temp_dir();
    const std::vector<std::array<std::uint8_t, 3>> rgb = {{255, 0, 0}, {0, 128, 7}, {1, 2, 3}};
    for (const PlyEncoding enc : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
        for (const bool colour : {false, true}) {
            const std::string path = (dir / "r.ply").string();
            write_ply(path, kPoints, colour ? &rgb : nullptr, enc);
            EXPECT_FALSE(fs::exists(path + ".tmp"));
            const Scan s = read_ply(path, keep_all());
            ASSERT_EQ(s.points.size(), kPoints.size());
            for (std::size_t i = 0; i < kPoints.size(); ++i)
                EXPECT_EQ(std::memcmp(s.points[i].data(), kPoints[i].data(), 12), 0) << i;
        }
    }
    fs::remove_all(dir);
}

TEST(Ply, ColourSizeMismatchIsAnError) {
    const fs::path dir = temp_dir();
    const std::vector<std::array<std::uint8_t, 3>> rgb = {{255, 0, 0}};
    const std::string path = (dir / "c.ply").string();
    EXPECT_EQ(error_of([&] { write_ply(path, kPoints, &rgb, PlyEncoding::kAscii); }),
              path + ": expected 3 colours (one per point), found 1");
    fs::remove_all(dir);
}

// Big-endian doubles, an element before the vertices, faces with lists after them.
TEST(Ply, BigEndianDoublesOtherElementsAndListsSkipped) {
    const fs::path dir = temp_dir();
    for (const bool big : {true, false}) {
        std::string h = "ply\nformat " +
                        std::string(big ? "binary_big_endian" : "binary_little_endian") +
                        " 1.0\ncomment test\nelement camera 1\nproperty float32 fov\n"
                        "property list uchar int ids\n"
                        "element vertex 2\nproperty uchar red\nproperty float64 x\n"
                        "property double y\nproperty short tag\nproperty double z\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
        std::string body =
            bytes_of(1.5F, big) + bytes_of(std::uint8_t{2}) + bytes_of(7, big) + bytes_of(8, big);
        const double v[2][3] = {{1.25, -2.5, 1e-9}, {100.0, 0.1, -3.0}};
        for (const auto& p : v)
            body += bytes_of(std::uint8_t{9}) + bytes_of(p[0], big) + bytes_of(p[1], big) +
                    bytes_of(std::int16_t{-4}, big) + bytes_of(p[2], big);
        body += bytes_of(std::uint8_t{3}) + bytes_of(0, big) + bytes_of(1, big) + bytes_of(1, big);
        write_bytes(dir / "b.ply", h + body);
        const Scan s = read_ply((dir / "b.ply").string(), keep_all());
        ASSERT_EQ(s.points.size(), 2u);
        for (int i = 0; i < 2; ++i)
            for (int a = 0; a < 3; ++a) EXPECT_EQ(s.points[i][a], static_cast<float>(v[i][a]));
    }
    // The same in ascii.
    write_bytes(dir / "a.ply",
                "ply\nformat ascii 1.0\nelement camera 1\nproperty float fov\nproperty list uchar "
                "int ids\nelement vertex 2\nproperty uchar red\nproperty float x\nproperty float "
                "y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                "end_header\n1.5 2 7 8\n9 1.25 -2.5 1e-9\n\n9 100 0.1 -3\n3 0 1 1\n");
    const Scan s = read_ply((dir / "a.ply").string(), keep_all());
    ASSERT_EQ(s.points.size(), 2u);
    EXPECT_EQ(s.points[1], Point3f(100.0F, 0.1F, -3.0F));
    fs::remove_all(dir);
}

TEST(Ply, NanVerticesDroppedAndCounted) {
    const fs::path dir = temp_dir();
    PointCloud pts = kPoints;
    pts.push_back({std::numeric_limits<float>::infinity(), 0.0F, 0.0F});
    pts.push_back({0.0F, 0.0F, 0.0F});
    const std::string path = (dir / "n.ply").string();
    write_ply(path, pts, nullptr, PlyEncoding::kBinaryLittleEndian);
    const Scan s = read_ply(path, keep_all());
    EXPECT_EQ(s.points.size(), 3u);
    EXPECT_EQ(s.raw_points, 5u);
    EXPECT_EQ(s.dropped.non_finite, 1u);
    EXPECT_EQ(s.dropped.zero_range, 1u);
    fs::remove_all(dir);
}

TEST(Ply, MalformedFilesGiveExactErrors) {
    const fs::path dir = temp_dir();
    const std::string p = (dir / "m.ply").string();
    auto err = [&](const std::string& bytes) {
        write_bytes(p, bytes);
        return error_of([&] { read_ply(p, keep_all()); });
    };
    const std::string hb =
        "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n";
    const std::string ha =
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n";
    EXPECT_EQ(err(""), p + ": empty file, expected a PLY header starting with 'ply'");
    EXPECT_EQ(err("PLY\n"), p + ": line 1: expected 'ply', found 'PLY'");
    EXPECT_EQ(err(hb + std::string(20, '\0')),
              p + ": byte offset " + std::to_string(hb.size() + 20) +
                  ": expected element 'vertex' item 1 of 2, found the end of the file (truncated, "
                  "or wrong count in the header)");
    EXPECT_EQ(err(hb + std::string(28, '\0')),
              p + ": byte offset " + std::to_string(hb.size() + 24) +
                  ": expected the end of the file after the last element, found 4 more bytes "
                  "(wrong element count in the header?)");
    EXPECT_EQ(err(ha + "1 2 3\n"),
              p + ": expected 2 'vertex' lines, found the end of the file after 1");
    EXPECT_EQ(err(ha + "1 2 3\n4 5 6\n7 8 9\n"),
              p + ": line 10: expected the end of the data after the last element, found more "
                  "lines (wrong element count in the header?)");
    EXPECT_EQ(err(ha + "1 2 3\n4 5\n"),
              p + ": line 9: expected more values for element 'vertex', found 2");
    EXPECT_EQ(err(ha + "1 2 3\n4 5 6 7\n"),
              p + ": line 9: expected 3 values for element 'vertex', found 4");
    EXPECT_EQ(err(ha + "1 2 3\n4 x 6\n"),
              p + ": line 9: expected a number for vertex property 'y', found 'x'");
    EXPECT_EQ(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                  "property float q\nend_header\n1 2 3\n"),
              p + ": expected vertex properties x, y and z, found 'x y q'");
    EXPECT_EQ(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nproperty float y\n"
                  "property float z\nend_header\n1 2 3\n"),
              p + ": vertex property 'x' must be float or double, found 'int'");
    EXPECT_EQ(err("ply\nformat binary_middle_endian 1.0\n"),
              p + ": line 2: expected format ascii, binary_little_endian or binary_big_endian "
                  "with a version, found 'format binary_middle_endian 1.0'");
    EXPECT_EQ(err("ply\nformat ascii 1.0\nvertices 3\n"),
              p + ": line 3: expected a PLY header line (format, comment, obj_info, element, "
                  "property, end_header), found 'vertices 3'");
    EXPECT_EQ(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\n"),
              p + ": line 4: expected a PLY type (char uchar short ushort int uint float double "
                  "or int8 ... float64), found 'float128'");
    EXPECT_EQ(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"),
              p + ": expected 'end_header', found the end of the file");
    EXPECT_EQ(err("ply\nformat ascii 1.0\nelement face 0\nend_header\n"),
              p + ": expected an element 'vertex', found none");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
