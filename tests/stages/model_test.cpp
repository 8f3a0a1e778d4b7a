// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/model.hpp"

#include <gtest/gtest.h>

#include <random>

namespace recur3d {
namespace {

TEST(Model, BestDescriptorMatchWithTiesToLowerIndex) {
    Alphabet a;
    a.words.resize(3);
    a.words[0].descriptor = {0, 0};
    a.words[1].descriptor = {1, 0};
    a.words[2].descriptor = {1, 0};  // duplicate of word 1: ties must go to 1
    std::vector<Feature> f(3);
    f[0].descriptor = {0.1F, 0};
    f[1].descriptor = {0.9F, 0};
    f[2].descriptor = {0.5F, 0};  // equidistant from 0 and 1 in float? 0.5 exactly: tie → 0
    for (std::size_t i = 0; i < f.size(); ++i)
        f[i].T_world_feature.translation() = Eigen::Vector3d(static_cast<double>(i), 0, 0);
    const Model m = build_model(a, f, ModelConfig{});
    ASSERT_EQ(m.instances.size(), 3u);
    EXPECT_EQ(m.instances[0].word, 0u);
    EXPECT_EQ(m.instances[1].word, 1u);
    EXPECT_EQ(m.instances[2].word, 0u);
    EXPECT_EQ(m.instances[1].feature, 1u);
    EXPECT_TRUE(m.instances[1].T_world_word.isApprox(f[1].T_world_feature));
}

TEST(Model, MatchesBruteForceAndMaxDistance) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    Alphabet a;
    a.words.resize(7);
    for (auto& w : a.words)
        for (int i = 0; i < 16; ++i) w.descriptor.push_back(u(rng));
    std::vector<Feature> f(200);
    for (auto& x : f)
        for (int i = 0; i < 16; ++i) x.descriptor.push_back(u(rng));
    ModelConfig c;
    c.max_descriptor_distance = 1.6;
    const Assignment as = assign_words(a, f, c);
    for (std::size_t i = 0; i < f.size(); ++i) {
        double best = 1e300;
        std::uint32_t bw = kNoWord;
        for (std::size_t w = 0; w < a.words.size(); ++w) {
            double s = 0;
            for (int k = 0; k < 16; ++k) {
                const double d = double(f[i].descriptor[k]) - double(a.words[w].descriptor[k]);
                s += d * d;
            }
            if (s < best) {
                best = s;
                bw = static_cast<std::uint32_t>(w);
            }
        }
        if (std::sqrt(best) > 1.6) bw = kNoWord;
        EXPECT_EQ(as.word[i], bw) << i;
    }
    EXPECT_EQ(build_model(a, f, ModelConfig{}).instances.size(), f.size());
    EXPECT_LT(build_model(a, f, c).instances.size(), f.size());
    EXPECT_THROW(descriptor_squared_distance(std::vector<float>{1}, std::vector<float>{1, 2}),
                 std::invalid_argument);
}

TEST(Model, EmptyAlphabetGivesEmptyModel) {
    std::vector<Feature> f(5);
    EXPECT_TRUE(build_model(Alphabet{}, f, ModelConfig{}).instances.empty());
}

}  // namespace
}  // namespace recur3d
