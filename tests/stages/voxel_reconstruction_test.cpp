// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/voxel_reconstruction.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>

namespace recur3d {
namespace {

constexpr double kEps = 0.02;

// Four random words, 60 features with random frames in a 0.1 m cube, so that instances overlap
// and most voxels have several contributors; `poses` (if set) places some instances elsewhere than
// their frames.
struct Scene {
    Alphabet alphabet;
    std::vector<Feature> features;
    std::vector<std::uint32_t> word;
    std::vector<Eigen::Isometry3d> poses;
    InstanceSet instances() const { return {alphabet, features, word, poses}; }
    Model model() const {
        Model m;
        for (std::uint32_t f = 0; f < word.size(); ++f)
            if (word[f] != kNoWord) m.instances.push_back({word[f], instances().pose(f), f});
        return m;
    }
};

Eigen::Isometry3d random_pose(std::mt19937& rng) {
    std::uniform_real_distribution<double> t(0.0, 0.1);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(t(rng) * 60, Eigen::Vector3d(t(rng), t(rng), 0.3).normalized())
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(t(rng), t(rng), t(rng));
    return T;
}

Word random_word(std::mt19937& rng, int n) {
    std::uniform_real_distribution<float> u(-0.08F, 0.08F);
    Word w;
    for (int p = 0; p < n; ++p) w.points.push_back(Point3f(u(rng), u(rng), u(rng)));
    return w;
}

Scene random_scene(std::uint32_t seed, bool own_poses) {
    std::mt19937 rng(seed);
    Scene s;
    for (int w = 0; w < 4; ++w) s.alphabet.words.push_back(random_word(rng, 30 + 15 * w));
    for (int f = 0; f < 60; ++f) {
        Feature feature;
        feature.T_world_feature = random_pose(rng);
        s.features.push_back(feature);
        s.word.push_back(f % 5 == 4 ? kNoWord : static_cast<std::uint32_t>(f % 4));
    }
    if (own_poses)
        for (int f = 0; f < 60; ++f)
            s.poses.push_back(f % 2 == 0 ? random_pose(rng) : s.features[f].T_world_feature);
    return s;
}

using Triple = std::array<float, 3>;

std::vector<Triple> sorted_points(const PointCloud& points) {
    std::vector<Triple> out;
    for (const Point3f& p : points) out.push_back({p.x(), p.y(), p.z()});
    std::sort(out.begin(), out.end());
    return out;
}

// The 2^2-voxel cube (max_block_m = 4ε below) of a point.
std::array<std::int64_t, 3> block_of(const Point3f& p) {
    const CellIndex c = unpack_cell_key(voxel_key(p, kEps));
    return {c.x >> 2, c.y >> 2, c.z >> 2};
}

// Random change sets (switch word, remove, add, take a new candidate word, which is then added
// to the alphabet as accept does) applied one after the other: after each, the grid equals
// reconstruct() of the changed model (an independent sort of all placed points), the delta's
// moves turn the old R̂ into the new one, and a delta computed at 1 and 4 threads is the same.
//
// `passes`: a grid whose deltas of more than 50 word points are worked out in passes (most of
// them here) follows the same changes beside it, and its deltas and grid are the same.
TEST(VoxelReconstruction, DeltasFollowReconstructFromScratch) {
    for (bool own_poses : {false, true}) {
        Scene s = random_scene(own_poses ? 2 : 1, own_poses);
        std::mt19937 rng(7);
        VoxelReconstruction grid(kEps, 4 * kEps);
        VoxelReconstruction passes(kEps, 4 * kEps, 50);
        passes.rebuild(s.instances());
        std::size_t deltas_in_passes = 0;
        const PointCloud reps = grid.rebuild(s.instances());
        const Reconstruction first = reconstruct(s.alphabet, s.model(), kEps);
        EXPECT_EQ(reps, first.points);
        EXPECT_EQ(grid.reconstruction().points, first.points);
        EXPECT_EQ(grid.reconstruction().word, first.word);
        EXPECT_EQ(grid.size(), first.points.size());
        for (int step = 0; step < 12; ++step) {
            const Word candidate = random_word(rng, 20 + step);
            const auto candidate_id = static_cast<std::uint32_t>(s.alphabet.words.size());
            std::vector<std::uint32_t> order(s.features.size());
            std::iota(order.begin(), order.end(), 0U);
            std::shuffle(order.begin(), order.end(), rng);
            order.resize(1 + 5 * static_cast<std::size_t>(step));  // from one feature to most
            std::uniform_int_distribution<std::uint32_t> pick(0, candidate_id + 1);
            std::vector<InstanceChange> changes;
            for (std::uint32_t f : order) {
                const std::uint32_t w = pick(rng);  // candidate_id + 1 = remove
                changes.push_back({f, w == candidate_id + 1 ? kNoWord : w});
            }
            const Reconstruction before = grid.reconstruction();
            VoxelReconstruction::Delta d, d4, dp, dp4;
            tbb::task_arena one(1), four(4);
            one.execute([&] {
                d = grid.compute_delta(changes, s.instances(), &candidate);
                dp = passes.compute_delta(changes, s.instances(), &candidate);
            });
            four.execute([&] {
                d4 = grid.compute_delta(changes, s.instances(), &candidate);
                dp4 = passes.compute_delta(changes, s.instances(), &candidate);
            });
            EXPECT_EQ(grid.reconstruction().points, before.points);  // the grid is unchanged
            EXPECT_TRUE(d.kept());
            deltas_in_passes += dp.kept() ? 0 : 1;
            for (const VoxelReconstruction::Delta* other : {&d4, &dp, &dp4}) {
                ASSERT_EQ(d.moves().size(), other->moves().size());
                for (std::size_t k = 0; k < d.moves().size(); ++k) {
                    EXPECT_EQ(d.moves()[k].from, other->moves()[k].from);
                    EXPECT_EQ(d.moves()[k].to, other->moves()[k].to);
                    EXPECT_EQ(d.moves()[k].has_from, other->moves()[k].has_from);
                    EXPECT_EQ(d.moves()[k].has_to, other->moves()[k].has_to);
                }
                EXPECT_TRUE(std::ranges::equal(d.block_starts(), other->block_starts()));
                EXPECT_EQ(d.size_change(), other->size_change());
            }

            grid.apply(d, changes, s.instances(), &candidate);
            // As the learner does: the candidate joins the alphabet before the commit.
            s.alphabet.words.push_back(candidate);
            passes.apply(dp, changes, s.instances(), nullptr);
            for (const auto& c : changes) s.word[c.feature] = c.new_word;
            const Reconstruction ref = reconstruct(s.alphabet, s.model(), kEps);
            const Reconstruction got = grid.reconstruction();
            EXPECT_EQ(passes.reconstruction().points, ref.points) << "step " << step;
            EXPECT_EQ(passes.reconstruction().word, ref.word) << "step " << step;
            EXPECT_EQ(passes.size(), ref.points.size());
            EXPECT_EQ(got.points, ref.points) << "step " << step;
            EXPECT_EQ(got.word, ref.word) << "step " << step;
            EXPECT_EQ(grid.size(), ref.points.size());
            EXPECT_EQ(static_cast<std::int64_t>(ref.points.size()) -
                          static_cast<std::int64_t>(before.points.size()),
                      d.size_change());

            // Old R̂ minus the points that leave or move away, plus the ones that join or move
            // in, is the new R̂.
            PointCloud gone, joined;
            for (const RepresentativeMove& m : d.moves()) {
                if (m.has_from) gone.push_back(m.from);
                if (m.has_to) joined.push_back(m.to);
            }
            const std::vector<Triple> old_points = sorted_points(before.points);
            const std::vector<Triple> gone_points = sorted_points(gone);
            std::vector<Triple> kept;
            std::set_difference(old_points.begin(), old_points.end(), gone_points.begin(),
                                gone_points.end(), std::back_inserter(kept));
            EXPECT_EQ(kept.size() + gone.size(), old_points.size()) << "a move left a non-point";
            for (const Triple& t : sorted_points(joined)) kept.push_back(t);
            std::sort(kept.begin(), kept.end());
            EXPECT_EQ(kept, sorted_points(ref.points)) << "step " << step;

            // Blocks: ascending cuts over all moves, each block inside one cube of 4 voxels.
            const auto starts = d.block_starts();
            ASSERT_FALSE(starts.empty());
            EXPECT_EQ(starts.front(), 0u);
            EXPECT_EQ(starts.back(), d.moves().size());
            for (std::size_t b = 0; b + 1 < starts.size(); ++b) {
                ASSERT_LT(starts[b], starts[b + 1]);
                const RepresentativeMove& m0 = d.moves()[starts[b]];
                const auto block = block_of(m0.has_from ? m0.from : m0.to);
                for (std::size_t k = starts[b]; k < starts[b + 1]; ++k) {
                    const RepresentativeMove& m = d.moves()[k];
                    if (m.has_from) {
                        EXPECT_EQ(block_of(m.from), block);
                    }
                    if (m.has_to) {
                        EXPECT_EQ(block_of(m.to), block);
                    }
                }
            }
        }
        EXPECT_GE(deltas_in_passes, 8u);  // the bound of 50 points did split most deltas
        // A rebuild of the final model gives the same grid as the changes did.
        VoxelReconstruction fresh(kEps, 4 * kEps);
        fresh.rebuild(s.instances());
        EXPECT_EQ(fresh.reconstruction().points, grid.reconstruction().points);
        EXPECT_EQ(fresh.reconstruction().word, grid.reconstruction().word);
    }
}

// Emptied voxels leave the index and their slots are reused: removing every instance empties
// the grid, and adding them back, half at a time in shuffled order, gives reconstruct() of the
// model again (the index deletes by backward shift).
TEST(VoxelReconstruction, EmptiedVoxelsAreForgottenAndTheirSlotsReused) {
    Scene s = random_scene(3, true);
    VoxelReconstruction grid(kEps, 4 * kEps);
    grid.rebuild(s.instances());
    const std::vector<std::uint32_t> words = s.word;
    std::vector<InstanceChange> remove_all;
    for (std::uint32_t f = 0; f < s.features.size(); ++f)
        if (s.word[f] != kNoWord) remove_all.push_back({f, kNoWord});
    grid.apply(grid.compute_delta(remove_all, s.instances(), nullptr), remove_all, s.instances(),
               nullptr);
    for (const auto& c : remove_all) s.word[c.feature] = kNoWord;
    EXPECT_EQ(grid.size(), 0u);
    EXPECT_TRUE(grid.reconstruction().points.empty());
    std::mt19937 rng(11);
    for (int round = 0; round < 3; ++round) {
        std::vector<InstanceChange> back;
        for (std::uint32_t f = 0; f < s.features.size(); ++f)
            if (words[f] != kNoWord && (s.word[f] == kNoWord) == (round % 2 == 0))
                back.push_back({f, round % 2 == 0 ? words[f] : kNoWord});
        std::shuffle(back.begin(), back.end(), rng);
        back.resize(back.size() / 2 + 1);
        grid.apply(grid.compute_delta(back, s.instances(), nullptr), back, s.instances(), nullptr);
        for (const auto& c : back) s.word[c.feature] = c.new_word;
        const Reconstruction ref = reconstruct(s.alphabet, s.model(), kEps);
        EXPECT_EQ(grid.reconstruction().points, ref.points) << "round " << round;
        EXPECT_EQ(grid.reconstruction().word, ref.word) << "round " << round;
        EXPECT_EQ(grid.size(), ref.points.size());
    }
}

TEST(VoxelReconstruction, EmptyModelAndEmptyDelta) {
    Scene s = random_scene(3, false);
    std::fill(s.word.begin(), s.word.end(), kNoWord);
    VoxelReconstruction grid(kEps, 0.0);
    EXPECT_TRUE(grid.rebuild(s.instances()).empty());
    EXPECT_EQ(grid.size(), 0u);
    EXPECT_TRUE(grid.reconstruction().points.empty());
    EXPECT_EQ(grid.reconstruction().epsilon_m, kEps);
    const auto d = grid.compute_delta({}, s.instances(), nullptr);
    EXPECT_TRUE(d.moves().empty());
    EXPECT_EQ(d.size_change(), 0);
    ASSERT_EQ(d.block_starts().size(), 1u);
    grid.apply(d, {}, s.instances(), nullptr);
    EXPECT_EQ(grid.size(), 0u);
}

// A delta committed with other changes than its own is refused, not half applied.
TEST(VoxelReconstruction, ApplyRefusesAnotherDeltasChanges) {
    Scene s = random_scene(4, false);
    VoxelReconstruction grid(kEps, 4 * kEps, 10);
    grid.rebuild(s.instances());
    const std::vector<InstanceChange> changes{{0, kNoWord}, {1, kNoWord}};
    const auto d = grid.compute_delta(changes, s.instances(), nullptr);
    EXPECT_FALSE(d.kept());
    const std::size_t before = grid.size();
    EXPECT_THROW(grid.apply(d, std::span(changes).first(1), s.instances(), nullptr),
                 std::logic_error);
    EXPECT_EQ(grid.size(), before);
}

}  // namespace
}  // namespace recur3d
