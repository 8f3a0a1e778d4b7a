// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/instance_reduction.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

namespace recur3d {

ReductionReport reduce_instances(AlphabetLearner& learner,
                                 const ReductionConfig& config,
                                 const std::function<void(std::size_t, std::size_t)>& on_progress) {
    ReductionReport report;
    const BicTerms before = learner.current();
    report.instances_before = before.instances;
    report.reconstruction_before = before.reconstruction_size;
    const AlphabetLearner::Coverage coverage_before = learner.coverage();
    report.covered_before = coverage_before.covered;
    report.explained_before = coverage_before.explained;
    report.log_likelihood_before = before.log_likelihood;
    report.bic_before = before.bic;

    const std::size_t n_words = learner.alphabet().words.size();
    const std::size_t n_features = learner.features().size();
    std::vector<std::vector<std::uint32_t>> occurrences(n_words);
    for (std::size_t f = 0; f < n_features; ++f) {
        const std::uint32_t w = learner.instance_word(static_cast<std::uint32_t>(f));
        if (w != kNoWord) occurrences[w].push_back(static_cast<std::uint32_t>(f));
    }
    std::vector<std::size_t> order(n_words);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return occurrences[a].size() > occurrences[b].size();
    });

    // The paper's rule keeps ln L from decreasing; the bytes criterion keeps the bits from
    // increasing (an instance goes when the points only it explains cost less to code directly).
    const bool bytes = learner.criterion() == Criterion::kBytes;
    double current = bytes ? before.bic : before.log_likelihood;
    for (std::size_t w : order) {
        for (std::uint32_t f : occurrences[w]) {
            ++report.evaluated;
            if (on_progress && report.evaluated % 1024 == 0)
                on_progress(report.evaluated, before.instances);
            const auto effect = learner.evaluate_removal(f);
            if (bytes) {
                if (effect.terms.bic <= current) {
                    current = learner.remove_instance(f).bic;
                    ++report.removed;
                }
                continue;
            }
            const double after =
                config.hold_m_fixed ? effect.log_likelihood_fixed_m : effect.log_likelihood;
            if (after >= current) {  // "does not decrease" (sec. III-D)
                current = learner.remove_instance(f).log_likelihood;
                ++report.removed;
            }
        }
    }
    if (on_progress) on_progress(report.evaluated, before.instances);
    const BicTerms after = learner.current();
    report.instances_after = after.instances;
    report.reconstruction_after = after.reconstruction_size;
    const AlphabetLearner::Coverage coverage_after = learner.coverage();
    report.covered_after = coverage_after.covered;
    report.explained_after = coverage_after.explained;
    report.log_likelihood_after = after.log_likelihood;
    report.bic_after = after.bic;
    return report;
}

}  // namespace recur3d
