// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a compact file (.r3d): io::parse_r3d, then pipeline::decompress
// (codec::decode_alphabet, decode_instances and decode_cells behind it). The CRC-32s of the
// header and of every section are recomputed first, so that mutations reach the section parsers
// and the decoders instead of stopping at a CRC mismatch (which r3d_file_test covers).
#include <tbb/global_control.h>
#include <zlib.h>

#include <vector>

#include "io/r3d_file.hpp"
#include "pipeline/compact.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace recur3d;

namespace {

void put_crc(std::vector<std::uint8_t>& b, std::size_t at, std::size_t from, std::size_t n) {
    const auto crc = static_cast<std::uint32_t>(crc32(0L, b.data() + from, static_cast<uInt>(n)));
    for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = (crc >> (8 * i)) & 0xFF;
}

// The container layout of io/r3d_file.cpp: 12-byte header (CRC at 8 over bytes 0..7), then
// sections of tag, 8-byte length, CRC, payload.
void fix_crcs(std::vector<std::uint8_t>& b) {
    if (b.size() < 12) return;
    put_crc(b, 8, 0, 8);
    std::size_t at = 12;
    while (b.size() - at >= 16) {
        std::uint64_t length = 0;
        for (int i = 0; i < 8; ++i)
            length |= static_cast<std::uint64_t>(b[at + 4 + static_cast<std::size_t>(i)])
                      << (8 * i);
        if (length > b.size() - at - 16) return;
        put_crc(b, at + 12, at + 16, static_cast<std::size_t>(length));
        at += 16 + static_cast<std::size_t>(length);
    }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // One thread: a finding reproduces the same way every time.
    static tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    std::vector<std::uint8_t> bytes(data, data + size);
    fix_crcs(bytes);
    fuzz::expect_clean([&] {
        const io::R3dFile f = io::parse_r3d(bytes, "fuzz.r3d");
        pipeline::decompress(f);
    });
    return 0;
}
