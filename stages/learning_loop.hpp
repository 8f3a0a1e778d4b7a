// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>

#include "stages/alphabet_learning.hpp"

namespace recur3d {

/// The round logic of alphabet learning, one step at a time, so that the flow graph can run
/// candidate sampling, evaluation and acceptance as separate nodes and learn_alphabet can run
/// the same steps in a loop. Holds the counters only; the learner holds the state.
class LearningLoop {
public:
    /// `sequence` (the candidate features, drawn by the caller) must outlive the loop.
    LearningLoop(std::span<const std::uint32_t> sequence,
                 const LearningConfig& config,
                 const LearningProgress& progress = {});

    /// True once max_candidates, the end of the sequence or the patience is reached.
    bool finished() const;
    /// The candidates of the next round (empty when finished).
    std::span<const std::uint32_t> next_batch() const;
    /// Picks the candidate of lowest criterion (ties to the earlier), accepts it into the learner
    /// if it lowers the current criterion, advances the counters and returns the round's record.
    /// `terms` are learner.evaluate(next_batch()).
    RoundRecord complete_round(AlphabetLearner& learner, std::span<const BicTerms> terms);
    /// The record of the current state without a round (round 0 of a fresh run).
    RoundRecord record(const AlphabetLearner& learner, std::int64_t accepted) const;
    /// Where the loop stands (for checkpoints).
    LearningProgress progress() const { return {round_, done_, failures_}; }

private:
    std::span<const std::uint32_t> sequence_;
    LearningConfig config_;
    std::size_t limit_;
    std::size_t round_;
    std::size_t done_;
    std::size_t failures_;
};

}  // namespace recur3d
