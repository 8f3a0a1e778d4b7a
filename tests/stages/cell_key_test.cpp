// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/cell_key.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <random>
#include <string>

namespace recur3d {
namespace {

std::string error_of(const auto& f) {
    try {
        f();
    } catch (const std::out_of_range& e) {
        return e.what();
    }
    return "no std::out_of_range";
}

TEST(CellKey, RoundTripAndBitLayout) {
    std::mt19937 rng(3);
    std::uniform_int_distribution<std::int64_t> u(kCellCoordMin, kCellCoordMax);
    std::vector<std::array<std::int64_t, 3>> cells = {{kCellCoordMin, kCellCoordMin, kCellCoordMin},
                                                      {kCellCoordMax, kCellCoordMax, kCellCoordMax},
                                                      {0, 0, 0},
                                                      {-1, 0, 1},
                                                      {kCellCoordMin, 0, kCellCoordMax}};
    for (int i = 0; i < 1000; ++i) cells.push_back({u(rng), u(rng), u(rng)});
    for (const auto& [x, y, z] : cells) {
        const std::uint64_t key = pack_cell_key(x, y, z);
        EXPECT_LT(key, std::uint64_t{1} << 63);  // bit 63 clear: ~0 marks empty hash slots
        // Offset binary, 21 bits per axis, x highest (the layout the voxel block order reads).
        EXPECT_EQ(key, (static_cast<std::uint64_t>(x + 1048576) << 42) |
                           (static_cast<std::uint64_t>(y + 1048576) << 21) |
                           static_cast<std::uint64_t>(z + 1048576));
        const CellIndex c = unpack_cell_key(key);
        EXPECT_EQ(c.x, x);
        EXPECT_EQ(c.y, y);
        EXPECT_EQ(c.z, z);
    }
}

TEST(CellKey, KeyOrderIsLexicographicCellOrder) {
    std::mt19937 rng(4);
    std::uniform_int_distribution<std::int64_t> u(-3, 3);  // many ties per axis
    std::uniform_int_distribution<std::int64_t> edge(0, 1);
    for (int i = 0; i < 2000; ++i) {
        std::array<std::int64_t, 3> a{}, b{};
        for (int d = 0; d < 3; ++d) {
            // Near the origin or at the ends of the range, where offset binary could wrap.
            const std::int64_t base =
                edge(rng) ? 0 : (u(rng) < 0 ? kCellCoordMin + 3 : kCellCoordMax - 3);
            a[d] = base + u(rng);
            b[d] = base + u(rng);
        }
        EXPECT_EQ(pack_cell_key(a[0], a[1], a[2]) < pack_cell_key(b[0], b[1], b[2]), a < b);
    }
}

TEST(CellKey, PointCellsAreTheFloor) {
    EXPECT_EQ(cell_coordinate(0.0, 0.1), 0);
    EXPECT_EQ(cell_coordinate(0.25, 0.1), 2);
    EXPECT_EQ(cell_coordinate(-0.05, 0.1), -1);  // floor, not truncation
    EXPECT_EQ(cell_coordinate(-0.1, 0.1), -1);
    const CellIndex c = unpack_cell_key(cell_key(Point3f(0.25F, -0.05F, 1.0F), 0.1));
    EXPECT_EQ(c.x, 2);
    EXPECT_EQ(c.y, -1);
    EXPECT_EQ(c.z, 10);
    // The last cells that fit either side of the origin.
    EXPECT_NO_THROW(cell_key(Point3f(-1048576.0F, 0, 0), 1.0));
    EXPECT_NO_THROW(cell_key(Point3f(1048575.5F, 0, 0), 1.0));
    // Beyond the range and NaN stay outside (clamped one past the ends), whatever their size.
    EXPECT_EQ(cell_coordinate(1048576.0, 1.0), kCellCoordMax + 1);
    EXPECT_EQ(cell_coordinate(1e300, 1e-300), kCellCoordMax + 1);
    EXPECT_EQ(cell_coordinate(-1048577.0, 1.0), kCellCoordMin - 1);
    EXPECT_EQ(cell_coordinate(std::numeric_limits<double>::quiet_NaN(), 1.0), kCellCoordMin - 1);
}

TEST(CellKey, OverflowErrorNamesTheCoordinateAndTheExtent) {
    const std::string cell = error_of([] { pack_cell_key(0, kCellCoordMax + 1, 0); });
    EXPECT_NE(cell.find("y = 1048576"), std::string::npos) << cell;
    EXPECT_NE(cell.find("[-1048576, 1048575]"), std::string::npos) << cell;

    const std::string point = error_of([] { cell_key(Point3f(1.0F, 2.0F, -1e5F), 0.01); });
    EXPECT_NE(point.find("z = -100000 m"), std::string::npos) << point;
    EXPECT_NE(point.find("0.01 m cells"), std::string::npos) << point;
    EXPECT_NE(point.find("[-10485.8, 10485.8) m"), std::string::npos) << point;

    const std::string nan = error_of(
        [] { cell_key(Point3f(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F), 1.0); });
    EXPECT_NE(nan.find("x = nan m"), std::string::npos) << nan;
}

TEST(CellKey, QueryRangesClampToTheKeyRange) {
    std::int64_t lo = kCellCoordMin - 1, hi = kCellCoordMax + 1;
    clamp_cell_range(lo, hi);
    EXPECT_EQ(lo, kCellCoordMin);
    EXPECT_EQ(hi, kCellCoordMax);
    lo = hi = kCellCoordMax + 1;  // wholly beyond: an empty range
    clamp_cell_range(lo, hi);
    EXPECT_GT(lo, hi);
    lo = -2;
    hi = 5;  // inside: unchanged
    clamp_cell_range(lo, hi);
    EXPECT_EQ(lo, -2);
    EXPECT_EQ(hi, 5);
}

}  // namespace
}  // namespace recur3d
