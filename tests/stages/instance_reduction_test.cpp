// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/instance_reduction.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

constexpr double kDelta = 0.1;
constexpr double kRel = 1e-9;

class ReductionTest : public ::testing::Test {
protected:
    void SetUp() override {
        data_ = test::mixed_scene(0.02);
        features_ = test::cover_features(data_, kDelta / 2, kDelta, 8);
        settings_.delta_m = kDelta;
    }
    std::unique_ptr<AlphabetLearner> learned() {
        auto l = std::make_unique<AlphabetLearner>(data_, features_, settings_);
        std::mt19937 rng(4);
        std::uniform_int_distribution<std::uint32_t> u(
            0, static_cast<std::uint32_t>(features_.size() - 1));
        std::vector<std::uint32_t> seq(40);
        for (auto& s : seq) s = u(rng);
        LearningConfig c;
        c.max_candidates = seq.size();
        learn_alphabet(*l, seq, c);
        return l;
    }
    Dataset data_;
    std::vector<Feature> features_;
    LearnerSettings settings_;
};

// ln L of a model from scratch, with M = |R̂| or a given M.
double scratch_log_likelihood(const AlphabetLearner& l, const Model& m, std::size_t fixed_m = 0) {
    const Reconstruction r = reconstruct(l.alphabet(), m, l.epsilon_m());
    const auto q = neighbour_weights(l.cloud().points(), l.sigmas(), r.points, 3.0);
    const auto c = likelihood_constants(l.sigmas(), LikelihoodConfig{});
    return log_likelihood_from_weights(q, fixed_m > 0 ? fixed_m : r.points.size(), c);
}

TEST_F(ReductionTest, RemovalEffectEqualsFullRecomputation) {
    auto l = learned();
    std::mt19937 rng(6);
    std::uniform_int_distribution<std::uint32_t> u(
        0, static_cast<std::uint32_t>(features_.size() - 1));
    for (int trial = 0; trial < 12; ++trial) {
        const std::uint32_t f = u(rng);
        if (l->instance_word(f) == kNoWord) continue;
        const auto effect = l->evaluate_removal(f);
        Model m = l->model();
        std::erase_if(m.instances, [&](const Instance& i) { return i.feature == f; });
        const double full = scratch_log_likelihood(*l, m);
        const double fixed = scratch_log_likelihood(*l, m, l->current().reconstruction_size);
        EXPECT_NEAR(effect.log_likelihood, full, kRel * std::abs(full));
        EXPECT_NEAR(effect.log_likelihood_fixed_m, fixed, kRel * std::abs(fixed));
        EXPECT_EQ(effect.reconstruction_size,
                  reconstruct(l->alphabet(), m, l->epsilon_m()).points.size());
        if (trial % 2 == 0) l->remove_instance(f);
    }
}

TEST_F(ReductionTest, NeverLowersLnLAndNeverTouchesTheAlphabet) {
    for (bool fixed_m : {false, true}) {
        auto l = learned();
        const Alphabet before = l->alphabet();
        ReductionConfig c;
        c.hold_m_fixed = fixed_m;
        const ReductionReport r = reduce_instances(*l, c);
        EXPECT_GE(r.log_likelihood_after,
                  r.log_likelihood_before - kRel * std::abs(r.log_likelihood_before));
        // The paper's rule removes many instances (M shrinks); with M fixed only exact voxel-level
        // redundancy goes, which this scene (ε below the point spacing) hardly has.
        if (!fixed_m) {
            EXPECT_GT(r.removed, 0u);
        }
        EXPECT_EQ(r.instances_after, r.instances_before - r.removed);
        EXPECT_EQ(l->model().instances.size(), r.instances_after);
        EXPECT_EQ(r.evaluated, r.instances_before);
        ASSERT_EQ(l->alphabet().words.size(), before.words.size());
        for (std::size_t w = 0; w < before.words.size(); ++w) {
            EXPECT_EQ(l->alphabet().words[w].points, before.words[w].points);
            EXPECT_EQ(l->alphabet().words[w].descriptor, before.words[w].descriptor);
        }
        // The incremental state after thousands of removals equals a rebuild from scratch.
        const BicTerms inc = l->current();
        const auto q = std::vector<std::int64_t>(l->weights().begin(), l->weights().end());
        const Reconstruction rec = l->reconstruction();
        EXPECT_EQ(rec.points, reconstruct(l->alphabet(), l->model(), l->epsilon_m()).points);
        const BicTerms full = l->full_recompute();
        EXPECT_EQ(q, std::vector<std::int64_t>(l->weights().begin(), l->weights().end()));
        EXPECT_NEAR(inc.log_likelihood, full.log_likelihood, kRel * std::abs(full.log_likelihood));
        EXPECT_EQ(inc.instances, full.instances);
        EXPECT_EQ(r.log_likelihood_after, inc.log_likelihood);
        if (r.removed > 0) {
            EXPECT_THROW(l->evaluate(std::vector<std::uint32_t>{0}), std::logic_error);
        }
    }
}

}  // namespace
}  // namespace recur3d
