// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/radix_sort.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace recur3d {
namespace {

// The order of a stable sort of the indices by key, computed the plain way.
std::vector<std::uint32_t> reference(const std::vector<std::uint64_t>& keys) {
    std::vector<std::uint32_t> order(keys.size());
    std::iota(order.begin(), order.end(), 0U);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
    return order;
}

TEST(RadixSort, MatchesStableSortOnNarrowAndWideKeys) {
    std::mt19937_64 rng(7);
    for (const std::uint64_t span : {std::uint64_t{1}, std::uint64_t{37}, std::uint64_t{1} << 20,
                                     std::uint64_t{1} << 45, ~std::uint64_t{0}}) {
        std::vector<std::uint64_t> keys(5000);
        const std::uint64_t base = span == ~std::uint64_t{0} ? 0 : 123456789;
        for (auto& k : keys) k = base + (span == ~std::uint64_t{0} ? rng() : rng() % span);
        EXPECT_EQ(order_by_key(keys), reference(keys)) << "key span " << span;
    }
}

TEST(RadixSort, EmptyAndSingle) {
    EXPECT_TRUE(order_by_key({}).empty());
    const std::vector<std::uint64_t> one{42};
    EXPECT_EQ(order_by_key(one), std::vector<std::uint32_t>{0});
}

}  // namespace
}  // namespace recur3d
