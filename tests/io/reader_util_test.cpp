// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// finish_scan's duplicate filter against an independent one (std::set of the float triples,
// first occurrence kept, +0 and −0 the same value).
#include "io/reader_util.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <set>

namespace recur3d::io {
namespace {

TEST(FinishScan, DuplicateFilterKeepsTheFirstOfEachPointInOrder) {
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> coord(-6, 6);  // few values: many exact repeats
    RawScan raw;
    raw.name = raw.source = "dups";
    for (int i = 0; i < 20000; ++i) {
        Eigen::Vector3d p(0.25 * coord(rng), 0.25 * coord(rng), 0.25 * coord(rng) + 2.0);
        if (i % 97 == 0) p.x() = -0.0;  // −0 equals +0
        raw.points.push_back(p);
    }
    InputConfig config;
    config.alpha_h_deg = config.alpha_v_deg = 0.5;
    const Scan s = finish_scan(raw, config);

    std::set<std::array<float, 3>> seen;
    PointCloud expected;
    for (const auto& p : raw.points) {
        const Point3f q = p.cast<float>();
        const std::array<float, 3> key{q.x() + 0.0F, q.y() + 0.0F, q.z() + 0.0F};  // −0 → +0
        if (seen.insert(key).second) expected.push_back(q);
    }
    ASSERT_EQ(s.points.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(s.points[i], expected[i]) << i;
    }
    EXPECT_EQ(s.dropped.duplicates, raw.points.size() - expected.size());
    EXPECT_GT(s.dropped.duplicates, 10000U);
}

}  // namespace
}  // namespace recur3d::io
