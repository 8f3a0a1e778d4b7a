// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/learning_session.hpp"
#include "stages/alphabet_learning.hpp"
#include "stages/feature_extraction.hpp"
#include "stages/reconstruction.hpp"

namespace recur3d::pipeline {

/// Evaluates a learning round: slot i holds the BIC terms of A ∪ {batch[i]}. Empty = the
/// learner's own evaluate(); pipeline/distributed.hpp shares the candidates over MPI ranks.
using RoundEvaluator = std::function<std::vector<BicTerms>(const AlphabetLearner& learner,
                                                           std::span<const std::uint32_t> batch)>;

/// What a learn or encode run needs besides the config.
struct RunOptions {
    std::string input_path;                    ///< recorded in the model file
    bool show_progress = true;                 ///< progress line on the terminal
    const Alphabet* fixed_alphabet = nullptr;  ///< encode: model with this alphabet, learn nothing
    RoundCallback on_round;                    ///< after every learning round
    CheckpointOptions checkpoints;             ///< checkpoint file, interval, state to resume from
    bool metrics = true;  ///< the model's metrics (inliers, outliers, rates); compress skips them
    RoundEvaluator evaluate_round;  ///< how a round's candidates are evaluated (empty: in-process)
};

/// What a run produces: the model file contents and R̂ (for the PLY).
struct RunResult {
    io::ModelFile file;
    Reconstruction reconstruction;
    FeatureCounts features;  ///< totals over all scans
    std::size_t feature_count = 0;
    /// Features of scan s are [feature_scan_begin[s], feature_scan_begin[s + 1]).
    std::vector<std::size_t> feature_scan_begin;
};

/// The learner's settings from the config (δ from features.delta_m).
LearnerSettings learner_settings(const PipelineConfig& config);

/// The serial reference: features → learning → refinement → reduction → metrics, plain calls.
/// Same output as run_graph, bit for bit. Neither driver writes files other than checkpoints:
/// run_experiment (pipeline/experiment.hpp) writes the model file and pictures.
RunResult run_serial(const Dataset& data, const PipelineConfig& config, const RunOptions& options);

/// The same as a oneTBB flow graph (pipeline/graph.cpp).
RunResult run_graph(const Dataset& data, const PipelineConfig& config, const RunOptions& options);

/// Stages shared by both drivers once features exist (kept in one place so the two cannot drift).
namespace detail {
/// Pose refinement (if refinement.iterations > 0): every instance's pose fitted by ICP, then
/// the learner's state rebuilt; logs the criterion before and after.
void refine(AlphabetLearner& learner, const PipelineConfig& config, RunResult& result);
/// Instance reduction (if enabled) into result.file; logs the before/after counts.
void reduce(AlphabetLearner& learner,
            const PipelineConfig& config,
            const RunOptions& options,
            RunResult& result);
/// Metrics and the model file contents from a learner after learning and reduction.
void finish(const AlphabetLearner& learner,
            const Dataset& data,
            const PipelineConfig& config,
            const RunOptions& options,
            std::vector<RoundRecord> history,
            RunResult& result);
/// Adds a stage's wall time to the result's timings.
void add_timing(RunResult& result, const std::string& stage, double seconds);
/// Concatenates per-scan features in scan order.
DatasetFeatures concatenate(std::vector<ScanFeatures> scans);
}  // namespace detail

}  // namespace recur3d::pipeline
