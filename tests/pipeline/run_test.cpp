// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The serial driver and the flow graph, at 1 and 4 threads, must give the same model bit for bit.
#include "pipeline/run.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstring>

#include "sim/simulator.hpp"

namespace recur3d::pipeline {
namespace {

PipelineConfig small_config() {
    PipelineConfig c;
    c.learning.max_candidates = 40;
    c.learning.candidates_per_round = 4;
    return c;
}

const Dataset& tiny() {
    static const Dataset d = simulate_preset("tiny", 3, SimulatorConfig{});
    return d;
}

void expect_same(const RunResult& a, const RunResult& b) {
    const io::ModelFile& x = a.file;
    const io::ModelFile& y = b.file;
    ASSERT_EQ(x.alphabet.words.size(), y.alphabet.words.size());
    for (std::size_t w = 0; w < x.alphabet.words.size(); ++w) {
        EXPECT_EQ(x.alphabet.words[w].points, y.alphabet.words[w].points);
        EXPECT_EQ(x.alphabet.words[w].descriptor, y.alphabet.words[w].descriptor);
    }
    ASSERT_EQ(x.model.instances.size(), y.model.instances.size());
    for (std::size_t i = 0; i < x.model.instances.size(); ++i) {
        EXPECT_EQ(x.model.instances[i].word, y.model.instances[i].word);
        EXPECT_EQ(x.model.instances[i].feature, y.model.instances[i].feature);
        EXPECT_TRUE(x.model.instances[i].T_world_word.matrix() ==
                    y.model.instances[i].T_world_word.matrix());
    }
    ASSERT_EQ(x.history.size(), y.history.size());
    for (std::size_t r = 0; r < x.history.size(); ++r) {
        // Bitwise: the same doubles, not merely close ones.
        EXPECT_EQ(std::memcmp(&x.history[r].bic, &y.history[r].bic, sizeof(double)), 0) << r;
        EXPECT_EQ(x.history[r].accepted_feature, y.history[r].accepted_feature) << r;
    }
    EXPECT_EQ(std::memcmp(&x.bic, &y.bic, sizeof(double)), 0);
    EXPECT_EQ(x.metrics.at_2sigma.inliers, y.metrics.at_2sigma.inliers);
    EXPECT_EQ(x.metrics.at_2sigma.outliers, y.metrics.at_2sigma.outliers);
    EXPECT_EQ(a.reconstruction.points, b.reconstruction.points);
}

RunResult run_with_threads(bool graph, int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    RunOptions options;
    options.show_progress = false;
    return graph ? run_graph(tiny(), small_config(), options)
                 : run_serial(tiny(), small_config(), options);
}

TEST(Run, SerialAndGraphAgreeBitForBitAtOneAndFourThreads) {
    const RunResult reference = run_with_threads(false, 1);
    ASSERT_GT(reference.file.alphabet.words.size(), 0u) << "the tiny scene learned no word";
    expect_same(reference, run_with_threads(false, 4));
    expect_same(reference, run_with_threads(true, 1));
    expect_same(reference, run_with_threads(true, 4));
}

// Pose refinement runs in both drivers and keeps them bit-identical.
TEST(Run, RefinedPosesAgreeBetweenDriversAndThreadCounts) {
    PipelineConfig c = small_config();
    c.refinement.iterations = 3;
    RunOptions options;
    options.show_progress = false;
    RunResult serial, graph;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        serial = run_serial(tiny(), c, options);
    }
    {
        tbb::global_control four(tbb::global_control::max_allowed_parallelism, 4);
        graph = run_graph(tiny(), c, options);
    }
    expect_same(serial, graph);
    // The refinement moved instances off their features' frames, and it was timed.
    const RunResult plain = run_with_threads(false, 2);
    std::size_t moved = 0;
    for (std::size_t i = 0;
         i < serial.file.model.instances.size() && i < plain.file.model.instances.size(); ++i)
        if (!(serial.file.model.instances[i].T_world_word.matrix() ==
              plain.file.model.instances[i].T_world_word.matrix()))
            ++moved;
    EXPECT_GT(moved, 0u);
    bool timed = false;
    for (const auto& [stage, s] : serial.file.timings_s) timed = timed || stage == "refinement";
    EXPECT_TRUE(timed);
}

// With learning.min_candidate_support, only features with that support become words.
TEST(Run, CandidatesComeOnlyFromFeaturesWithEnoughSupport) {
    PipelineConfig c = small_config();
    const DatasetFeatures features = extract_features(tiny(), c.features);
    std::vector<std::uint32_t> support;
    for (const Feature& f : features.features) support.push_back(f.support);
    std::sort(support.begin(), support.end());
    c.learning.min_candidate_support = support[support.size() / 2];  // the median
    RunOptions options;
    options.show_progress = false;
    const RunResult r = run_serial(tiny(), c, options);
    ASSERT_FALSE(r.file.accepted_features.empty());
    for (std::uint32_t f : r.file.accepted_features)
        EXPECT_GE(features.features[f].support, c.learning.min_candidate_support)
            << "feature " << f;
    for (const RoundRecord& h : r.file.history) {
        if (h.accepted_feature < 0) continue;
        EXPECT_GE(features.features[static_cast<std::size_t>(h.accepted_feature)].support,
                  c.learning.min_candidate_support);
    }
}

TEST(Run, HistoryStartsAtTheEmptyAlphabetAndBicNeverRises) {
    const RunResult r = run_with_threads(true, 2);
    ASSERT_FALSE(r.file.history.empty());
    EXPECT_EQ(r.file.history.front().alphabet_size, 0u);
    EXPECT_EQ(r.file.history.front().round, 0u);
    for (std::size_t i = 1; i < r.file.history.size(); ++i)
        EXPECT_LE(r.file.history[i].bic, r.file.history[i - 1].bic) << "round " << i;
    EXPECT_EQ(r.file.accepted_features.size(), r.file.alphabet.words.size());
}

TEST(Run, EncodeWithTheLearnedAlphabetKeepsTheAlphabet) {
    const RunResult learned = run_with_threads(true, 2);
    RunOptions options;
    options.show_progress = false;
    options.fixed_alphabet = &learned.file.alphabet;
    const RunResult encoded = run_graph(tiny(), small_config(), options);
    EXPECT_EQ(encoded.file.alphabet.words.size(), learned.file.alphabet.words.size());
    EXPECT_TRUE(encoded.file.history.empty());
    EXPECT_EQ(encoded.file.command, "encode");
    // The same data with its own alphabet: coverage stays within a few points of learning's.
    EXPECT_NEAR(encoded.file.metrics.at_2sigma.inlier_rate,
                learned.file.metrics.at_2sigma.inlier_rate, 0.05);
}

}  // namespace
}  // namespace recur3d::pipeline
