// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace recur3d {

/// Open-addressing map from a packed cell key (cell_key.hpp: 63 bits) to a 64-bit value (load
/// at most 1/2), with a one-bit-per-slot presence filter: most cells a query touches are empty,
/// and the filter (small enough to stay in cache) rejects them without touching the table. For
/// the σ bands' grids and the feature cover's.
class CellMap {
public:
    /// Sized for `expected` keys; more may be inserted.
    explicit CellMap(std::size_t expected = 0);
    /// The value of `key`, inserted as 0 if absent.
    std::uint64_t& operator[](std::uint64_t key);
    /// The value of `key`, nullptr if absent.
    const std::uint64_t* find(std::uint64_t key) const;

private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // cell keys use 63 bits
    std::vector<std::uint64_t> keys_;
    std::vector<std::uint64_t> values_;
    std::vector<std::uint64_t> filter_;  // bit (hash >> 32) mod (64·size) set for every key
    std::size_t size_ = 0;
};

}  // namespace recur3d
