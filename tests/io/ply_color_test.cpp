// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/ply_color.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/ply.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
    const auto dir =
        fs::temp_directory_path() / ("recur3d_ply_color_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

void write_text(const fs::path& p, const std::string& s) {
    std::ofstream out(p, std::ios::binary);
    out << s;
}

TEST(PlyColorTest, ReadsWhatWritePlyWritesInBothEncodings) {
    const PointCloud points{Point3f(1.5F, -2.25F, 0.1F), Point3f(0.0F, 3.0F, -7.125F),
                            Point3f(1e-3F, 2e3F, 0.333F)};
    const std::vector<std::array<std::uint8_t, 3>> rgb{{255, 210, 0}, {40, 110, 230}, {0, 0, 0}};
    for (const PlyEncoding enc : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
        const fs::path path = temp_path(enc == PlyEncoding::kAscii ? "a.ply" : "b.ply");
        write_ply(path.string(), points, &rgb, enc);
        const ColoredPly got = read_ply_colored(path.string());
        ASSERT_TRUE(got.has_colour);
        ASSERT_EQ(got.points.size(), 3U);
        for (std::size_t i = 0; i < 3; ++i) {
            EXPECT_EQ(got.points[i], points[i]) << i;
            EXPECT_EQ(got.rgb[i], rgb[i]) << i;
        }
        write_ply(path.string(), points, nullptr, enc);
        const ColoredPly plain = read_ply_colored(path.string());
        EXPECT_FALSE(plain.has_colour);
        EXPECT_TRUE(plain.rgb.empty());
        EXPECT_EQ(plain.points, points);
    }
}

TEST(PlyColorTest, OtherPropertyOrderAndFacesAndBigEndian) {
    const fs::path a = temp_path("order.ply");
    write_text(a,
               "ply\nformat ascii 1.0\nelement vertex 2\nproperty uchar blue\nproperty double z\n"
               "property float x\nproperty uchar red\nproperty float y\nproperty uchar green\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
               "3 1.5 2 4 3 5\n6 -1 -2 7 -3 8\n3 0 1 1\n");
    const ColoredPly got = read_ply_colored(a.string());
    ASSERT_EQ(got.points.size(), 2U);
    EXPECT_EQ(got.points[0], Point3f(2.0F, 3.0F, 1.5F));
    EXPECT_EQ(got.rgb[0], (std::array<std::uint8_t, 3>{4, 5, 3}));
    EXPECT_EQ(got.rgb[1], (std::array<std::uint8_t, 3>{7, 8, 6}));

    // Big endian: one vertex x y z float, red green blue uchar.
    std::string body =
        "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
        "property float y\nproperty float z\nproperty uchar red\nproperty uchar "
        "green\nproperty uchar blue\nend_header\n";
    body += std::string("\x3f\x80\x00\x00", 4);  // 1.0
    body += std::string("\x40\x00\x00\x00", 4);  // 2.0
    body += std::string("\xc0\x40\x00\x00", 4);  // −3.0
    body += std::string("\x01\x02\x03", 3);
    const fs::path b = temp_path("big.ply");
    write_text(b, body);
    const ColoredPly big = read_ply_colored(b.string());
    ASSERT_EQ(big.points.size(), 1U);
    EXPECT_EQ(big.points[0], Point3f(1.0F, 2.0F, -3.0F));
    EXPECT_EQ(big.rgb[0], (std::array<std::uint8_t, 3>{1, 2, 3}));
}

TEST(PlyColorTest, MalformedFilesThrowNamingTheFile) {
    const fs::path p = temp_path("bad.ply");
    const auto expect_error = [&](const std::string& text, const std::string& fragment) {
        write_text(p, text);
        try {
            read_ply_colored(p.string());
            ADD_FAILURE() << "expected an exception for: " << text;
        } catch (const std::runtime_error& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(p.string()), std::string::npos) << what;
            EXPECT_NE(what.find(fragment), std::string::npos) << what;
        }
    };
    expect_error("not a ply\n", "expected a PLY file");
    expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "end_header");
    expect_error(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "end_header\n1 2\n",
        "x, y and z");
    expect_error(
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n1 2 3\n",
        "end of the file");
    expect_error(
        "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n123456789012",
        "truncated");
    EXPECT_THROW(read_ply_colored(temp_path("missing.ply").string()), std::runtime_error);
}

}  // namespace
}  // namespace recur3d::io
