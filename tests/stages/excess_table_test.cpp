// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/excess_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace recur3d {
namespace {

double brute_tail(const std::vector<double>& v, double t) {
    double s = 0.0;
    for (double u : v)
        if (u > t) s += u - t;
    return s;
}

// Random changes of random sizes, through several rebuilds: tail and count agree with a brute
// force over the multiset kept alongside, at thresholds below, inside and above the values.
TEST(ExcessTable, IncrementalChangesAgreeWithBruteForce) {
    std::mt19937 rng(11);
    std::normal_distribution<double> value(3.0, 2.0);
    std::vector<double> truth(20000);
    for (double& u : truth) u = value(rng);
    ExcessTable table;
    table.assign(truth);
    for (int step = 0; step < 300; ++step) {
        const std::size_t k = 1 + rng() % (step % 50 == 0 ? 3000 : 60);
        std::vector<double> gone, added;
        for (std::size_t i = 0; i < k && !truth.empty(); ++i) {
            const std::size_t at = rng() % truth.size();
            gone.push_back(truth[at]);
            truth[at] = truth.back();
            truth.pop_back();
        }
        for (std::size_t i = 0; i < k; ++i) {
            added.push_back(value(rng));
            truth.push_back(added.back());
        }
        if (step % 7 == 0)
            added.push_back(gone.front()), truth.push_back(gone.front());  // a value back
        table.update(gone, added);
        ASSERT_EQ(table.size(), truth.size());
        for (double t : {-10.0, 0.5, 3.0, 4.2, 9.0, 30.0}) {
            const double b = brute_tail(truth, t);
            ASSERT_NEAR(table.tail(t), b, 1e-9 * std::max(1.0, b)) << "step " << step << " t " << t;
            ASSERT_EQ(table.count_above(t),
                      static_cast<std::size_t>(std::count_if(truth.begin(), truth.end(),
                                                             [&](double u) { return u > t; })));
        }
    }
}

// With nothing pending the tail is the plain backward suffix sum over the sorted values, the
// same number the learner computed before the table had pending lists.
TEST(ExcessTable, FreshTableIsTheSortedSuffixSum) {
    std::vector<double> v{5.0, -1.0, 2.5, 2.5, 7.25, 0.125};
    ExcessTable table;
    table.assign(v);
    std::sort(v.begin(), v.end());
    double suffix = 0.0;
    std::size_t n = 0;
    for (std::size_t j = v.size(); j-- > 0 && v[j] > 2.0;) {
        suffix += v[j];
        ++n;
    }
    EXPECT_EQ(table.tail(2.0), suffix - static_cast<double>(n) * 2.0);
    EXPECT_EQ(table.count_above(2.0), 4u);
    EXPECT_EQ(table.tail(100.0), 0.0);
    EXPECT_EQ(ExcessTable{}.tail(0.0), 0.0);
}

}  // namespace
}  // namespace recur3d
