// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/png.hpp"

#include <zlib.h>

#include <stdexcept>
#include <string_view>
#include <vector>

#include "io/reader_util.hpp"

namespace recur3d::io {
namespace {

void append_u32_be(std::string& out, std::uint32_t v) {
    out += static_cast<char>((v >> 24) & 0xFF);
    out += static_cast<char>((v >> 16) & 0xFF);
    out += static_cast<char>((v >> 8) & 0xFF);
    out += static_cast<char>(v & 0xFF);
}

// Length, type, data, then the CRC-32 of type and data (PNG spec, 5.3).
void append_chunk(std::string& out, std::string_view type, std::string_view data) {
    append_u32_be(out, static_cast<std::uint32_t>(data.size()));
    const std::size_t start = out.size();
    out += type;
    out += data;
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(out.data() + start),
                static_cast<uInt>(out.size() - start));
    append_u32_be(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

void write_png(const std::string& path,
               std::size_t width,
               std::size_t height,
               std::span<const std::uint8_t> rgb) {
    // PNG allows 2^31−1 per side; the raw buffer must also fit zlib's 32-bit lengths.
    constexpr std::size_t kMaxSide = 0x7FFFFFFF;
    if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide)
        throw std::runtime_error(
            path + ": expected an image of at least 1×1 pixels (at most 2^31−1 " +
            "per side), found " + std::to_string(width) + "×" + std::to_string(height));
    if (rgb.size() / 3 / width != height || rgb.size() != 3 * width * height)
        throw std::runtime_error(path + ": expected " + std::to_string(3 * width * height) +
                                 " RGB bytes for " + std::to_string(width) + "×" +
                                 std::to_string(height) + " pixels, found " +
                                 std::to_string(rgb.size()));
    const std::size_t row = 3 * width;
    const std::size_t raw_size = (row + 1) * height;
    if (raw_size > 0xFFFFFFFFu)
        throw std::runtime_error(path + ": image of " + std::to_string(raw_size) +
                                 " bytes is too large for one zlib stream");
    std::vector<Bytef> raw(raw_size);
    for (std::size_t y = 0; y < height; ++y) {
        raw[y * (row + 1)] = 0;  // filter type 0 (None)
        std::copy_n(rgb.begin() + static_cast<std::ptrdiff_t>(y * row), row,
                    raw.begin() + static_cast<std::ptrdiff_t>(y * (row + 1) + 1));
    }
    uLongf packed_size = compressBound(static_cast<uLong>(raw_size));
    std::vector<Bytef> packed(packed_size);
    const int status =
        compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw_size), 6);
    if (status != Z_OK)
        throw std::runtime_error(path + ": zlib compress2 failed with status " +
                                 std::to_string(status));

    std::string ihdr;
    append_u32_be(ihdr, static_cast<std::uint32_t>(width));
    append_u32_be(ihdr, static_cast<std::uint32_t>(height));
    ihdr += '\x08';  // bit depth
    ihdr += '\x02';  // colour type: truecolour
    ihdr += '\x00';  // compression: deflate
    ihdr += '\x00';  // filter method 0
    ihdr += '\x00';  // no interlace

    std::string out("\x89PNG\r\n\x1a\n", 8);
    out.reserve(8 + 25 + 12 + packed_size + 12);
    append_chunk(out, "IHDR", ihdr);
    append_chunk(out, "IDAT",
                 std::string_view(reinterpret_cast<const char*>(packed.data()), packed_size));
    append_chunk(out, "IEND", {});
    write_file_atomic(path, out);
}

}  // namespace recur3d::io
