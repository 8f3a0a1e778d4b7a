// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as an HDF5 data set (.h5), read as a data set (read_dataset_h5, then
// the config's range gates and α as read_dataset applies them). HDF5 itself parses the file;
// what is fuzzed is our reading of whatever structure it finds (shapes, types, attributes).
#include "io/dataset_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    recur3d::fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = recur3d::fuzz::write_scratch("data.h5", data, size);
    recur3d::fuzz::expect_clean([&] { recur3d::io::read_dataset(path); });
    return 0;
}
