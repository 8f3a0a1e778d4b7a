// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `learn` killed with SIGKILL and continued with --resume ends with the same model as an
// uninterrupted run; foreign checkpoints are refused.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "io/hdf5_dataset.hpp"
#include "io/model_file.hpp"
#include "sim/simulator.hpp"
#include "tests/support/cli.hpp"

extern char** environ;

namespace recur3d {
namespace {

namespace fs = std::filesystem;

struct Dir {
    fs::path path;
    Dir() : path(fs::temp_directory_path() / ("recur3d_resume_" + std::to_string(::getpid()))) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~Dir() { fs::remove_all(path); }
};

int run(const std::string& args) { return test::run_recur3d(args); }

pid_t spawn(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    EXPECT_EQ(posix_spawn(&pid, RECUR3D_BINARY, &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    return pid;
}

void expect_same_model(const io::ModelFile& a, const io::ModelFile& b) {
    ASSERT_EQ(a.alphabet.words.size(), b.alphabet.words.size());
    for (std::size_t w = 0; w < a.alphabet.words.size(); ++w)
        EXPECT_EQ(a.alphabet.words[w].points, b.alphabet.words[w].points);
    ASSERT_EQ(a.model.instances.size(), b.model.instances.size());
    for (std::size_t i = 0; i < a.model.instances.size(); ++i) {
        EXPECT_EQ(a.model.instances[i].word, b.model.instances[i].word);
        EXPECT_TRUE(a.model.instances[i].T_world_word.matrix() ==
                    b.model.instances[i].T_world_word.matrix());
    }
    ASSERT_EQ(a.history.size(), b.history.size());
    for (std::size_t r = 0; r < a.history.size(); ++r) {
        EXPECT_EQ(std::memcmp(&a.history[r].bic, &b.history[r].bic, sizeof(double)), 0) << r;
        EXPECT_EQ(a.history[r].accepted_feature, b.history[r].accepted_feature) << r;
    }
    EXPECT_EQ(a.accepted_features, b.accepted_features);
    EXPECT_EQ(std::memcmp(&a.bic, &b.bic, sizeof(double)), 0);
    EXPECT_EQ(a.metrics.at_2sigma.inliers, b.metrics.at_2sigma.inliers);
    EXPECT_EQ(a.config_yaml, b.config_yaml);
}

TEST(Resume, KilledRunResumesToTheUninterruptedModel) {
    Dir dir;
    const std::string data = (dir.path / "tiny.h5").string();
    io::write_dataset_h5(data, simulate_preset("tiny", 5, SimulatorConfig{}), "");
    const std::string common =
        "--set learning.max_candidates=400 --set features.delta_m=0.08 --threads 2";
    const std::string straight = (dir.path / "straight.h5").string();
    ASSERT_EQ(run("learn --input " + data + " --out " + straight + " " + common), 0);

    const std::string killed = (dir.path / "killed.h5").string();
    const std::string ckpt = killed + ".ckpt";
    const pid_t pid = spawn({RECUR3D_BINARY, "learn", "--input", data, "--out", killed,
                             "--checkpoint-every", "3", "--set", "learning.max_candidates=400",
                             "--set", "features.delta_m=0.08", "--threads", "2", "--quiet"});
    // Kill hard as soon as a checkpoint exists (somewhere in the run, wherever that is).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!fs::exists(ckpt) && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
        GTEST_SKIP() << "the run finished before it could be killed; nothing to resume";
    ASSERT_TRUE(fs::exists(ckpt)) << "no checkpoint was written before the kill";
    EXPECT_FALSE(fs::exists(killed)) << "a killed run must not leave a model file";
    const io::Checkpoint c = io::read_checkpoint(ckpt);
    EXPECT_GT(c.progress.round, 0u);

    ASSERT_EQ(run("learn --input " + data + " --out " + killed + " --resume " + common), 0);
    EXPECT_FALSE(fs::exists(ckpt)) << "the checkpoint should be removed once the model is written";
    expect_same_model(io::read_model_file(straight), io::read_model_file(killed));
}

TEST(Resume, ForeignOrStaleCheckpointsAreRefusedAndKept) {
    Dir dir;
    const std::string data = (dir.path / "tiny.h5").string();
    io::write_dataset_h5(data, simulate_preset("tiny", 5, SimulatorConfig{}), "");
    const std::string out = (dir.path / "m.h5").string();
    const std::string ckpt = out + ".ckpt";
    // A data set file where the checkpoint should be: refused, not overwritten.
    fs::copy_file(data, ckpt);
    EXPECT_EQ(run("learn --input " + data + " --out " + out + " --resume"), 1);
    EXPECT_TRUE(fs::exists(ckpt));
    // Without --resume an existing checkpoint is a usage error (it would be lost otherwise).
    EXPECT_EQ(run("learn --input " + data + " --out " + out), 2);
    EXPECT_TRUE(fs::exists(ckpt));
    EXPECT_FALSE(fs::exists(out));
    // A checkpoint of another config is refused.
    fs::remove(ckpt);
    io::Checkpoint c;
    c.config_yaml = "seed: 99\n";
    c.history.resize(1);
    io::write_checkpoint(ckpt, c);
    EXPECT_EQ(run("learn --input " + data + " --out " + out + " --resume"), 1);
    EXPECT_TRUE(fs::exists(ckpt));
}

}  // namespace
}  // namespace recur3d
