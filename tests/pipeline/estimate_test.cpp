// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The pre-run estimate of a streamed compress (pipeline/estimate.hpp): what grows with the
// number of scans, and the refusal above --max-memory.
#include "pipeline/estimate.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "io/memory_limit.hpp"

namespace recur3d::pipeline {
namespace {

constexpr std::size_t kPointsPerScan = 100000;

std::int64_t growth(std::size_t from_scans, std::size_t to_scans, bool cross_scan) {
    const auto a = estimate_streaming(from_scans, kPointsPerScan, 4, 2, cross_scan).peak_bytes;
    const auto b = estimate_streaming(to_scans, kPointsPerScan, 4, 2, cross_scan).peak_bytes;
    return static_cast<std::int64_t>(b) - static_cast<std::int64_t>(a);
}

// Without the cross-scan test only the coded file grows with the scans (0.5 B a point); with it
// every data point also costs its share of the decoded index (20 B). 75 more scans of 10^5
// points: 3.75 MB, against 153.75 MB. The window (4 in flight + 1) is the same at both sizes.
TEST(Estimate, StreamedMemoryGrowsWithTheScansOnlyThroughWhatIsKept) {
    EXPECT_NEAR(static_cast<double>(growth(25, 100, false)), 75.0 * 1e5 * 0.5, 2.0);
    EXPECT_NEAR(static_cast<double>(growth(25, 100, true)), 75.0 * 1e5 * 20.5, 2.0);
    // A scan fewer than the window: the window holds every scan.
    const auto two = estimate_streaming(2, kPointsPerScan, 4, 1, false);
    const auto one = estimate_streaming(1, kPointsPerScan, 4, 1, false);
    EXPECT_GT(two.peak_bytes, one.peak_bytes + 100 * kPointsPerScan - 1);
    // Without the cross-scan test it is faster (the index is neither built nor searched).
    EXPECT_LT(estimate_streaming(31, kPointsPerScan, 4, 2, false).seconds,
              estimate_streaming(31, kPointsPerScan, 4, 2, true).seconds);
}

TEST(Estimate, AboveTheLimitTheRunIsRefusedNamingTheInputAndTheRemedy) {
    const std::uint64_t before = io::memory_limit();
    const RunEstimate e = estimate_streaming(1000, kPointsPerScan, 4, 2, true);
    io::set_memory_limit(e.peak_bytes - 1);
    try {
        check_estimate(e, "compress", "big.h5", "set run.scans_in_flight lower");
        ADD_FAILURE() << "no refusal";
    } catch (const io::MemoryLimitError& err) {
        const std::string m = err.what();
        EXPECT_NE(m.find("big.h5"), std::string::npos) << m;
        EXPECT_NE(m.find("--max-memory"), std::string::npos) << m;
        EXPECT_NE(m.find("set run.scans_in_flight lower"), std::string::npos) << m;
    }
    io::set_memory_limit(e.peak_bytes);
    EXPECT_NO_THROW(check_estimate(e, "compress", "big.h5", "remedy"));
    io::set_memory_limit(before);
}

}  // namespace
}  // namespace recur3d::pipeline
