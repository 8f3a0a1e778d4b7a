// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a 3DTK .pose file (translation, then Euler angles in degrees).
#include "io/scan3d.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    recur3d::fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = recur3d::fuzz::write_scratch("scan000.pose", data, size);
    recur3d::fuzz::expect_clean([&] { recur3d::io::read_scan3d_pose(path); });
    return 0;
}
