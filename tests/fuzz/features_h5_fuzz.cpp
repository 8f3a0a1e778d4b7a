// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a features file (recur3d.features, HDF5).
#include "io/features_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    recur3d::fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = recur3d::fuzz::write_scratch("features.h5", data, size);
    recur3d::fuzz::expect_clean([&] {
        recur3d::io::FeaturesFileInfo info;
        recur3d::io::read_features_h5(path, &info);
    });
    return 0;
}
