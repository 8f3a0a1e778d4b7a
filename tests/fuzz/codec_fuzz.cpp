// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: the compact file's decoders on their own, with the parameters a file's header
// gives them drawn from the first bytes and the rest as the coded stream: decode_cells (a band
// of the residual), decode_instances (a scan's instances) and decode_alphabet (the word points).
// Whatever the stream, they decode at most what it can hold and throw std::runtime_error when it
// is inconsistent; counts a header states are never allocated up front.
#include <fuzzer/FuzzedDataProvider.h>
#include <tbb/global_control.h>

#include <vector>

#include "codec/instance_coder.hpp"
#include "codec/spherical_coder.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace recur3d;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    FuzzedDataProvider in(data, size);
    const int which = in.ConsumeIntegralInRange(0, 2);
    // α and the factors within what compress itself chooses (io::parse_r3d checks a file's).
    const double alpha = in.ConsumeFloatingPointInRange(1e-4, 0.1);
    const double angle_factor = in.ConsumeFloatingPointInRange(0.4, 1.2);
    const double range_factor = in.ConsumeFloatingPointInRange(0.75, 4.0);
    const auto count = in.ConsumeIntegralInRange<std::uint32_t>(0, 1U << 20);
    const std::vector<std::uint8_t> stream = in.ConsumeRemainingBytes<std::uint8_t>();
    fuzz::expect_clean([&] {
        if (which == 0) {
            const codec::SphericalGrid grid = codec::make_grid(alpha, angle_factor, range_factor);
            codec::decode_cells(stream, grid, count);
        } else if (which == 1) {
            codec::ScanFrame frame;
            frame.alpha_rad = alpha;
            frame.sigma_factor = range_factor * alpha;
            codec::InstanceQuantization q;
            q.position_factor = angle_factor / 1.2;
            q.rotation_factor = range_factor / 4.0;
            const std::uint32_t words = 1 + count % 4096;
            codec::decode_instances(stream, count, words, 0.1, frame, q);
        } else {
            codec::decode_alphabet(stream, count);
        }
    });
    return 0;
}
