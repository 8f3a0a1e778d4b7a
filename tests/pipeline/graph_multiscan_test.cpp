// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The flow graph on several scans at once. The five scans of the `tiny_multi` preset (largest
// first) are more than the limiter lets in (kScansInFlight = 4 in pipeline/graph.cpp), so the
// fifth waits for the collector's decrement; the unlimited feature node runs the others
// together, they finish in any order, and the sequencer must hand them on in scan order, or
// the learner would see the features reordered (or start before the last scan is done). The
// serial driver and the graph, at 1 and 4 threads, must agree bit for bit: alphabet, model,
// history, metrics. Each run sits in a task_arena of its thread count, so that 4 threads run
// even on a 2-core machine (global_control alone only caps the default arena).
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <set>

#include "pipeline/run.hpp"
#include "sim/simulator.hpp"

namespace recur3d::pipeline {
namespace {

const Dataset& multi() {
    static const Dataset d = simulate_preset("tiny_multi", 7, SimulatorConfig{});
    return d;
}

PipelineConfig small_config() {
    PipelineConfig c;
    c.learning.max_candidates = 12;
    c.learning.candidates_per_round = 4;
    return c;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

#define EXPECT_SAME_BITS(a, b) \
    EXPECT_TRUE(same_bits((a), (b))) << #a << ": " << (a) << " vs " << (b)

void expect_same_coverage(const CoverageAt& a, const CoverageAt& b) {
    EXPECT_SAME_BITS(a.sigma_factor, b.sigma_factor);
    EXPECT_EQ(a.inliers, b.inliers);
    EXPECT_EQ(a.outliers, b.outliers);
    EXPECT_SAME_BITS(a.inlier_rate, b.inlier_rate);
    EXPECT_SAME_BITS(a.outlier_rate, b.outlier_rate);
}

// Everything a run produces except its wall times.
void expect_same(const RunResult& a, const RunResult& b) {
    const io::ModelFile& x = a.file;
    const io::ModelFile& y = b.file;
    ASSERT_EQ(x.alphabet.words.size(), y.alphabet.words.size());
    for (std::size_t w = 0; w < x.alphabet.words.size(); ++w) {
        EXPECT_EQ(x.alphabet.words[w].points, y.alphabet.words[w].points) << "word " << w;
        EXPECT_EQ(x.alphabet.words[w].descriptor, y.alphabet.words[w].descriptor) << "word " << w;
        EXPECT_EQ(x.alphabet.words[w].source_scan, y.alphabet.words[w].source_scan);
        EXPECT_EQ(x.alphabet.words[w].source_feature, y.alphabet.words[w].source_feature);
    }
    ASSERT_EQ(x.model.instances.size(), y.model.instances.size());
    for (std::size_t i = 0; i < x.model.instances.size(); ++i) {
        EXPECT_EQ(x.model.instances[i].word, y.model.instances[i].word) << "instance " << i;
        EXPECT_EQ(x.model.instances[i].feature, y.model.instances[i].feature) << "instance " << i;
        EXPECT_EQ(std::memcmp(x.model.instances[i].T_world_word.data(),
                              y.model.instances[i].T_world_word.data(), 16 * sizeof(double)),
                  0)
            << "pose of instance " << i;
    }
    ASSERT_EQ(x.history.size(), y.history.size());
    for (std::size_t r = 0; r < x.history.size(); ++r) {
        const RoundRecord& p = x.history[r];
        const RoundRecord& q = y.history[r];
        EXPECT_EQ(p.round, q.round) << r;
        EXPECT_EQ(p.candidates_done, q.candidates_done) << r;
        EXPECT_EQ(p.alphabet_size, q.alphabet_size) << r;
        EXPECT_SAME_BITS(p.bic, q.bic);
        EXPECT_SAME_BITS(p.log_likelihood, q.log_likelihood);
        EXPECT_EQ(p.k, q.k) << r;
        EXPECT_EQ(p.instances, q.instances) << r;
        EXPECT_EQ(p.reconstruction_size, q.reconstruction_size) << r;
        EXPECT_EQ(p.accepted_feature, q.accepted_feature) << r;
        EXPECT_EQ(p.failures_in_a_row, q.failures_in_a_row) << r;
    }
    EXPECT_EQ(x.accepted_features, y.accepted_features);
    EXPECT_SAME_BITS(x.bic, y.bic);
    EXPECT_SAME_BITS(x.log_likelihood, y.log_likelihood);
    EXPECT_SAME_BITS(x.epsilon_m, y.epsilon_m);
    ASSERT_EQ(x.has_metrics, y.has_metrics);
    const Metrics& m = x.metrics;
    const Metrics& n = y.metrics;
    EXPECT_EQ(m.alphabet_size, n.alphabet_size);
    EXPECT_EQ(m.instances, n.instances);
    EXPECT_EQ(m.word_points, n.word_points);
    EXPECT_EQ(m.data_points, n.data_points);
    EXPECT_EQ(m.sparse_data_points, n.sparse_data_points);
    EXPECT_EQ(m.reconstruction_points, n.reconstruction_points);
    EXPECT_EQ(m.model_bytes, n.model_bytes);
    EXPECT_EQ(m.original_bytes, n.original_bytes);
    EXPECT_SAME_BITS(m.compression_rate, n.compression_rate);
    EXPECT_EQ(m.model_gzip_bytes, n.model_gzip_bytes);
    EXPECT_EQ(m.original_gzip_bytes, n.original_gzip_bytes);
    EXPECT_SAME_BITS(m.gzip_rate, n.gzip_rate);
    expect_same_coverage(m.at_sigma, n.at_sigma);
    expect_same_coverage(m.at_2sigma, n.at_2sigma);
    EXPECT_SAME_BITS(m.ceiling_inlier_rate, n.ceiling_inlier_rate);
    EXPECT_SAME_BITS(m.ceiling_inlier_rate_2sigma, n.ceiling_inlier_rate_2sigma);
    EXPECT_EQ(x.has_reduction, y.has_reduction);
    EXPECT_EQ(x.reduction.removed, y.reduction.removed);
    EXPECT_SAME_BITS(x.reduction.bic_after, y.reduction.bic_after);
    EXPECT_EQ(x.command, y.command);
    EXPECT_EQ(x.config_yaml, y.config_yaml);
    EXPECT_EQ(x.input_points, y.input_points);
    EXPECT_EQ(a.reconstruction.points, b.reconstruction.points);
    EXPECT_EQ(a.reconstruction.word, b.reconstruction.word);
    EXPECT_EQ(a.feature_count, b.feature_count);
    EXPECT_EQ(a.features.interest, b.features.interest);
    EXPECT_EQ(a.features.uniform, b.features.uniform);
}

RunResult run_with_threads(bool graph,
                           int threads,
                           const PipelineConfig& config,
                           const Alphabet* fixed_alphabet = nullptr) {
    const tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    RunOptions options;
    options.show_progress = false;
    options.fixed_alphabet = fixed_alphabet;
    RunResult result;
    tbb::task_arena(threads).execute([&] {
        result = graph ? run_graph(multi(), config, options) : run_serial(multi(), config, options);
    });
    return result;
}

// The serial driver on one thread: the reference every other run must equal.
const RunResult& reference() {
    static const RunResult r = run_with_threads(false, 1, small_config());
    return r;
}

TEST(GraphMultiScan, PresetHasMoreScansThanTheGraphLetsInAtOnce) {
    const Dataset& d = multi();
    ASSERT_GT(d.scans.size(), 4u) << "kScansInFlight = 4: the limiter must hold a scan back";
    std::set<std::size_t> sizes;
    for (const Scan& s : d.scans) sizes.insert(s.points.size());
    EXPECT_EQ(sizes.size(), d.scans.size()) << "every scan a different size";
    // The first scan is the largest, so with several threads it tends to finish last: the
    // sequencer then has later scans to hold back.
    for (std::size_t s = 1; s < d.scans.size(); ++s)
        EXPECT_GT(d.scans[0].points.size(), d.scans[s].points.size());
}

TEST(GraphMultiScan, TheModelDependsOnEveryScan) {
    // Words were learned, and every scan has instances, so a scan dropped, duplicated or
    // reordered by the graph would change the model.
    const RunResult& r = reference();
    ASSERT_GT(r.file.alphabet.words.size(), 1u);
    const DatasetFeatures features = extract_features(multi(), small_config().features);
    ASSERT_EQ(features.features.size(), r.feature_count);
    std::set<std::uint32_t> scans_with_instances;
    for (const Instance& m : r.file.model.instances)
        scans_with_instances.insert(features.features[m.feature].scan);
    EXPECT_EQ(scans_with_instances.size(), multi().scans.size());
}

TEST(GraphMultiScan, SerialAndGraphAgreeBitForBitAtOneAndFourThreads) {
    const PipelineConfig config = small_config();
    expect_same(reference(), run_with_threads(false, 4, config));
    expect_same(reference(), run_with_threads(true, 1, config));
    // Scans finish in whatever order the threads take them: try twice.
    for (int repeat = 0; repeat < 2; ++repeat) {
        SCOPED_TRACE(repeat);
        expect_same(reference(), run_with_threads(true, 4, config));
    }
}

TEST(GraphMultiScan, RefinementAgreesToo) {
    PipelineConfig config = small_config();
    config.refinement.iterations = 2;
    const RunResult serial = run_with_threads(false, 1, config);
    ASSERT_TRUE(serial.file.has_reduction);
    expect_same(serial, run_with_threads(true, 4, config));
}

TEST(GraphMultiScan, EncodingSeveralScansAgrees) {
    const PipelineConfig config = small_config();
    const Alphabet& alphabet = reference().file.alphabet;
    const RunResult serial = run_with_threads(false, 1, config, &alphabet);
    EXPECT_EQ(serial.file.command, "encode");
    EXPECT_FALSE(serial.file.model.instances.empty());
    expect_same(serial, run_with_threads(true, 4, config, &alphabet));
}

}  // namespace
}  // namespace recur3d::pipeline
