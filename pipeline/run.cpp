// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/run.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>

#include "io/model_file.hpp"
#include "pipeline/progress.hpp"
#include "stages/instance_reduction.hpp"
#include "stages/metrics.hpp"
#include "stages/pose_refinement.hpp"

namespace recur3d::pipeline {

LearnerSettings learner_settings(const PipelineConfig& config) {
    LearnerSettings s;
    s.delta_m = config.features.delta_m;
    s.epsilon_m = config.reconstruction.epsilon_m;
    s.words = config.words;
    s.model = config.model;
    s.likelihood = config.likelihood;
    return s;
}

namespace detail {

void add_timing(RunResult& result, const std::string& stage, double seconds) {
    result.file.timings_s.emplace_back(stage, seconds);
}

void refine(AlphabetLearner& learner, const PipelineConfig& config, RunResult& result) {
    if (config.refinement.iterations == 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    const BicTerms before = learner.current();
    std::vector<std::uint32_t> words(learner.features().size());
    for (std::size_t f = 0; f < words.size(); ++f)
        words[f] = learner.instance_word(static_cast<std::uint32_t>(f));
    const BicTerms after = learner.set_instance_poses(
        refine_instance_poses(learner.cloud(), learner.sigmas(), learner.alphabet(),
                              learner.features(), words, config.refinement));
    spdlog::info(
        "pose refinement ({} ICP iterations): BIC {:.6g} -> {:.6g}, ln L {:.6g} -> {:.6g}, "
        "|R^| {} -> {}",
        config.refinement.iterations, before.bic, after.bic, before.log_likelihood,
        after.log_likelihood, before.reconstruction_size, after.reconstruction_size);
    add_timing(result, "refinement",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void reduce(AlphabetLearner& learner,
            const PipelineConfig& config,
            const RunOptions& options,
            RunResult& result) {
    if (!config.reduction.enabled) return;
    const auto t0 = std::chrono::steady_clock::now();
    io::ModelFile& f = result.file;
    // Sequential and long on large sets (one decision per instance): it shows its progress.
    Progress progress("reduce", learner.current().instances, options.show_progress);
    f.reduction = reduce_instances(learner, config.reduction,
                                   [&](std::size_t done, std::size_t) { progress.update(done); });
    progress.finish();
    f.has_reduction = true;
    spdlog::info(
        "instance reduction: |M| {} -> {} ({} removed), ln L {:.6g} -> {:.6g}, "
        "covered points {} -> {}",
        f.reduction.instances_before, f.reduction.instances_after, f.reduction.removed,
        f.reduction.log_likelihood_before, f.reduction.log_likelihood_after,
        f.reduction.covered_before, f.reduction.covered_after);
    add_timing(result, "reduction",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void finish(const AlphabetLearner& learner,
            const Dataset& data,
            const PipelineConfig& config,
            const RunOptions& options,
            std::vector<RoundRecord> history,
            RunResult& result) {
    const auto t0 = std::chrono::steady_clock::now();
    io::ModelFile& f = result.file;
    f.alphabet = learner.alphabet();
    f.model = learner.model();
    result.reconstruction = learner.reconstruction();
    if (options.metrics) {
        f.metrics = compute_metrics(learner.cloud(), learner.sigmas(), f.alphabet, f.model,
                                    result.reconstruction, config.metrics);
        f.has_metrics = true;
    }
    add_timing(result, "metrics",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

    const BicTerms terms = learner.current();
    f.bic = terms.bic;
    f.log_likelihood = terms.log_likelihood;
    f.epsilon_m = learner.epsilon_m();
    f.history = std::move(history);
    f.accepted_features = learner.accepted_features();
    f.command = options.fixed_alphabet != nullptr ? "encode" : "learn";
    f.config_yaml = to_yaml(config);
    f.input_name = data.name;
    f.input_path = options.input_path;
    f.input_hash = io::dataset_hash(data);
    f.input_points = data.total_points();
    f.seed = config.seed;
    double total = 0.0;
    for (const auto& [stage, s] : f.timings_s) total += s;
    add_timing(result, "total", total);
}

DatasetFeatures concatenate(std::vector<ScanFeatures> scans) {
    DatasetFeatures out;
    out.scan_begin.push_back(0);
    for (ScanFeatures& s : scans) {
        out.features.insert(out.features.end(), std::make_move_iterator(s.features.begin()),
                            std::make_move_iterator(s.features.end()));
        out.scans.push_back(s.counts);
        out.scan_begin.push_back(out.features.size());
    }
    return out;
}

}  // namespace detail
}  // namespace recur3d::pipeline
