// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

namespace recur3d::pipeline {

/// splitmix64: a small, fully specified generator, so a seed gives the same draws on every
/// platform and standard library (std::uniform_int_distribution does not promise that).
class SplitMix64 {
public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, bound), bound > 0, without modulo bias (rejection).
    std::uint64_t below(std::uint64_t bound) {
        const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % bound);
        std::uint64_t x = next();
        while (x >= limit) x = next();
        return x % bound;
    }
    std::uint64_t state() const { return state_; }

private:
    std::uint64_t state_;
};

/// The order in which learning tries features as candidate words: the first `count` entries
/// of a seeded Fisher–Yates shuffle of 0..n−1 (each feature at most once). Drawn in the driver,
/// never inside parallel code, so the learned alphabet does not depend on the thread count.
std::vector<std::uint32_t> draw_candidate_sequence(std::uint64_t seed,
                                                   std::uint32_t n,
                                                   std::uint32_t count);

}  // namespace recur3d::pipeline
