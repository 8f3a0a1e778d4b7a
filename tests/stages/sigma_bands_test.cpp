// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/sigma_bands.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <random>

#include "stages/likelihood.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

using Pairs = std::vector<std::pair<std::uint32_t, std::int64_t>>;

// Two scans of random points in a 0.3 m cube seen from different origins and resolutions, so
// that σ_i spans more than one band.
struct Cloud {
    PointCloud points;
    std::vector<double> sigmas;
};

Cloud random_cloud(std::uint32_t seed, std::size_t n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0F, 0.3F);
    Dataset d;
    for (int s = 0; s < 2; ++s) {
        PointCloud pts;
        for (std::size_t i = 0; i < n / 2; ++i) pts.push_back(Point3f(u(rng), u(rng), u(rng)));
        d.scans.push_back(
            test::make_scan(pts, Eigen::Vector3d(-1.0 - s, 0.5 * s, 0.3), 0.01 + 0.005 * s));
    }
    Cloud c;
    c.sigmas = compute_sigmas(d, LikelihoodConfig{});
    for (const auto& s : d.scans) c.points.insert(c.points.end(), s.points.begin(), s.points.end());
    return c;
}

Point3f random_point(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-0.02F, 0.32F);
    return Point3f(u(rng), u(rng), u(rng));
}

// Brute force ΔQ_i = Σ_moves w(d_i, to) − w(d_i, from) over all points, as sorted non-zero pairs.
Pairs brute_force_changes(const Cloud& c, std::span<const RepresentativeMove> moves) {
    Pairs out;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
        std::int64_t dq = 0;
        for (const RepresentativeMove& m : moves) {
            if (m.has_to) dq += quantized_weight(c.points[i], m.to, c.sigmas[i], 3.0);
            if (m.has_from) dq -= quantized_weight(c.points[i], m.from, c.sigmas[i], 3.0);
        }
        if (dq != 0) out.emplace_back(static_cast<std::uint32_t>(i), dq);
    }
    return out;
}

Pairs summed(Pairs pairs) {
    std::sort(pairs.begin(), pairs.end());
    Pairs out;
    for (const auto& [i, w] : pairs) {
        if (!out.empty() && out.back().first == i)
            out.back().second += w;
        else
            out.emplace_back(i, w);
    }
    std::erase_if(out, [](const auto& p) { return p.second == 0; });
    return out;
}

TEST(SigmaBands, GatherFindsExactlyTheWindowPairs) {
    const Cloud c = random_cloud(7, 3000);
    std::mt19937 rng(1);
    PointCloud rhat;
    for (int j = 0; j < 200; ++j) rhat.push_back(random_point(rng));
    const SigmaBands bands(c.points, c.sigmas, 3.0);
    std::vector<std::int64_t> q(c.points.size(), 0);
    for (const auto& r : rhat) {
        Pairs out;
        bands.gather(r, 1, out);
        for (const auto& [i, w] : out) q[i] += w;
    }
    std::vector<std::int64_t> brute(c.points.size(), 0);
    for (std::size_t i = 0; i < c.points.size(); ++i)
        for (const auto& r : rhat) brute[i] += quantized_weight(c.points[i], r, c.sigmas[i], 3.0);
    EXPECT_EQ(q, brute);
    EXPECT_EQ(neighbour_weights(c.points, c.sigmas, rhat, 3.0), brute);
}

// Leaves, joins and moves (within a few mm, as inside an ε-voxel), cut into blocks of nearby
// moves as the voxel grid reports them: weight_changes equals the brute-force sums, with few
// moves (the sorted-pairs path) and with many (the dense path), at 1 and 4 threads.
TEST(SigmaBands, WeightChangesEqualBruteForce) {
    const Cloud c = random_cloud(3, 3000);
    const SigmaBands bands(c.points, c.sigmas, 3.0);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> jitter(-0.004F, 0.004F);
    for (std::size_t n_moves : {std::size_t{5}, std::size_t{30}, std::size_t{400}}) {
        std::vector<RepresentativeMove> moves;
        for (std::size_t k = 0; k < n_moves; ++k) {
            RepresentativeMove m;
            m.from = random_point(rng);
            m.to = m.from + Point3f(jitter(rng), jitter(rng), jitter(rng));
            m.has_from = k % 3 != 1;
            m.has_to = k % 3 != 2;
            moves.push_back(m);
        }
        // Blocks: moves sorted by a coarse cell of their old position, cut where the cell changes.
        std::sort(moves.begin(), moves.end(), [](const auto& a, const auto& b) {
            return cell_key(a.from, 0.05) < cell_key(b.from, 0.05);
        });
        std::vector<std::size_t> starts{0};
        for (std::size_t k = 1; k < moves.size(); ++k)
            if (cell_key(moves[k].from, 0.05) != cell_key(moves[k - 1].from, 0.05))
                starts.push_back(k);
        starts.push_back(moves.size());
        const Pairs expected = brute_force_changes(c, moves);
        ASSERT_FALSE(expected.empty());
        for (int threads : {1, 4}) {
            tbb::task_arena arena(threads);
            Pairs got;
            arena.execute([&] { got = bands.weight_changes(moves, starts); });
            EXPECT_EQ(got, expected) << n_moves << " moves, " << threads << " threads";
        }
        // The single-move searches agree with the batch.
        Pairs one_by_one;
        for (const auto& m : moves)
            bands.gather_move(m.has_from ? &m.from : nullptr, m.has_to ? &m.to : nullptr,
                              one_by_one);
        EXPECT_EQ(summed(one_by_one), expected);
    }
    EXPECT_TRUE(bands.weight_changes({}, std::vector<std::size_t>{0}).empty());
}

// A query far beyond the data (and beyond the packable cell range) finds nothing and does not
// throw: its cell ranges are clamped, and cells outside the key range hold no data.
TEST(SigmaBands, QueriesBeyondTheKeyRangeFindNothing) {
    const Cloud c = random_cloud(9, 400);
    const SigmaBands bands(c.points, c.sigmas, 3.0);
    for (const Point3f& far : {Point3f(1e9F, 0.1F, 0.1F), Point3f(0.1F, -1e12F, 0.1F),
                               Point3f(0.1F, 0.1F, 4e4F), Point3f(-3e38F, 3e38F, -3e38F)}) {
        Pairs out;
        EXPECT_NO_THROW(bands.gather(far, 1, out));
        EXPECT_NO_THROW(bands.gather_move(&far, nullptr, out));
        const RepresentativeMove leave{far, Point3f::Zero(), true, false};
        EXPECT_NO_THROW(bands.gather_moves(std::span(&leave, 1), out));
        EXPECT_TRUE(out.empty());
    }
}

}  // namespace
}  // namespace recur3d
