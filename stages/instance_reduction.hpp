// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <functional>

#include "stages/alphabet_learning.hpp"

namespace recur3d {

/// Instance reduction after learning (sec. III-D).
struct ReductionConfig {
    bool enabled = true;  ///< run the reduction after learning
    /// Decide each removal with M = |R̂| held at its value before the removal, so that only
    /// redundant instances go (DESIGN.md: with 1/M, the paper's rule also removes coverage).
    bool hold_m_fixed = false;

    template <class V>
    void visit(V& v) {
        v("enabled", enabled);
        v("hold_m_fixed", hold_m_fixed);
    }
    void validate() const {}
};

/// What the reduction did, for the log and the report.
struct ReductionReport {
    std::size_t evaluated = 0;              ///< instances examined
    std::size_t removed = 0;                ///< instances removed
    std::size_t instances_before = 0;       ///< |M| before
    std::size_t instances_after = 0;        ///< |M| after
    std::size_t reconstruction_before = 0;  ///< |R̂| before
    std::size_t reconstruction_after = 0;   ///< |R̂| after
    std::size_t covered_before = 0;  ///< data points with an R̂ point within window·σ_i, before
    std::size_t covered_after = 0;   ///< the same after
    std::size_t explained_before = 0;    ///< data points above the likelihood floor, before
    std::size_t explained_after = 0;     ///< the same after
    double log_likelihood_before = 0.0;  ///< ln L before
    double log_likelihood_after = 0.0;   ///< ln L after (never lower when !hold_m_fixed)
    double bic_before = 0.0;             ///< criterion before
    double bic_after = 0.0;              ///< criterion after
};

/// Visits the words by occurrence count (most first, ties to the lower word index) and each
/// word's instances in feature order; removes an instance when ln L does not decrease (with M
/// held fixed if configured). Never touches the alphabet. Sequential: each decision sees the
/// previous removals. After this the learner accepts no more candidates.
/// `on_progress(evaluated, total)`, if given, is called every 1024 decisions and at the end.
ReductionReport reduce_instances(
    AlphabetLearner& learner,
    const ReductionConfig& config,
    const std::function<void(std::size_t, std::size_t)>& on_progress = {});

}  // namespace recur3d
