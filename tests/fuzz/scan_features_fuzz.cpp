// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: hostile coordinates through the stages. The input as a KITTI .bin (float32 x y z
// intensity records: any bit pattern, so 1e30, denormals and the like), read with a given α,
// then σ_i and the features of the scan (range image, interest points, the cover's grid,
// descriptors) as `features` and `learn` compute them.
#include <tbb/global_control.h>

#include "io/dataset_reader.hpp"
#include "stages/feature_extraction.hpp"
#include "stages/likelihood.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace recur3d;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    // Small scans only: a few thousand points are plenty to reach every branch.
    if (size > 16 * 4096) return 0;
    const std::string path = fuzz::write_scratch("scan.bin", data, size);
    fuzz::expect_clean([&] {
        io::InputConfig input;
        input.alpha_h_deg = 1.0;
        input.alpha_v_deg = 1.0;
        const Dataset d = io::read_dataset(path, input);
        compute_sigmas(d, LikelihoodConfig{});
        FeatureConfig features;
        features.delta_m = 0.5;
        extract_scan_features(d.scans.front(), 0, features);
    });
    return 0;
}
