// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/radix_sort.hpp"

#include <algorithm>

namespace recur3d {

std::vector<std::uint32_t> order_by_key(std::span<const std::uint64_t> keys) {
    const std::size_t n = keys.size();
    std::vector<std::uint32_t> order(n), next(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    if (n < 2) return order;
    const auto [lo, hi] = std::minmax_element(keys.begin(), keys.end());
    const std::uint64_t base = *lo, span = *hi - *lo;
    constexpr int kDigit = 11;
    constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
    std::vector<std::uint32_t> count(kBuckets);
    for (int shift = 0; shift < 64 && (span >> shift) != 0; shift += kDigit) {
        std::fill(count.begin(), count.end(), 0U);
        for (std::size_t i = 0; i < n; ++i) ++count[((keys[i] - base) >> shift) & (kBuckets - 1)];
        std::uint32_t sum = 0;
        for (auto& c : count) {
            const std::uint32_t here = c;
            c = sum;
            sum += here;
        }
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t j = order[i];
            next[count[((keys[j] - base) >> shift) & (kBuckets - 1)]++] = j;
        }
        order.swap(next);
    }
    return order;
}

}  // namespace recur3d
