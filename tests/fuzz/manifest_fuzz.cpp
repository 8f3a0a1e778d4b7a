// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the input as a data set manifest (YAML). Only the manifest is parsed: the scan
// files it names are not opened (their readers have their own targets).
#include "io/manifest.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    recur3d::fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = recur3d::fuzz::write_scratch("manifest.yaml", data, size);
    recur3d::fuzz::expect_clean([&] {
        const recur3d::io::Manifest m = recur3d::io::read_manifest(path);
        // Every entry is checked when parsed: its settings must pass validation again.
        for (const auto& s : m.scans) s.config.validate();
    });
    return 0;
}
