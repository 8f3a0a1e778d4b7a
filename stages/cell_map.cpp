// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/cell_map.hpp"

#include <utility>

#include "stages/hash.hpp"

namespace recur3d {

CellMap::CellMap(std::size_t expected) {
    std::size_t n = 64;
    while (n < 2 * expected) n *= 2;
    keys_.assign(n, kEmpty);
    values_.assign(n, 0);
    filter_.assign(n / 8, 0);  // 8 filter bits per key at full load (false positives ≈ 12 %)
}

std::uint64_t& CellMap::operator[](std::uint64_t key) {
    if (2 * (size_ + 1) > keys_.size()) {  // grow: rare, the constructors size the maps
        CellMap bigger(2 * keys_.size());
        for (std::size_t i = 0; i < keys_.size(); ++i)
            if (keys_[i] != kEmpty) bigger[keys_[i]] = values_[i];
        *this = std::move(bigger);
    }
    const std::size_t mask = keys_.size() - 1;
    std::size_t i = mix64(key) & mask;
    while (keys_[i] != kEmpty && keys_[i] != key) i = (i + 1) & mask;
    if (keys_[i] == kEmpty) {
        keys_[i] = key;
        ++size_;
        const std::uint64_t bit = (mix64(key) >> 32) & (64 * filter_.size() - 1);
        filter_[bit >> 6] |= std::uint64_t{1} << (bit & 63);
    }
    return values_[i];
}

const std::uint64_t* CellMap::find(std::uint64_t key) const {
    const std::uint64_t h = mix64(key);
    const std::uint64_t bit = (h >> 32) & (64 * filter_.size() - 1);
    if (!(filter_[bit >> 6] & (std::uint64_t{1} << (bit & 63)))) return nullptr;
    const std::size_t mask = keys_.size() - 1;
    for (std::size_t i = h & mask;; i = (i + 1) & mask) {
        if (keys_[i] == key) return &values_[i];
        if (keys_[i] == kEmpty) return nullptr;
    }
}

}  // namespace recur3d
