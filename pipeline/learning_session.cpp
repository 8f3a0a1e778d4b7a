// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/learning_session.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>

#include "pipeline/mpi.hpp"
#include "pipeline/random.hpp"

namespace recur3d::pipeline {

std::atomic<int> g_interrupt_signal{0};

namespace {
extern "C" void on_signal(int sig) { g_interrupt_signal.store(sig); }
}  // namespace

void install_interrupt_handlers() {
    // In an MPI job rank 0 acts on the signal (checkpoint, then it ends the job); the other
    // ranks carry on until then, so that rank 0 is not killed while it writes.
    if (mpi::world().rank() != 0) {
        std::signal(SIGINT, SIG_IGN);
        std::signal(SIGTERM, SIG_IGN);
        return;
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}

void check_checkpoint_matches(const io::Checkpoint& c,
                              const std::string& checkpoint_path,
                              const PipelineConfig& config,
                              const Dataset& data) {
    // Compared on the settings that decide the numbers: a resumed run may change run.* (the
    // checkpoint interval, say) or render.*, never anything that would change the model.
    bool same = false;
    try {
        same = same_result_settings(parse_config(c.config_yaml, checkpoint_path), config);
    } catch (const std::runtime_error&) {
        same = false;  // a key that no longer exists: not the same settings
    }
    if (!same)
        throw std::runtime_error(checkpoint_path +
                                 ": checkpoint was written with another config; refusing to "
                                 "resume (remove it to start afresh)");
    if (c.input_hash != io::dataset_hash(data))
        throw std::runtime_error(checkpoint_path + ": checkpoint belongs to other input data (" +
                                 c.input_path + "); refusing to resume");
}

namespace {

// The seeded draw over the features eligible as candidates (all of them unless
// learning.min_candidate_support is set, in which case the draw is the same shuffle over the
// eligible ones, mapped back to feature indices).
std::vector<std::uint32_t> candidate_sequence(const PipelineConfig& config,
                                              const std::vector<Feature>& features) {
    std::vector<std::uint32_t> eligible;
    for (std::size_t f = 0; f < features.size(); ++f)
        if (features[f].support >= config.learning.min_candidate_support)
            eligible.push_back(static_cast<std::uint32_t>(f));
    if (eligible.size() < features.size())
        spdlog::info("{} of {} features have support >= {} and can be candidates", eligible.size(),
                     features.size(), config.learning.min_candidate_support);
    std::vector<std::uint32_t> sequence =
        draw_candidate_sequence(config.seed, static_cast<std::uint32_t>(eligible.size()),
                                static_cast<std::uint32_t>(std::min<std::size_t>(
                                    config.learning.max_candidates, 0xFFFFFFFFU)));
    for (std::uint32_t& c : sequence) c = eligible[c];
    return sequence;
}

// A checkpoint comes from disk: its counters and feature indices are checked against this run's
// candidate sequence and features before the learner replays them or the loop indexes with them.
void check_resume_state(const io::Checkpoint& c,
                        const std::string& path,
                        std::size_t sequence_size,
                        std::size_t feature_count) {
    std::vector<bool> seen(feature_count, false);
    for (const std::uint32_t f : c.accepted_features) {
        if (f >= feature_count)
            throw std::runtime_error(path + ": checkpoint accepts feature " + std::to_string(f) +
                                     ", but the data has " + std::to_string(feature_count) +
                                     " features; refusing to resume");
        if (seen[f])
            throw std::runtime_error(path + ": checkpoint accepts feature " + std::to_string(f) +
                                     " twice; refusing to resume");
        seen[f] = true;
    }
    if (c.progress.candidates_done > sequence_size)
        throw std::runtime_error(path + ": checkpoint claims " +
                                 std::to_string(c.progress.candidates_done) +
                                 " candidates done, but this run draws " +
                                 std::to_string(sequence_size) + "; refusing to resume");
}

}  // namespace

LearningSession::LearningSession(AlphabetLearner& learner,
                                 const PipelineConfig& config,
                                 const Dataset& data,
                                 const std::string& input_path,
                                 bool show_progress,
                                 RoundCallback on_round,
                                 const CheckpointOptions& checkpoints)
    : learner_(learner),
      config_yaml_(to_yaml(config)),
      input_path_(input_path),
      input_hash_(io::dataset_hash(data)),
      seed_(config.seed),
      sequence_(candidate_sequence(config, learner.features())),
      progress_(std::make_unique<Progress>("learn", sequence_.size(), show_progress)),
      mdl_(config.likelihood.criterion == Criterion::kMdl),
      on_round_(std::move(on_round)),
      checkpoints_(checkpoints) {
    if (checkpoints.resume != nullptr) {
        check_resume_state(*checkpoints.resume, checkpoints.path, sequence_.size(),
                           learner.features().size());
        // Replaying the accepted words rebuilds the learner's state exactly (the learner is
        // deterministic); the draws continue where the checkpoint stopped.
        for (std::uint32_t f : checkpoints.resume->accepted_features) learner_.accept(f);
        history_ = checkpoints.resume->history;
        loop_ = std::make_unique<LearningLoop>(sequence_, config.learning,
                                               checkpoints.resume->progress);
        spdlog::info(
            "resumed at round {} ({} candidates done, |A| {})", checkpoints.resume->progress.round,
            checkpoints.resume->progress.candidates_done, learner_.alphabet().words.size());
    } else {
        loop_ = std::make_unique<LearningLoop>(sequence_, config.learning);
        keep(loop_->record(learner_, -1));
    }
}

void LearningSession::complete(std::span<const BicTerms> terms) {
    keep(loop_->complete_round(learner_, terms));
    if (loop_->finished()) progress_->finish();
    const std::size_t round = history_.back().round;
    if (!checkpoints_.path.empty() && checkpoints_.every_rounds > 0 &&
        round % checkpoints_.every_rounds == 0 && !loop_->finished())
        write_checkpoint();
    if (const int sig = g_interrupt_signal.load(); sig != 0) {
        if (checkpoints_.path.empty())
            throw Interrupted("interrupted by signal " + std::to_string(sig) + " at round " +
                              std::to_string(round) + " (no checkpoint file set)");
        write_checkpoint();
        throw Interrupted("interrupted by signal " + std::to_string(sig) + " at round " +
                          std::to_string(round) + "; checkpoint written to " + checkpoints_.path +
                          ", " + checkpoints_.resume_hint);
    }
}

std::vector<RoundRecord> LearningSession::take_history() {
    progress_->finish();
    return std::move(history_);
}

void LearningSession::keep(const RoundRecord& r) {
    history_.push_back(r);
    char detail[160];
    std::snprintf(detail, sizeof detail, "|A| %zu  %s %.6g  lnL %.6g  |M| %zu", r.alphabet_size,
                  mdl_ ? "MDL" : "BIC", r.bic, r.log_likelihood, r.instances);
    progress_->update(r.candidates_done, detail);
    if (r.accepted_feature >= 0)
        spdlog::debug("round {}: accepted feature {} ({}), |A| {}, its word {} points", r.round,
                      r.accepted_feature, detail, r.alphabet_size,
                      learner_.alphabet().words.back().points.size());
    if (on_round_) on_round_(r, learner_);
}

void LearningSession::write_checkpoint() const {
    io::Checkpoint c;
    c.config_yaml = config_yaml_;
    c.input_path = input_path_;
    c.input_hash = input_hash_;
    c.seed = seed_;
    c.accepted_features = learner_.accepted_features();
    c.history = history_;
    c.progress = loop_->progress();
    io::write_checkpoint(checkpoints_.path, c);
    spdlog::debug("checkpoint at round {} written to {}", c.progress.round, checkpoints_.path);
}

}  // namespace recur3d::pipeline
