// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/alphabet_learning.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

constexpr double kDelta = 0.1;
constexpr double kRel = 1e-9;  // incremental vs full: relative tolerance on ln L and BIC

LearnerSettings settings() {
    LearnerSettings s;
    s.delta_m = kDelta;
    return s;
}

std::vector<std::uint32_t> random_sequence(std::size_t n_features,
                                           std::size_t n,
                                           std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint32_t> u(0, static_cast<std::uint32_t>(n_features - 1));
    std::vector<std::uint32_t> seq(n);
    for (auto& s : seq) s = u(rng);
    return seq;
}

void expect_state_matches_full(AlphabetLearner& l) {
    const BicTerms inc = l.current();
    const Reconstruction r = l.reconstruction();
    const Reconstruction ref = reconstruct(l.alphabet(), l.model(), l.epsilon_m());
    EXPECT_EQ(r.points, ref.points);
    EXPECT_EQ(r.word, ref.word);
    const std::vector<std::int64_t> q(l.weights().begin(), l.weights().end());
    const double brute =
        brute_force_log_likelihood(l.cloud().points(), l.sigmas(), r.points, LikelihoodConfig{});
    const BicTerms full = l.full_recompute();
    EXPECT_EQ(q, std::vector<std::int64_t>(l.weights().begin(), l.weights().end()));
    EXPECT_NEAR(inc.log_likelihood, full.log_likelihood, kRel * std::abs(full.log_likelihood));
    EXPECT_NEAR(inc.log_likelihood, brute, kRel * std::abs(brute));
    EXPECT_NEAR(inc.bic, full.bic, kRel * std::abs(full.bic));
    EXPECT_EQ(inc.k, full.k);
    EXPECT_EQ(inc.instances, full.instances);
    EXPECT_EQ(inc.reconstruction_size, full.reconstruction_size);
}

class LearnerTest : public ::testing::Test {
protected:
    void SetUp() override {
        data_ = test::mixed_scene(0.02);
        features_ = test::cover_features(data_, kDelta / 2, kDelta, 8);
    }
    Dataset data_;
    std::vector<Feature> features_;
};

TEST_F(LearnerTest, EmptyAlphabetIsTheFloor) {
    AlphabetLearner l(data_, features_, settings());
    const BicTerms t = l.current();
    EXPECT_TRUE(std::isfinite(t.bic));
    EXPECT_EQ(t.instances, 0u);
    EXPECT_EQ(t.reconstruction_size, 0u);
    EXPECT_EQ(t.k, 0u);
    EXPECT_NEAR(t.log_likelihood,
                brute_force_log_likelihood(l.cloud().points(), l.sigmas(), {}, LikelihoodConfig{}),
                kRel * std::abs(t.log_likelihood));
}

// Random alphabets (accepting random candidates, improving or not) and random candidates:
// every incremental evaluation equals the full recomputation of A ∪ {c}.
TEST_F(LearnerTest, IncrementalEvaluateEqualsFullRecomputation) {
    AlphabetLearner l(data_, features_, settings());
    const auto seq = random_sequence(features_.size(), 40, 11);
    std::size_t next = 0;
    for (int step = 0; step < 5; ++step) {
        const std::span<const std::uint32_t> batch(seq.data() + next, 6);
        next += 6;
        const auto terms = l.evaluate(batch);
        for (std::size_t i = 0; i < batch.size(); ++i) {
            const BicTerms ref = l.evaluate_from_scratch(batch[i]);
            EXPECT_NEAR(terms[i].log_likelihood, ref.log_likelihood,
                        kRel * std::abs(ref.log_likelihood))
                << "step " << step << " candidate " << i;
            EXPECT_NEAR(terms[i].bic, ref.bic, kRel * std::abs(ref.bic));
            EXPECT_EQ(terms[i].k, ref.k);
            EXPECT_EQ(terms[i].instances, ref.instances);
            EXPECT_EQ(terms[i].reconstruction_size, ref.reconstruction_size);
        }
        const BicTerms accepted = l.accept(batch[step % 6]);
        EXPECT_NEAR(accepted.bic, terms[step % 6].bic, 1e-12 * std::abs(accepted.bic));
        expect_state_matches_full(l);
    }
    EXPECT_EQ(l.alphabet().words.size(), 5u);
}

TEST_F(LearnerTest, BicNeverIncreasesAndReplayRebuildsTheState) {
    AlphabetLearner l(data_, features_, settings());
    const auto seq = random_sequence(features_.size(), 60, 5);
    LearningConfig c;
    c.max_candidates = 60;
    std::size_t calls = 0;
    const auto history =
        learn_alphabet(l, seq, c, [&](const RoundRecord&, const AlphabetLearner&) { ++calls; });
    ASSERT_EQ(history.size(), 61u);  // round 0 + one round per candidate
    EXPECT_EQ(calls, history.size());
    std::size_t accepted = 0;
    for (std::size_t i = 1; i < history.size(); ++i) {
        EXPECT_LE(history[i].bic, history[i - 1].bic);
        if (history[i].accepted_feature >= 0) {
            ++accepted;
            EXPECT_LT(history[i].bic, history[i - 1].bic);
            EXPECT_EQ(history[i].alphabet_size, history[i - 1].alphabet_size + 1);
        }
        EXPECT_EQ(history[i].candidates_done, i);
    }
    EXPECT_GT(accepted, 0u);
    EXPECT_EQ(accepted, l.alphabet().words.size());
    EXPECT_LT(history.back().bic, history.front().bic);

    AlphabetLearner replay(data_, features_, settings());
    for (std::uint32_t f : l.accepted_features()) replay.accept(f);
    EXPECT_EQ(replay.current().bic, l.current().bic);  // bit for bit
    EXPECT_EQ(std::vector<std::int64_t>(replay.weights().begin(), replay.weights().end()),
              std::vector<std::int64_t>(l.weights().begin(), l.weights().end()));
    EXPECT_EQ(replay.reconstruction().points, l.reconstruction().points);
    expect_state_matches_full(l);
}

TEST_F(LearnerTest, ResumeEqualsUninterruptedRunAndPatienceStops) {
    const auto seq = random_sequence(features_.size(), 40, 8);
    LearningConfig c;
    c.max_candidates = 40;
    c.candidates_per_round = 3;
    AlphabetLearner straight(data_, features_, settings());
    const auto full = learn_alphabet(straight, seq, c);

    LearningConfig first = c;
    first.max_candidates = 21;
    AlphabetLearner part(data_, features_, settings());
    const auto h1 = learn_alphabet(part, seq, first);
    AlphabetLearner resumed(data_, features_, settings());
    for (std::uint32_t f : part.accepted_features()) resumed.accept(f);
    const LearningProgress p{h1.back().round, h1.back().candidates_done,
                             h1.back().failures_in_a_row};
    const auto h2 = learn_alphabet(resumed, seq, c, {}, p);
    EXPECT_EQ(resumed.accepted_features(), straight.accepted_features());
    EXPECT_EQ(resumed.current().bic, straight.current().bic);
    EXPECT_EQ(h1.size() - 1 + h2.size(), full.size() - 1);

    LearningConfig impatient = c;
    impatient.patience = 3;
    impatient.candidates_per_round = 1;
    AlphabetLearner l(data_, features_, settings());
    const auto h = learn_alphabet(l, seq, impatient);
    ASSERT_GE(h.size(), 2u);
    EXPECT_EQ(h.back().failures_in_a_row, 3u);
    for (std::size_t i = 0; i + 1 < h.size(); ++i) EXPECT_LT(h[i].failures_in_a_row, 3u);
}

TEST_F(LearnerTest, BitIdenticalWithOneAndFourThreads) {
    const auto seq = random_sequence(features_.size(), 32, 21);
    LearningConfig c;
    c.max_candidates = 32;
    c.candidates_per_round = 4;
    const auto run = [&](int threads) {
        tbb::task_arena arena(threads);
        std::vector<RoundRecord> h;
        std::vector<std::uint32_t> accepted;
        std::vector<std::int64_t> q;
        arena.execute([&] {
            AlphabetLearner l(data_, features_, settings());
            h = learn_alphabet(l, seq, c);
            accepted = l.accepted_features();
            q.assign(l.weights().begin(), l.weights().end());
        });
        return std::make_tuple(h, accepted, q);
    };
    const auto [h1, a1, q1] = run(1);
    const auto [h4, a4, q4] = run(4);
    EXPECT_EQ(a1, a4);
    EXPECT_EQ(q1, q4);
    ASSERT_EQ(h1.size(), h4.size());
    for (std::size_t i = 0; i < h1.size(); ++i) {
        EXPECT_EQ(h1[i].bic, h4[i].bic);
        EXPECT_EQ(h1[i].log_likelihood, h4[i].log_likelihood);
        EXPECT_EQ(h1[i].accepted_feature, h4[i].accepted_feature);
    }
}

TEST_F(LearnerTest, KnownAlphabetEncodesToTheSameState) {
    AlphabetLearner l(data_, features_, settings());
    LearningConfig c;
    c.max_candidates = 30;
    learn_alphabet(l, random_sequence(features_.size(), 30, 2), c);
    const AlphabetLearner encoded(data_, features_, settings(), &l.alphabet());
    EXPECT_EQ(encoded.current().bic, l.current().bic);
    EXPECT_EQ(encoded.model().instances.size(), l.model().instances.size());
    EXPECT_EQ(encoded.reconstruction().points, l.reconstruction().points);
}

TEST(LearnerScenes, PlanesOnlySceneNeedsFewWords) {
    const Dataset d = test::planes_scene(0.02);
    const auto features = test::cover_features(d, kDelta / 2, kDelta, 8);
    AlphabetLearner l(d, features, settings());
    LearningConfig c;
    c.max_candidates = 80;
    learn_alphabet(l, random_sequence(features.size(), 80, 3), c);
    EXPECT_GE(l.alphabet().words.size(), 1u);
    EXPECT_LE(l.alphabet().words.size(), 8u) << "features: " << features.size();
}

TEST(LearnerScenes, RepeatedObjectsReuseTheirWords) {
    std::vector<Eigen::Isometry3d> poses;
    const int copies = 8;
    const Dataset d = test::repeated_objects_scene(copies, &poses);
    const auto features = test::repeated_object_features(d, poses, kDelta / 2, kDelta, 8);
    const std::size_t per_copy = features.size() / copies;
    AlphabetLearner l(d, features, settings());
    LearningConfig c;
    c.max_candidates = 3 * per_copy;
    learn_alphabet(l, random_sequence(features.size(), c.max_candidates, 9), c);
    const std::size_t n_words = l.alphabet().words.size();
    EXPECT_GE(n_words, 1u);
    EXPECT_LE(n_words, per_copy) << "a separate word per copy would need " << features.size();
    // The same place on every copy takes the same word.
    std::size_t same = 0, total = 0;
    for (std::size_t k = 0; k < per_copy; ++k)
        for (int cpy = 1; cpy < copies; ++cpy) {
            ++total;
            same += l.instance_word(static_cast<std::uint32_t>(k)) ==
                    l.instance_word(static_cast<std::uint32_t>(cpy * per_copy + k));
        }
    EXPECT_GE(static_cast<double>(same), 0.9 * static_cast<double>(total));
    // Words made on one copy explain the others. Some copy must have supplied no word (with a
    // word source on every copy, the test would show no reuse at all), and the points of each
    // such copy must still be reconstructed, by instances of words made elsewhere: an R̂ point
    // within 2σ_i (one beam spacing) of nearly every point.
    std::set<std::uint32_t> source_copies;
    for (const auto& w : l.alphabet().words)
        source_copies.insert(w.source_feature / static_cast<std::uint32_t>(per_copy));
    EXPECT_EQ(l.model().instances.size(), features.size());
    ASSERT_LT(source_copies.size(), static_cast<std::size_t>(copies))
        << "every copy supplied a word: nothing shows that words carry over";
    const Reconstruction r = l.reconstruction();
    const KdTree tree(r.points);
    const std::size_t points_per_copy = l.cloud().size() / static_cast<std::size_t>(copies);
    ASSERT_EQ(points_per_copy * static_cast<std::size_t>(copies), l.cloud().size());
    for (std::uint32_t cpy = 0; cpy < static_cast<std::uint32_t>(copies); ++cpy) {
        if (source_copies.count(cpy) != 0) continue;
        std::size_t near = 0;
        for (std::size_t i = cpy * points_per_copy; i < (cpy + 1) * points_per_copy; ++i) {
            Neighbor n;
            if (tree.nearest(l.cloud().points()[i], n) &&
                std::sqrt(static_cast<double>(n.squared_dist)) <= 2.0 * l.sigmas()[i])
                ++near;
        }
        EXPECT_GE(static_cast<double>(near), 0.95 * static_cast<double>(points_per_copy))
            << "copy " << cpy << " (no word of its own) is poorly reconstructed";
    }
}

}  // namespace
}  // namespace recur3d
