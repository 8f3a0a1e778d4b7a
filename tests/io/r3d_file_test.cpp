// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/r3d_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

namespace recur3d::io {
namespace {

R3dFile sample_file() {
    R3dFile f;
    f.writer = "recur3d test";
    f.config_yaml = "codec:\n  target_inliers: 0.95\n";
    for (int s = 0; s < 2; ++s) {
        R3dScan scan;
        scan.name = "scan" + std::to_string(s);
        scan.T_world_sensor.translation() = Eigen::Vector3d(s, 2.0 * s, 0.5);
        if (s == 1) scan.T_world_sensor.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
        scan.alpha_rad = 0.01 + 0.001 * s;
        scan.sigma_factor = 0.005;
        scan.points = 1000 + static_cast<std::uint64_t>(s);
        f.scans.push_back(scan);
        f.instances.push_back(
            {static_cast<std::uint32_t>(3 + s), std::vector<std::uint8_t>(20 + s, 7)});
        codec::ResidualScan r;
        r.grid = codec::make_grid(scan.alpha_rad, 0.5, 1.5);
        r.bands.push_back({100, std::vector<std::uint8_t>(50, static_cast<std::uint8_t>(s))});
        r.bands.push_back({40, std::vector<std::uint8_t>(9, 3)});
        f.residual.push_back(r);
    }
    f.alphabet.words = 2;
    f.alphabet.bytes = {1, 2, 3, 4, 5};
    f.alphabet.hash = content_hash(f.alphabet.bytes);
    return f;
}

void expect_same(const R3dFile& a, const R3dFile& b) {
    EXPECT_EQ(a.writer, b.writer);
    EXPECT_EQ(a.config_yaml, b.config_yaml);
    ASSERT_EQ(a.scans.size(), b.scans.size());
    for (std::size_t s = 0; s < a.scans.size(); ++s) {
        EXPECT_EQ(a.scans[s].name, b.scans[s].name);
        EXPECT_TRUE(a.scans[s].T_world_sensor.matrix() == b.scans[s].T_world_sensor.matrix());
        EXPECT_EQ(a.scans[s].alpha_rad, b.scans[s].alpha_rad);
        EXPECT_EQ(a.scans[s].sigma_factor, b.scans[s].sigma_factor);
        EXPECT_EQ(a.scans[s].points, b.scans[s].points);
        EXPECT_EQ(a.instances[s].count, b.instances[s].count);
        EXPECT_EQ(a.instances[s].bytes, b.instances[s].bytes);
        EXPECT_EQ(a.residual[s].grid.azimuth_step_rad, b.residual[s].grid.azimuth_step_rad);
        EXPECT_EQ(a.residual[s].grid.log_range_step, b.residual[s].grid.log_range_step);
        ASSERT_EQ(a.residual[s].bands.size(), b.residual[s].bands.size());
        for (std::size_t k = 0; k < a.residual[s].bands.size(); ++k) {
            EXPECT_EQ(a.residual[s].bands[k].cells, b.residual[s].bands[k].cells);
            EXPECT_EQ(a.residual[s].bands[k].bytes, b.residual[s].bands[k].bytes);
        }
    }
    EXPECT_EQ(a.alphabet.words, b.alphabet.words);
    EXPECT_EQ(a.alphabet.bytes, b.alphabet.bytes);
    EXPECT_EQ(a.alphabet.hash, b.alphabet.hash);
    EXPECT_EQ(a.quantization.position_factor, b.quantization.position_factor);
}

TEST(R3dFile, RoundTripsEveryField) {
    const R3dFile f = sample_file();
    std::vector<R3dSection> sizes;
    const auto bytes = serialize_r3d(f, &sizes);
    ASSERT_EQ(sizes.size(), 5U);
    std::uint64_t total = 12;
    for (const auto& s : sizes) total += s.bytes;
    EXPECT_EQ(total, bytes.size());  // the sections and the header are the whole file
    std::vector<R3dSection> read_sizes;
    expect_same(f, parse_r3d(bytes, "mem", &read_sizes));
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        EXPECT_EQ(sizes[i].tag, read_sizes[i].tag);
        EXPECT_EQ(sizes[i].bytes, read_sizes[i].bytes);
    }
}

TEST(R3dFile, WritesViaATemporaryFileAndReadsBack) {
    const auto dir = std::filesystem::temp_directory_path() / "r3d_file_test";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "a.r3d").string();
    const std::uint64_t n = write_r3d(path, sample_file());
    EXPECT_EQ(n, std::filesystem::file_size(path));
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    expect_same(sample_file(), read_r3d(path));
    const std::string apath = (dir / "a.r3a").string();
    write_r3a(apath, sample_file().alphabet);
    EXPECT_EQ(read_r3a(apath).bytes, sample_file().alphabet.bytes);
    std::filesystem::remove_all(dir);
}

std::string error_of(const std::vector<std::uint8_t>& bytes) {
    try {
        parse_r3d(bytes, "f.r3d");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

// One flipped byte anywhere gives an error that names the part it is in.
TEST(R3dFile, AFlippedByteNamesItsSection) {
    std::vector<R3dSection> sizes;
    const auto bytes = serialize_r3d(sample_file(), &sizes);
    std::mt19937 rng(1);
    std::size_t begin = 12;
    for (const auto& s : sizes) {
        for (int trial = 0; trial < 20; ++trial) {
            auto bad = bytes;
            const std::size_t at = begin + rng() % s.bytes;
            bad[at] ^= static_cast<std::uint8_t>(1 + rng() % 255);
            const std::string e = error_of(bad);
            ASSERT_FALSE(e.empty()) << "byte " << at;
            EXPECT_NE(e.find("f.r3d"), std::string::npos) << e;
            // A byte of the section's own header may also corrupt its tag or length: the message
            // then names the section as read, or says the file is truncated.
            if (at >= begin + 16) {
                EXPECT_NE(e.find(s.tag), std::string::npos) << e;
            }
        }
        begin += s.bytes;
    }
    for (std::size_t at = 0; at < 12; ++at) {
        auto bad = bytes;
        bad[at] ^= 0x40;
        EXPECT_NE(error_of(bad).find("header"), std::string::npos) << at;
    }
}

TEST(R3dFile, TruncatedAndNewerFilesAreRefused) {
    const auto bytes = serialize_r3d(sample_file());
    for (std::size_t n :
         {std::size_t{0}, std::size_t{5}, std::size_t{12}, std::size_t{30}, bytes.size() - 1}) {
        const std::vector<std::uint8_t> cut(bytes.begin(),
                                            bytes.begin() + static_cast<std::ptrdiff_t>(n));
        const std::string e = error_of(cut);
        EXPECT_NE(e.find("truncated"), std::string::npos) << n << ": " << e;
    }
    // Version 2 with a valid header CRC (computed here bit by bit): refused as newer.
    R3dFile f = sample_file();
    auto good = serialize_r3d(f);
    good[4] = 2;
    // CRC-32 of the first 8 bytes, little-endian at 8..11 (zlib's polynomial).
    std::uint32_t crc = 0xFFFFFFFFU;
    for (int i = 0; i < 8; ++i) {
        crc ^= good[static_cast<std::size_t>(i)];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
    }
    crc ^= 0xFFFFFFFFU;
    for (int i = 0; i < 4; ++i)
        good[static_cast<std::size_t>(8 + i)] = static_cast<std::uint8_t>(crc >> (8 * i));
    const std::string e = error_of(good);
    EXPECT_NE(e.find("newer"), std::string::npos) << e;
}

}  // namespace
}  // namespace recur3d::io
