// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace recur3d {

/// The multiset of per-point excesses u_i = ln Q_i + c0 that gives ln L in O(log N + P) for any
/// threshold t = ln M: tail(t) = Σ_{u > t} (u − t). A sorted base with suffix sums plus small
/// sorted lists of values added and removed since the base was built (P of them); the base is
/// rebuilt once P passes a bound of order √N, so a change of k values costs O(k log k + P)
/// instead of the O(N) re-merge it replaces (instance reduction applies 10⁵ small changes on
/// the large data sets). Right after a rebuild (and with nothing pending) the sums are the plain
/// backward sums over the sorted values; in between they differ from those by rounding only.
class ExcessTable {
public:
    /// Replaces the contents (any order).
    void assign(std::vector<double> values);
    /// Removes `gone` and inserts `added` (multisets; every value of `gone` must be present).
    void update(std::vector<double> gone, std::vector<double> added);
    /// Σ over the values u > t of (u − t).
    double tail(double t) const;
    /// Number of values > t.
    std::size_t count_above(double t) const;
    /// Number of values.
    std::size_t size() const { return base_.size() + added_.size() - gone_.size(); }

private:
    void rebuild();

    std::vector<double> base_;         // ascending
    std::vector<double> suffix_{0.0};  // suffix_[j] = Σ_{l ≥ j} base_[l], summed from the top
    std::vector<double> added_;        // ascending, inserted since the rebuild
    std::vector<double> gone_;  // ascending, removed since the rebuild (from base_ or added_)
};

}  // namespace recur3d
