// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/reconstruction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <random>
#include <set>

namespace recur3d {
namespace {

struct Case {
    Alphabet alphabet;
    Model model;
};

Case random_case(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.1F, 0.1F);
    std::uniform_real_distribution<double> t(0.0, 0.5);
    Case c;
    for (int w = 0; w < 4; ++w) {
        Word word;
        for (int p = 0; p < 40 + 10 * w; ++p)
            word.points.push_back(Point3f(u(rng), u(rng), u(rng)));
        c.alphabet.words.push_back(word);
    }
    for (std::uint32_t j = 0; j < 30; ++j) {
        Instance inst;
        inst.word = j % 4;
        inst.feature = 3 * j + 1;
        inst.T_world_word.linear() =
            Eigen::AngleAxisd(t(rng) * 6, Eigen::Vector3d(t(rng), t(rng), 1).normalized())
                .toRotationMatrix();
        inst.T_world_word.translation() = Eigen::Vector3d(t(rng), t(rng), t(rng));
        c.model.instances.push_back(inst);
    }
    return c;
}

// Brute force: every placed point into std::map<voxel triple, smallest (feature, point)>.
TEST(Reconstruction, MatchesBruteForceVoxelMinimum) {
    const Case c = random_case(1);
    const double eps = 0.01;
    using Triple = std::array<long long, 3>;
    std::map<Triple, std::pair<std::pair<std::uint32_t, std::size_t>, Point3f>> best;
    for (const auto& inst : c.model.instances) {
        const auto& w = c.alphabet.words[inst.word];
        for (std::size_t p = 0; p < w.points.size(); ++p) {
            const Point3f x = (inst.T_world_word * w.points[p].cast<double>()).cast<float>();
            const Triple v{static_cast<long long>(std::floor(x.x() / eps)),
                           static_cast<long long>(std::floor(x.y() / eps)),
                           static_cast<long long>(std::floor(x.z() / eps))};
            const auto key = std::make_pair(inst.feature, p);
            auto it = best.find(v);
            if (it == best.end() || key < it->second.first) best[v] = {key, x};
        }
    }
    const Reconstruction r = reconstruct(c.alphabet, c.model, eps);
    ASSERT_EQ(r.points.size(), best.size());
    std::vector<std::array<float, 3>> got, want;
    for (const auto& p : r.points) got.push_back({p.x(), p.y(), p.z()});
    for (const auto& [v, e] : best) want.push_back({e.second.x(), e.second.y(), e.second.z()});
    std::sort(got.begin(), got.end());
    std::sort(want.begin(), want.end());
    EXPECT_EQ(got, want);
    // Every kept point is a real placed point and at most one per voxel: pairwise distinct voxels.
    std::set<std::uint64_t> keys;
    for (const auto& p : r.points) EXPECT_TRUE(keys.insert(voxel_key(p, eps)).second);
}

TEST(Reconstruction, IndependentOfInstanceOrder) {
    Case c = random_case(2);
    const Reconstruction a = reconstruct(c.alphabet, c.model, 0.01);
    std::reverse(c.model.instances.begin(), c.model.instances.end());
    const Reconstruction b = reconstruct(c.alphabet, c.model, 0.01);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.word, b.word);
}

TEST(Reconstruction, EmptyModelGivesEmptyReconstruction) {
    const Case c = random_case(3);
    EXPECT_TRUE(reconstruct(c.alphabet, Model{}, 0.01).points.empty());
}

TEST(Reconstruction, DefaultEpsilonIsMinOfDeltaTenthAndSigma5) {
    std::vector<double> s;
    for (int i = 0; i < 101; ++i) s.push_back(0.001 * (100 - i));  // 0.000 .. 0.100
    EXPECT_DOUBLE_EQ(sigma_quantile(s, 0.05), 0.005);
    EXPECT_DOUBLE_EQ(default_epsilon(0.10, s), 0.005);
    EXPECT_DOUBLE_EQ(default_epsilon(0.02, s), 0.002);
    ReconstructionConfig c;
    EXPECT_DOUBLE_EQ(resolve_epsilon(c, 0.10, s), 0.005);
    c.epsilon_m = 0.003;
    EXPECT_DOUBLE_EQ(resolve_epsilon(c, 0.10, s), 0.003);
}

TEST(Reconstruction, SparsifyKeepsLowestIndexPerVoxel) {
    const PointCloud cloud{Point3f(0.001F, 0.001F, 0.001F), Point3f(0.009F, 0.002F, 0.003F),
                           Point3f(0.011F, 0.0F, 0.0F), Point3f(-0.001F, 0.0F, 0.0F),
                           Point3f(0.0105F, 0.001F, 0.001F)};
    const PointCloud s = sparsify(cloud, 0.01);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_NE(std::find(s.begin(), s.end(), cloud[0]), s.end());
    EXPECT_NE(std::find(s.begin(), s.end(), cloud[2]), s.end());
    EXPECT_NE(std::find(s.begin(), s.end(), cloud[3]), s.end());
    EXPECT_THROW(voxel_key(Point3f(1e5F, 0, 0), 0.01), std::out_of_range);
}

}  // namespace
}  // namespace recur3d
