// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/progress.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace recur3d::pipeline {
namespace {

// A synthetic learning run: candidate k takes cost(k) seconds; the trace holds every candidate.
template <class Cost>
std::vector<WorkSample> trace_of(std::size_t n, Cost cost) {
    std::vector<WorkSample> t{{0.0, 0}};
    for (std::size_t k = 0; k < n; ++k) t.push_back({t.back().seconds + cost(k), k + 1});
    return t;
}

double seconds_left(const std::vector<WorkSample>& full, std::size_t done) {
    return full.back().seconds - full[done].seconds;
}

TEST(ProgressTest, RemainingWorkFollowsTheRecentRateOnceMeaningful) {
    constexpr std::size_t kTotal = 200;
    // As on 3DTK: the first 20 % of the candidates cost 0.4 s each, the rest 0.05 s.
    const auto full = trace_of(kTotal, [](std::size_t k) { return k < 40 ? 0.4 : 0.05; });
    const auto at = [&](std::size_t done) {
        return remaining_work_s(std::span(full).first(done + 1), kTotal);
    };
    // Not before 10 % (16 s have passed at 19 candidates, under 30 s).
    EXPECT_FALSE(at(19).has_value());
    EXPECT_FALSE(remaining_work_s(std::span(full).first(1), kTotal).has_value());
    ASSERT_TRUE(at(20).has_value());
    // Half-way, the truth is 100 × 0.05 = 5 s; the mean since the start says 100 × 0.2 = 20 s.
    const double truth = seconds_left(full, 100);
    EXPECT_NEAR(truth, 5.0, 1e-9);
    ASSERT_TRUE(at(100).has_value());
    EXPECT_NEAR(*at(100), truth, 1e-9);
    const double mean_since_start = 100.0 * full[100].seconds / 100.0;
    EXPECT_GT(mean_since_start, 3.0 * truth);
    // Right after the drop it still remembers the slow part, but less than the mean does.
    // (the last 10 % = 20 candidates, half of them slow: 150 × 0.225 s = 33.75 s against the
    // mean's 150 × 16.5 / 50 = 49.5 s)
    EXPECT_NEAR(*at(50), 33.75, 1e-9);
    EXPECT_LT(*at(50), 0.75 * 150.0 * full[50].seconds / 50.0);
    EXPECT_EQ(*at(kTotal), 0.0);
}

TEST(ProgressTest, RemainingWorkAtAConstantRateIsExactAndStartsAfterThirtySeconds) {
    constexpr std::size_t kTotal = 10000;
    const auto full = trace_of(kTotal, [](std::size_t) { return 0.5; });
    // 10 % would take 500 s; the estimate starts at 30 s (60 candidates) instead.
    EXPECT_FALSE(remaining_work_s(std::span(full).first(60), kTotal).has_value());
    const auto e = remaining_work_s(std::span(full).first(61), kTotal);
    ASSERT_TRUE(e.has_value());
    EXPECT_NEAR(*e, 0.5 * (kTotal - 60), 1e-6);
    // The window is the last minute: a slow start long ago does not count.
    auto slow_start = trace_of(kTotal, [](std::size_t k) { return k < 100 ? 5.0 : 0.5; });
    const auto late = remaining_work_s(std::span(slow_start).first(2001), kTotal);
    ASSERT_TRUE(late.has_value());
    EXPECT_NEAR(*late, 0.5 * (kTotal - 2000), 1e-6);
    // A stalled trace (no units in the window) gives no estimate rather than a division by 0.
    const std::vector<WorkSample> stalled{{0.0, 0}, {40.0, 0}};
    EXPECT_FALSE(remaining_work_s(stalled, 10).has_value());
}

}  // namespace
}  // namespace recur3d::pipeline
