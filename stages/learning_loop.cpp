// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/learning_loop.hpp"

#include <algorithm>
#include <stdexcept>

namespace recur3d {

LearningLoop::LearningLoop(std::span<const std::uint32_t> sequence,
                           const LearningConfig& config,
                           const LearningProgress& progress)
    : sequence_(sequence),
      config_(config),
      limit_(std::min(config.max_candidates, sequence.size())),
      round_(progress.round),
      done_(progress.candidates_done),
      failures_(progress.failures_in_a_row) {}

bool LearningLoop::finished() const {
    return done_ >= limit_ || (config_.patience != 0 && failures_ >= config_.patience);
}

std::span<const std::uint32_t> LearningLoop::next_batch() const {
    if (finished()) return {};
    return sequence_.subspan(done_, std::min(config_.candidates_per_round, limit_ - done_));
}

RoundRecord LearningLoop::record(const AlphabetLearner& learner, std::int64_t accepted) const {
    const BicTerms t = learner.current();
    RoundRecord r;
    r.round = round_;
    r.candidates_done = done_;
    r.alphabet_size = learner.alphabet().words.size();
    r.bic = t.bic;
    r.log_likelihood = t.log_likelihood;
    r.k = t.k;
    r.instances = t.instances;
    r.reconstruction_size = t.reconstruction_size;
    r.accepted_feature = accepted;
    r.failures_in_a_row = failures_;
    return r;
}

RoundRecord LearningLoop::complete_round(AlphabetLearner& learner,
                                         std::span<const BicTerms> terms) {
    const auto batch = next_batch();
    if (batch.empty() || terms.size() != batch.size())
        throw std::logic_error("complete_round: terms do not match the round's candidates");
    std::size_t best = 0;
    for (std::size_t i = 1; i < terms.size(); ++i)
        if (terms[i].bic < terms[best].bic) best = i;  // ties keep the earlier candidate
    done_ += batch.size();
    ++round_;
    std::int64_t accepted = -1;
    if (terms[best].bic < learner.current().bic) {
        learner.accept(batch[best]);
        accepted = batch[best];
        failures_ = 0;
    } else {
        failures_ += batch.size();
    }
    return record(learner, accepted);
}

std::vector<RoundRecord> learn_alphabet(AlphabetLearner& learner,
                                        std::span<const std::uint32_t> candidate_sequence,
                                        const LearningConfig& config,
                                        const RoundCallback& on_round,
                                        const LearningProgress& progress) {
    std::vector<RoundRecord> history;
    const auto keep = [&](const RoundRecord& r) {
        history.push_back(r);
        if (on_round) on_round(r, learner);
    };
    LearningLoop loop(candidate_sequence, config, progress);
    if (progress.round == 0) keep(loop.record(learner, -1));
    while (!loop.finished())
        keep(loop.complete_round(learner, learner.evaluate(loop.next_batch())));
    return history;
}

}  // namespace recur3d
