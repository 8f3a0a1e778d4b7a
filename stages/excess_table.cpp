// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/excess_table.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace recur3d {
namespace {

// Σ over the values > t of sorted `v` of (u − t), in ascending order.
double sorted_tail(const std::vector<double>& v, double t) {
    double s = 0.0;
    for (auto it = std::upper_bound(v.begin(), v.end(), t); it != v.end(); ++it) s += *it - t;
    return s;
}

std::size_t sorted_count_above(const std::vector<double>& v, double t) {
    return static_cast<std::size_t>(v.end() - std::upper_bound(v.begin(), v.end(), t));
}

// a ∪ b as sorted multisets.
std::vector<double> merged(const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> out;
    out.reserve(a.size() + b.size());
    std::merge(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
    return out;
}

}  // namespace

void ExcessTable::assign(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    base_ = std::move(values);
    added_.clear();
    gone_.clear();
    suffix_.assign(base_.size() + 1, 0.0);
    for (std::size_t j = base_.size(); j-- > 0;) suffix_[j] = suffix_[j + 1] + base_[j];
}

void ExcessTable::update(std::vector<double> gone, std::vector<double> added) {
    std::sort(gone.begin(), gone.end());
    std::sort(added.begin(), added.end());
    gone_ = merged(gone_, gone);
    added_ = merged(added_, added);
    // Rebuild when the pending lists cost more per query than a rebuild amortised over the
    // updates to come: about 16·√N pending values (at least 4096).
    const double bound = std::max(4096.0, 16.0 * std::sqrt(static_cast<double>(base_.size())));
    if (static_cast<double>(gone_.size() + added_.size()) > bound) rebuild();
}

void ExcessTable::rebuild() {
    std::vector<double> all = merged(base_, added_);
    std::vector<double> kept;
    kept.reserve(all.size() - std::min(all.size(), gone_.size()));
    std::set_difference(all.begin(), all.end(), gone_.begin(), gone_.end(),
                        std::back_inserter(kept));
    assign(std::move(kept));
}

double ExcessTable::tail(double t) const {
    const auto j =
        static_cast<std::size_t>(std::upper_bound(base_.begin(), base_.end(), t) - base_.begin());
    const double base = suffix_[j] - static_cast<double>(base_.size() - j) * t;
    if (added_.empty() && gone_.empty()) return base;
    return base + (sorted_tail(added_, t) - sorted_tail(gone_, t));
}

std::size_t ExcessTable::count_above(double t) const {
    return sorted_count_above(base_, t) + sorted_count_above(added_, t) -
           sorted_count_above(gone_, t);
}

}  // namespace recur3d
