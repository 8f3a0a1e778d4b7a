// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/random.hpp"

#include <algorithm>
#include <numeric>

namespace recur3d::pipeline {

std::vector<std::uint32_t> draw_candidate_sequence(std::uint64_t seed,
                                                   std::uint32_t n,
                                                   std::uint32_t count) {
    count = std::min(count, n);
    std::vector<std::uint32_t> all(n);
    std::iota(all.begin(), all.end(), 0U);
    SplitMix64 rng(seed);
    for (std::uint32_t i = 0; i < count; ++i) {
        const auto j = i + static_cast<std::uint32_t>(rng.below(n - i));
        std::swap(all[i], all[j]);
    }
    all.resize(count);
    return all;
}

}  // namespace recur3d::pipeline
