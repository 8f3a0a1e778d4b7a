// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>

namespace recur3d {

/// Plain records of a learning run (the history, the resume counters, the reduction report),
/// apart from the learner so that io/ can store them without including it.

/// One row of the learning history (the BIC-evolution plot).
struct RoundRecord {
    std::size_t round = 0;                ///< 0 = the state before the first candidate
    std::size_t candidates_done = 0;      ///< candidates evaluated so far
    std::size_t alphabet_size = 0;        ///< |A| after the round
    double bic = 0.0;                     ///< criterion after the round
    double log_likelihood = 0.0;          ///< ln L after the round
    std::size_t k = 0;                    ///< parameters after the round
    std::size_t instances = 0;            ///< |M| after the round
    std::size_t reconstruction_size = 0;  ///< |R̂| after the round
    std::int64_t accepted_feature = -1;   ///< feature whose word was accepted, −1 = none
    std::size_t failures_in_a_row = 0;    ///< non-improving candidates in a row after the round
};

/// Where a learning run stands (to resume after a checkpoint: replay accepted_features into a
/// fresh learner, then pass the last record's counters here).
struct LearningProgress {
    std::size_t round = 0;              ///< rounds done; 0 = fresh (round 0 gets recorded)
    std::size_t candidates_done = 0;    ///< candidates of the sequence already consumed
    std::size_t failures_in_a_row = 0;  ///< for patience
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

}  // namespace recur3d
