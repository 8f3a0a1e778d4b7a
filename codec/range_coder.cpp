// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/range_coder.hpp"

#include <array>
#include <cmath>

namespace recur3d::codec {
namespace {

// −log2(p/2^16)·2^16 for p in steps of 16 (4096 entries): the price of a bit of probability p.
struct CostTable {
    std::array<std::uint32_t, 4097> cost{};
    CostTable() {
        for (std::size_t i = 1; i <= 4096; ++i)
            cost[i] = static_cast<std::uint32_t>(
                std::lround(-std::log2(static_cast<double>(i) / 4096.0) * 65536.0));
        cost[0] = cost[1];
    }
};

}  // namespace

const std::uint32_t* BitCounter::cost_table() {
    static const CostTable table;
    return table.cost.data();
}

}  // namespace recur3d::codec
