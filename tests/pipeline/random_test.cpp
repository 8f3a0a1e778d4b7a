// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/random.hpp"

#include <gtest/gtest.h>

#include <set>

namespace recur3d::pipeline {
namespace {

TEST(Random, SplitMixMatchesReferenceValues) {
    // First outputs of splitmix64 seeded with 1234567, from the reference C code by S. Vigna.
    SplitMix64 rng(1234567);
    EXPECT_EQ(rng.next(), 6457827717110365317ULL);
    EXPECT_EQ(rng.next(), 3203168211198807973ULL);
}

TEST(Random, CandidateSequenceIsADistinctPrefixAndSeeded) {
    const auto a = draw_candidate_sequence(7, 1000, 500);
    ASSERT_EQ(a.size(), 500u);
    const std::set<std::uint32_t> distinct(a.begin(), a.end());
    EXPECT_EQ(distinct.size(), 500u);
    EXPECT_LT(*distinct.rbegin(), 1000u);
    EXPECT_EQ(a, draw_candidate_sequence(7, 1000, 500));
    EXPECT_NE(a, draw_candidate_sequence(8, 1000, 500));
    // A shorter draw is a prefix of a longer one: resuming needs only the count consumed.
    const auto b = draw_candidate_sequence(7, 1000, 100);
    EXPECT_TRUE(std::equal(b.begin(), b.end(), a.begin()));
    EXPECT_EQ(draw_candidate_sequence(7, 10, 50).size(), 10u);
    EXPECT_TRUE(draw_candidate_sequence(7, 0, 5).empty());
}

TEST(Random, BelowIsRoughlyUniform) {
    SplitMix64 rng(99);
    std::vector<int> counts(10, 0);
    for (int i = 0; i < 100000; ++i) ++counts[rng.below(10)];
    for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace recur3d::pipeline
