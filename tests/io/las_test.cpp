// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// LAS files laid out by hand, field after field in the order of the ASPRS LAS 1.4 R15
// specification (Table 3, public header block; Table 9 point format 1; Table 14 point format 6),
// so that the reader's byte offsets are checked against the sequence the specification fixes.
#include "io/las.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

/// Appends little-endian fields.
struct Bytes {
    std::string b;
    template <class T>
    Bytes& add(T v) {
        char buf[sizeof(T)];
        std::memcpy(buf, &v, sizeof v);
        b.append(buf, sizeof v);
        return *this;
    }
    Bytes& text(const std::string& s, std::size_t width) {
        std::string f = s;
        f.resize(width, '\0');
        b += f;
        return *this;
    }
};

/// The public header up to and including the min/max block (LAS 1.0–1.4 share it: 227 bytes).
Bytes header(std::uint8_t minor,
             std::uint16_t header_size,
             std::uint32_t point_offset,
             std::uint32_t vlrs,
             std::uint8_t format,
             std::uint16_t record_length,
             std::uint32_t legacy_count,
             const double scale[3],
             const double offset[3]) {
    Bytes h;
    h.text("LASF", 4);
    h.add<std::uint16_t>(0);  // file source ID
    h.add<std::uint16_t>(0);  // global encoding
    h.text("", 16);           // project ID (GUID)
    h.add<std::uint8_t>(1).add<std::uint8_t>(minor);
    h.text("hand", 32).text("las_test", 32);
    h.add<std::uint16_t>(1).add<std::uint16_t>(2026);  // creation day, year
    h.add<std::uint16_t>(header_size).add<std::uint32_t>(point_offset).add<std::uint32_t>(vlrs);
    h.add<std::uint8_t>(format).add<std::uint16_t>(record_length);
    h.add<std::uint32_t>(legacy_count);
    for (int i = 0; i < 5; ++i) h.add<std::uint32_t>(i == 0 ? legacy_count : 0);
    for (int a = 0; a < 3; ++a) h.add<double>(scale[a]);
    for (int a = 0; a < 3; ++a) h.add<double>(offset[a]);
    for (int i = 0; i < 6; ++i) h.add<double>(0.0);  // max x, min x, ... (not used by readers)
    return h;
}

class LasTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("recur3d_las_test_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string write(const std::string& name, const std::string& bytes) const {
        const std::string p = (dir_ / name).string();
        std::ofstream(p, std::ios::binary) << bytes;
        return p;
    }
    fs::path dir_;
};

const double kScale[3] = {0.01, 0.01, 0.001};
const double kOffset[3] = {100.0, 200.0, 10.0};
const std::int32_t kXyz[3][3] = {{150, -20, 500}, {0, 0, 0}, {-1000, 2500, -10000}};

Eigen::Vector3d expected(int i) {
    return {kXyz[i][0] * 0.01 + 100.0, kXyz[i][1] * 0.01 + 200.0, kXyz[i][2] * 0.001 + 10.0};
}

TEST_F(LasTest, Las12Format1WithAVlr) {
    // One VLR (54-byte header + 10 bytes) between header and points: the offset must be used.
    const std::uint32_t offset = 227 + 54 + 10;
    Bytes f = header(2, 227, offset, 1, 1, 28, 3, kScale, kOffset);
    ASSERT_EQ(f.b.size(), 227u);
    f.add<std::uint16_t>(0).text("hand", 16).add<std::uint16_t>(1).add<std::uint16_t>(10);
    f.text("a VLR", 32).text("0123456789", 10);
    ASSERT_EQ(f.b.size(), offset);
    for (const auto& p : kXyz) {
        f.add<std::int32_t>(p[0]).add<std::int32_t>(p[1]).add<std::int32_t>(p[2]);
        f.add<std::uint16_t>(77);                      // intensity
        f.add<std::uint8_t>(0x09);                     // return 1 of 1
        f.add<std::uint8_t>(2).add<std::int8_t>(0);    // classification, scan angle rank
        f.add<std::uint8_t>(0).add<std::uint16_t>(0);  // user data, point source ID
        f.add<double>(12345.5);                        // GPS time
    }
    ASSERT_EQ(f.b.size(), offset + 3u * 28u);
    const RawScan raw = read_las_raw(write("a.las", f.b), InputConfig{});
    ASSERT_EQ(raw.points.size(), 3u);
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(raw.points[static_cast<std::size_t>(i)], expected(i)) << i;
}

TEST_F(LasTest, Las14Format6With64BitCountAndExtraBytes) {
    Bytes f = header(4, 375, 375, 0, 6, 34, 0, kScale, kOffset);  // 4 extra bytes per record
    f.add<std::uint64_t>(0);                                      // start of waveform data
    f.add<std::uint64_t>(0).add<std::uint32_t>(0);                // first EVLR, EVLR count
    f.add<std::uint64_t>(3);                                      // number of point records
    for (int i = 0; i < 15; ++i) f.add<std::uint64_t>(i == 0 ? 3 : 0);
    ASSERT_EQ(f.b.size(), 375u);
    for (const auto& p : kXyz) {
        f.add<std::int32_t>(p[0]).add<std::int32_t>(p[1]).add<std::int32_t>(p[2]);
        f.add<std::uint16_t>(5).add<std::uint8_t>(0x11).add<std::uint8_t>(0);  // returns, flags
        f.add<std::uint8_t>(2).add<std::uint8_t>(0).add<std::int16_t>(0);      // class, user, angle
        f.add<std::uint16_t>(0).add<double>(1.0);                              // source, GPS
        f.add<std::uint32_t>(0xDEADBEEF);                                      // extra bytes
    }
    const Scan s = read_las(write("b.las", f.b), InputConfig{});
    ASSERT_EQ(s.points.size(), 3u);
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(s.points[static_cast<std::size_t>(i)], expected(i).cast<float>()) << i;
}

TEST_F(LasTest, WrittenFileIsLas12Format0AndReadsBack) {
    PointCloud pts = {Point3f(1.25f, -3.5f, 0.125f), Point3f(500.0001f, 2.0f, -7.0f),
                      Point3f(-12.3456f, 0.0f, 99.9f)};
    const std::string p = (dir_ / "w.las").string();
    write_las(p, pts);
    std::ifstream in(p, std::ios::binary);
    const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_EQ(b.size(), 227u + 3u * 20u);
    EXPECT_EQ(b.substr(0, 4), "LASF");
    EXPECT_EQ(b[24], 1);
    EXPECT_EQ(b[25], 2);
    std::uint16_t header_size = 0, record = 0;
    std::uint32_t offset = 0, count = 0;
    std::memcpy(&header_size, b.data() + 94, 2);
    std::memcpy(&offset, b.data() + 96, 4);
    std::memcpy(&record, b.data() + 105, 2);
    std::memcpy(&count, b.data() + 107, 4);
    EXPECT_EQ(header_size, 227);
    EXPECT_EQ(offset, 227u);
    EXPECT_EQ(b[104], 0) << "point format 0";
    EXPECT_EQ(record, 20);
    EXPECT_EQ(count, 3u);
    const RawScan back = read_las_raw(p, InputConfig{});
    ASSERT_EQ(back.points.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i)
        EXPECT_LE((back.points[i] - pts[i].cast<double>()).cwiseAbs().maxCoeff(), 0.5e-4 + 1e-9)
            << i;
}

TEST_F(LasTest, MalformedFilesAreRefusedWithTheReason) {
    const auto error = [&](const std::string& bytes) {
        try {
            (void)read_las_raw(write("bad.las", bytes), InputConfig{});
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no exception");
    };
    const auto has = [](const std::string& text, const std::string& part) {
        return text.find(part) != std::string::npos;
    };
    // 1,000,000 points declared, one record present.
    Bytes short_file = header(2, 227, 227, 0, 0, 20, 1000000, kScale, kOffset);
    short_file.text("", 20);
    std::string e = error(short_file.b);
    EXPECT_TRUE(has(e, "bad.las") && has(e, "declares 1000000 points")) << e;
    Bytes laz = header(2, 227, 227, 0, 0x80 | 3, 34, 0, kScale, kOffset);
    EXPECT_TRUE(has(error(laz.b), "LAZ")) << error(laz.b);
    Bytes format4 = header(3, 227, 227, 0, 4, 57, 0, kScale, kOffset);
    EXPECT_TRUE(has(error(format4.b), "format 4 is not supported")) << error(format4.b);
    Bytes small_record = header(2, 227, 227, 0, 3, 20, 0, kScale, kOffset);
    EXPECT_TRUE(has(error(small_record.b), "below the 34 bytes")) << error(small_record.b);
    const double zero[3] = {0.01, 0.0, 0.01};
    Bytes zero_scale = header(2, 227, 227, 0, 0, 20, 0, zero, kOffset);
    EXPECT_TRUE(has(error(zero_scale.b), "axis y")) << error(zero_scale.b);
    EXPECT_TRUE(has(error("LASF"), "not a LAS file")) << error("LASF");
    Bytes v14 = header(4, 227, 227, 0, 6, 30, 0, kScale, kOffset);
    EXPECT_TRUE(has(error(v14.b), "expected >= 375")) << error(v14.b);
}

}  // namespace
}  // namespace recur3d::io
