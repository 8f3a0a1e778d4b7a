// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/png.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
    const auto dir = fs::temp_directory_path() / ("recur3d_png_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

std::uint32_t be32(const std::string& s, std::size_t at) {
    return (std::uint32_t(std::uint8_t(s[at])) << 24) |
           (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

struct Chunk {
    std::string type;
    std::string data;
};

// An independent minimal PNG parser: signature, then length / type / data / CRC chunks.
std::vector<Chunk> parse_chunks(const std::string& file) {
    const std::string signature("\x89PNG\r\n\x1a\n", 8);
    EXPECT_EQ(file.substr(0, 8), signature);
    std::vector<Chunk> chunks;
    std::size_t pos = 8;
    while (pos + 12 <= file.size()) {
        const std::uint32_t length = be32(file, pos);
        Chunk c{file.substr(pos + 4, 4), file.substr(pos + 8, length)};
        const std::uint32_t stored = be32(file, pos + 8 + length);
        const uLong crc = crc32(crc32(0L, Z_NULL, 0),
                                reinterpret_cast<const Bytef*>(file.data() + pos + 4), length + 4);
        EXPECT_EQ(stored, static_cast<std::uint32_t>(crc)) << "CRC of chunk " << c.type;
        chunks.push_back(c);
        pos += 12 + length;
    }
    EXPECT_EQ(pos, file.size());
    return chunks;
}

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(PngTest, WriteThenParseGivesTheSamePixels) {
    const std::size_t w = 7, h = 5;
    std::vector<std::uint8_t> rgb(3 * w * h);
    for (std::size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = static_cast<std::uint8_t>((i * 37 + 11) % 256);
    const fs::path path = temp_path("pixels.png");
    write_png(path.string(), w, h, rgb);
    EXPECT_FALSE(fs::exists(path.string() + ".tmp"));

    const std::vector<Chunk> chunks = parse_chunks(read_all(path));
    ASSERT_GE(chunks.size(), 3U);
    EXPECT_EQ(chunks.front().type, "IHDR");
    EXPECT_EQ(chunks.back().type, "IEND");
    EXPECT_TRUE(chunks.back().data.empty());
    const std::string& ihdr = chunks.front().data;
    ASSERT_EQ(ihdr.size(), 13U);
    EXPECT_EQ(be32(ihdr, 0), w);
    EXPECT_EQ(be32(ihdr, 4), h);
    EXPECT_EQ(ihdr[8], 8);   // bit depth
    EXPECT_EQ(ihdr[9], 2);   // truecolour
    EXPECT_EQ(ihdr[10], 0);  // deflate
    EXPECT_EQ(ihdr[11], 0);  // filter method
    EXPECT_EQ(ihdr[12], 0);  // no interlace

    std::string idat;
    for (const Chunk& c : chunks)
        if (c.type == "IDAT") idat += c.data;
    std::vector<Bytef> raw((3 * w + 1) * h);
    uLongf raw_size = static_cast<uLongf>(raw.size());
    ASSERT_EQ(uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(idat.data()),
                         static_cast<uLong>(idat.size())),
              Z_OK);
    ASSERT_EQ(raw_size, raw.size());
    for (std::size_t y = 0; y < h; ++y) {
        EXPECT_EQ(raw[y * (3 * w + 1)], 0) << "filter byte of row " << y;
        for (std::size_t x = 0; x < 3 * w; ++x)
            ASSERT_EQ(raw[y * (3 * w + 1) + 1 + x], rgb[y * 3 * w + x])
                << "row " << y << " byte " << x;
    }
}

TEST(PngTest, OnePixelAndOverwrite) {
    const fs::path path = temp_path("one.png");
    write_png(path.string(), 1, 1, std::vector<std::uint8_t>{1, 2, 3});
    write_png(path.string(), 1, 1, std::vector<std::uint8_t>{250, 0, 9});  // replaces it
    const auto chunks = parse_chunks(read_all(path));
    std::string idat;
    for (const Chunk& c : chunks)
        if (c.type == "IDAT") idat += c.data;
    Bytef raw[4];
    uLongf n = 4;
    ASSERT_EQ(uncompress(raw, &n, reinterpret_cast<const Bytef*>(idat.data()),
                         static_cast<uLong>(idat.size())),
              Z_OK);
    EXPECT_EQ(n, 4U);
    EXPECT_EQ(raw[1], 250);
    EXPECT_EQ(raw[2], 0);
    EXPECT_EQ(raw[3], 9);
}

TEST(PngTest, BadInputThrowsNamingTheFile) {
    const fs::path path = temp_path("bad.png");
    try {
        write_png(path.string(), 2, 2, std::vector<std::uint8_t>(11));
        FAIL() << "expected an exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("12"), std::string::npos);
    }
    EXPECT_THROW(write_png(path.string(), 0, 3, std::vector<std::uint8_t>{}), std::runtime_error);
    EXPECT_THROW(write_png((temp_path("no_such_dir") / "x" / "y.png").string(), 1, 1,
                           std::vector<std::uint8_t>{1, 2, 3}),
                 std::runtime_error);
    EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace recur3d::io
