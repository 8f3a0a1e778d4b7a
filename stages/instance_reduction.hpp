// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <functional>

#include "stages/alphabet_learning.hpp"
#include "stages/learning_records.hpp"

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
