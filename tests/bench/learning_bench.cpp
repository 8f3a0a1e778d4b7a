// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Incremental candidate evaluation against full recomputation of A ∪ {c}, side by side, on two
// scenes: /0 = the simulated corridor_person preset (53,775 points, the target scene,
// features from stages/feature_extraction), state after 100 learning candidates; /1 = a
// synthetic room corner with eight boxes (~63k points, 7 mm grid), state after up to 400
// candidates (at most 8 words). Compare the medians:
//   build/tests/learning_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "sim/simulator.hpp"
#include "stages/alphabet_learning.hpp"
#include "stages/feature_extraction.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

struct Setup {
    Dataset data;
    std::vector<Feature> features;
    std::unique_ptr<AlphabetLearner> learner;
    std::vector<std::uint32_t> candidates;
};

Setup make_corridor() {
    Setup x;
    x.data = simulate_preset("corridor_person", 1, SimulatorConfig{});
    const FeatureConfig fc;
    x.features = extract_features(x.data, fc).features;
    LearnerSettings settings;
    settings.delta_m = fc.delta_m;
    x.learner = std::make_unique<AlphabetLearner>(x.data, x.features, settings);
    std::mt19937 rng(1);
    std::uniform_int_distribution<std::uint32_t> u(
        0, static_cast<std::uint32_t>(x.features.size() - 1));
    std::vector<std::uint32_t> seq(100);
    for (auto& c : seq) c = u(rng);
    LearningConfig lc;
    lc.max_candidates = seq.size();
    learn_alphabet(*x.learner, seq, lc);
    for (int i = 0; i < 16; ++i) x.candidates.push_back(u(rng));
    return x;
}

Setup& setup(std::int64_t scene) {
    if (scene == 0) {
        static Setup corridor = make_corridor();
        return corridor;
    }
    static Setup s = [] {
        Setup x;
        x.data = test::mixed_scene(0.007);
        for (int b = 0; b < 6; ++b) {  // small boxes at several yaws: edges and corners to learn
            Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
            T.linear() = Eigen::AngleAxisd(0.4 * b, Eigen::Vector3d::UnitZ()).toRotationMatrix();
            T.translation() = Eigen::Vector3d(0.15 + 0.17 * b, 0.85, 0.0);
            for (const auto& p :
                 test::box_surface(T, Eigen::Vector3d(0.08, 0.06, 0.05 + 0.02 * b), 0.007))
                x.data.scans[0].points.push_back(p);
        }
        x.features = test::cover_features(x.data, 0.05, 0.1, 10);
        LearnerSettings settings;
        settings.delta_m = 0.1;
        x.learner = std::make_unique<AlphabetLearner>(x.data, x.features, settings);
        std::mt19937 rng(1);
        std::uniform_int_distribution<std::uint32_t> u(
            0, static_cast<std::uint32_t>(x.features.size() - 1));
        std::vector<std::uint32_t> seq(400);
        for (auto& c : seq) c = u(rng);
        // Accept improving candidates until the alphabet has 8 words, as learning would.
        for (std::uint32_t c : seq) {
            if (x.learner->alphabet().words.size() >= 8) break;
            const std::uint32_t one[] = {c};
            if (x.learner->evaluate(one)[0].bic < x.learner->current().bic) x.learner->accept(c);
        }
        for (int i = 0; i < 16; ++i) x.candidates.push_back(u(rng));
        return x;
    }();
    return s;
}

void BM_IncrementalEvaluate(benchmark::State& state) {
    Setup& s = setup(state.range(0));
    std::size_t i = 0;
    for (auto _ : state) {
        const std::uint32_t one[] = {s.candidates[i++ % s.candidates.size()]};
        benchmark::DoNotOptimize(s.learner->evaluate(one));
    }
    state.counters["points"] = static_cast<double>(s.learner->cloud().size());
    state.counters["features"] = static_cast<double>(s.features.size());
    state.counters["words"] = static_cast<double>(s.learner->alphabet().words.size());
}

void BM_FullRecomputation(benchmark::State& state) {
    Setup& s = setup(state.range(0));
    std::size_t i = 0;
    for (auto _ : state)
        benchmark::DoNotOptimize(
            s.learner->evaluate_from_scratch(s.candidates[i++ % s.candidates.size()]));
}

BENCHMARK(BM_IncrementalEvaluate)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(32);
BENCHMARK(BM_FullRecomputation)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(4);

}  // namespace
}  // namespace recur3d

BENCHMARK_MAIN();
