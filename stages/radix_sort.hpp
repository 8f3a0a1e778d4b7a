// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace recur3d {

/// Indices 0..keys.size()−1 ordered by key, ties by index: the order of sorting (key, index)
/// pairs, by a stable LSD radix sort over the bits in which the keys differ from the smallest
/// (11 bits a pass; fewer than 2^32 keys). For the residual coder's cells and the α estimate's
/// direction grid, where std::sort of the pairs took most of the time.
std::vector<std::uint32_t> order_by_key(std::span<const std::uint64_t> keys);

}  // namespace recur3d
