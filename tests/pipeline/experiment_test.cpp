// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The one run path: resume policies, reuse of finished runs, and which files a run writes.
#include "pipeline/experiment.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "pipeline/cli.hpp"
#include "pipeline/learning_session.hpp"
#include "sim/simulator.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d::pipeline {
namespace {

namespace fs = std::filesystem;

const Dataset& tiny() {
    static const Dataset d = simulate_preset("tiny", 3, SimulatorConfig{});
    return d;
}

Experiment tiny_experiment(const fs::path& dir, const std::string& name) {
    Experiment e;
    e.name = name;
    e.input.source = "preset:tiny";
    e.config.learning.max_candidates = 30;
    e.config.run.checkpoint_every = 4;
    e.files = experiment_files(dir, name);
    e.files.ply = e.files.recon_png = e.files.original_png = e.files.words_png = fs::path();
    e.show_progress = false;
    return e;
}

void expect_same_model(const io::ModelFile& a, const io::ModelFile& b) {
    ASSERT_EQ(a.history.size(), b.history.size());
    for (std::size_t r = 0; r < a.history.size(); ++r)
        EXPECT_EQ(std::memcmp(&a.history[r].bic, &b.history[r].bic, sizeof(double)), 0) << r;
    EXPECT_EQ(a.accepted_features, b.accepted_features);
    ASSERT_EQ(a.model.instances.size(), b.model.instances.size());
    for (std::size_t i = 0; i < a.model.instances.size(); ++i)
        EXPECT_TRUE(a.model.instances[i].T_world_word.matrix() ==
                    b.model.instances[i].T_world_word.matrix());
    EXPECT_EQ(std::memcmp(&a.bic, &b.bic, sizeof(double)), 0);
    EXPECT_EQ(a.config_yaml, b.config_yaml);
}

// reproduce, sweep and demo (ResumePolicy::kAuto): an interrupted run continues by itself when
// started again, and ends with the uninterrupted model.
TEST(Experiment, AutoResumeAfterAnInterruptionGivesTheUninterruptedModel) {
    const fs::path dir = test::fresh_temp_dir("recur3d_experiment_");
    const ExperimentResult straight =
        run_experiment(tiny_experiment(dir, "straight"), tiny(), "tiny");
    ASSERT_GT(straight.file.history.size(), 6u);

    Experiment e = tiny_experiment(dir, "stopped");
    e.interrupt_after_round = 5;
    EXPECT_THROW(run_experiment(e, tiny(), "tiny"), Interrupted);
    g_interrupt_signal.store(0);  // main would exit here; this process goes on
    EXPECT_TRUE(fs::exists(e.files.model.string() + ".ckpt"));
    EXPECT_FALSE(fs::exists(e.files.model));
    EXPECT_EQ(io::read_checkpoint(e.files.model.string() + ".ckpt").progress.round, 5u);

    e.interrupt_after_round = 0;
    const ExperimentResult resumed = run_experiment(e, tiny(), "tiny");
    EXPECT_FALSE(resumed.reused);
    EXPECT_FALSE(fs::exists(e.files.model.string() + ".ckpt"));
    expect_same_model(straight.file, io::read_model_file(e.files.model.string()));
    fs::remove_all(dir);
}

// learn (kRefuse / kRequire): a checkpoint needs --resume, and --resume needs a checkpoint.
TEST(Experiment, LearnPoliciesRefuseALostOrMissingCheckpoint) {
    const fs::path dir = test::fresh_temp_dir("recur3d_experiment_");
    Experiment e = tiny_experiment(dir, "m");
    e.resume = ResumePolicy::kRequire;
    EXPECT_THROW(run_experiment(e, tiny(), "tiny"), std::runtime_error);
    e.resume = ResumePolicy::kAuto;
    e.interrupt_after_round = 2;
    EXPECT_THROW(run_experiment(e, tiny(), "tiny"), Interrupted);
    g_interrupt_signal.store(0);
    e.interrupt_after_round = 0;
    e.resume = ResumePolicy::kRefuse;
    EXPECT_THROW(run_experiment(e, tiny(), "tiny"), UsageError);
    EXPECT_TRUE(fs::exists(e.files.model.string() + ".ckpt")) << "a refused checkpoint is kept";
    e.resume = ResumePolicy::kRequire;
    EXPECT_NO_THROW(run_experiment(e, tiny(), "tiny"));
    EXPECT_TRUE(fs::exists(e.files.model));
    fs::remove_all(dir);
}

// A finished run is reused when only run.* or render.* differ, refused when a setting that
// changes the numbers differs, and overwritten without reuse_finished.
TEST(Experiment, FinishedRunsAreReusedOnlyForTheSameResultSettings) {
    const fs::path dir = test::fresh_temp_dir("recur3d_experiment_");
    Experiment e = tiny_experiment(dir, "m");
    e.reuse_finished = true;
    ASSERT_FALSE(run_experiment(e, tiny(), "tiny").reused);
    const std::string bytes = test::file_bytes(e.files.model);
    e.config.run.checkpoint_every = 1;
    e.config.run.scans_in_flight = 1;
    e.config.render.depth_fade = 0.1;
    const ExperimentResult again = run_experiment(e, tiny(), "tiny");
    EXPECT_TRUE(again.reused);
    EXPECT_EQ(test::file_bytes(e.files.model), bytes);
    e.config.seed = 2;
    EXPECT_THROW(run_experiment(e, tiny(), "tiny"), std::runtime_error);
    e.reuse_finished = false;
    EXPECT_FALSE(run_experiment(e, tiny(), "tiny").reused);
    EXPECT_NE(io::read_model_file(e.files.model.string()).config_yaml.find("seed: 2\n"),
              std::string::npos);
    fs::remove_all(dir);
}

// Only the files the experiment names are written; the PLY holds R̂ (plus, if asked, the
// uncovered data points after it).
TEST(Experiment, WritesExactlyTheNamedFiles) {
    const fs::path dir = test::fresh_temp_dir("recur3d_experiment_");
    Experiment e = tiny_experiment(dir, "m");
    e.files.ply = dir / "r.ply";
    e.files.words_png = dir / "w.png";
    e.ply_uncovered = false;
    const ExperimentResult r = run_experiment(e, tiny(), "tiny");
    EXPECT_TRUE(fs::exists(e.files.model));
    EXPECT_TRUE(fs::exists(dir / "r.ply"));
    EXPECT_TRUE(fs::exists(dir / "w.png"));
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& f : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 3u);
    const std::string ply = test::file_bytes(dir / "r.ply");
    EXPECT_NE(ply.find("element vertex " + std::to_string(r.reconstruction.points.size()) + "\n"),
              std::string::npos);
    e.ply_uncovered = true;
    run_experiment(e, tiny(), "tiny");
    EXPECT_GT(test::file_bytes(dir / "r.ply").size(), ply.size());
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::pipeline
