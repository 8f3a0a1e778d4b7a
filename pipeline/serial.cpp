// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The serial driver: the same stage calls as the flow graph, one after another. It is the
// reference the graph is tested against (bit-identical output).
#include <spdlog/spdlog.h>

#include <chrono>

#include "pipeline/run.hpp"

namespace recur3d::pipeline {

RunResult run_serial(const Dataset& data, const PipelineConfig& config, const RunOptions& options) {
    using Clock = std::chrono::steady_clock;
    const auto seconds_since = [](Clock::time_point t) {
        return std::chrono::duration<double>(Clock::now() - t).count();
    };
    RunResult result;

    auto t0 = Clock::now();
    std::vector<ScanFeatures> per_scan;
    for (std::size_t s = 0; s < data.scans.size(); ++s)
        per_scan.push_back(
            extract_scan_features(data.scans[s], static_cast<std::uint32_t>(s), config.features));
    const DatasetFeatures features = detail::concatenate(std::move(per_scan));
    detail::add_timing(result, "features", seconds_since(t0));

    t0 = Clock::now();
    AlphabetLearner learner(data, features.features, learner_settings(config),
                            options.fixed_alphabet);
    std::vector<RoundRecord> history;
    if (options.fixed_alphabet == nullptr) {
        LearningSession session(learner, config, data, options.input_path, options.show_progress,
                                options.on_round, options.checkpoints);
        while (!session.finished())
            session.complete(options.evaluate_round
                                 ? options.evaluate_round(learner, session.next_batch())
                                 : learner.evaluate(session.next_batch()));
        history = session.take_history();
    }
    detail::add_timing(result, options.fixed_alphabet ? "model" : "learning", seconds_since(t0));

    detail::refine(learner, config, result);
    detail::reduce(learner, config, options, result);
    detail::finish(learner, data, config, options, std::move(history), result);
    result.features = features.total();
    result.feature_count = features.features.size();
    result.feature_scan_begin = features.scan_begin;
    return result;
}

}  // namespace recur3d::pipeline
