// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a 3DTK scanNNN.3d file (no pose file next to it), read as a data set
// (the reader, then finish_scan: the range gates, the duplicate filter and the α estimate).
#include "io/dataset_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    recur3d::fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = recur3d::fuzz::write_scratch("scan000.3d", data, size);
    recur3d::fuzz::expect_clean([&] { recur3d::io::read_dataset(path); });
    return 0;
}
