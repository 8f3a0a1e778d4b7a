// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/progress.hpp"
#include "stages/alphabet_learning.hpp"
#include "stages/learning_loop.hpp"

namespace recur3d::pipeline {

/// Set by the SIGINT/SIGTERM handler (install_interrupt_handlers); learning checks it after
/// every round, writes a checkpoint and stops with Interrupted.
extern std::atomic<int> g_interrupt_signal;

/// Installs handlers for SIGINT and SIGTERM that only set g_interrupt_signal.
void install_interrupt_handlers();

/// Thrown when learning stopped on a signal after writing its checkpoint.
struct Interrupted : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Checkpointing of a learning run.
struct CheckpointOptions {
    std::string path;                        ///< checkpoint file; "" = no checkpoints
    std::size_t every_rounds = 0;            ///< write every this many rounds; 0 = only on a signal
    const io::Checkpoint* resume = nullptr;  ///< continue from this state
    std::string resume_hint = "continue with --resume";  ///< how to continue, for the message
};

/// The learning rounds of one run, shared by the serial driver and the flow graph: draws the
/// candidate sequence from the seed, replays a checkpoint, records every round, reports
/// progress, writes checkpoints and stops on a signal.
class LearningSession {
public:
    LearningSession(AlphabetLearner& learner,
                    const PipelineConfig& config,
                    const Dataset& data,
                    const std::string& input_path,
                    bool show_progress,
                    RoundCallback on_round,
                    const CheckpointOptions& checkpoints);

    bool finished() const { return loop_->finished(); }
    /// The candidates of the next round.
    std::span<const std::uint32_t> next_batch() const { return loop_->next_batch(); }
    /// Accepts or rejects (LearningLoop::complete_round), records, checkpoints.
    void complete(std::span<const BicTerms> terms);
    /// The records (round 0 first), once learning has finished. "learn done" is logged when
    /// the last round completes (or here if there was none): never for an interrupted run.
    std::vector<RoundRecord> take_history();

private:
    void keep(const RoundRecord& r);
    void write_checkpoint() const;

    AlphabetLearner& learner_;
    std::string config_yaml_;
    std::string input_path_;
    std::uint64_t input_hash_;
    std::uint64_t seed_;
    std::vector<std::uint32_t> sequence_;
    std::unique_ptr<LearningLoop> loop_;
    std::unique_ptr<Progress> progress_;
    bool mdl_;
    RoundCallback on_round_;
    CheckpointOptions checkpoints_;
    std::vector<RoundRecord> history_;
};

/// Checks that a checkpoint belongs to this run (same config and input); throws otherwise.
void check_checkpoint_matches(const io::Checkpoint& c,
                              const std::string& checkpoint_path,
                              const PipelineConfig& config,
                              const Dataset& data);

}  // namespace recur3d::pipeline
