// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace recur3d::io {

/// Writes an 8-bit RGB PNG (colour type 2, no interlace, filter 0 on every row, one zlib IDAT)
/// of width × height pixels from row-major rgb (3·width·height bytes, top row first); written to
/// PATH.tmp, then renamed. Throws std::runtime_error naming the file on a size mismatch, an
/// empty or oversized image, or a failed compression or write.
void write_png(const std::string& path,
               std::size_t width,
               std::size_t height,
               std::span<const std::uint8_t> rgb);

}  // namespace recur3d::io
