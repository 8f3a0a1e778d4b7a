// `learn` interrupted at a known round (the hidden --interrupt-after-round raises SIGINT right
// after it, so no timer races the run) and continued with --resume ends with the same model as
// an uninterrupted run, bit for bit; foreign checkpoints are refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "io/hdf5_dataset.hpp"
#include "io/model_file.hpp"
#include "sim/simulator.hpp"
#include "tests/support/cli.hpp"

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

int run(const std::string& args, const fs::path& log = {}) { return test::run_recur3d(args, log); }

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

TEST(Resume, InterruptedRunResumesToTheUninterruptedModel) {
    Dir dir;
    const std::string data = (dir.path / "tiny.h5").string();
    io::write_dataset_h5(data, simulate_preset("tiny", 5, SimulatorConfig{}), "");
    const std::string common =
        "--set learning.max_candidates=100 --set features.delta_m=0.08 --threads 2";
    const std::string straight = (dir.path / "straight.h5").string();
    ASSERT_EQ(run("learn --input " + data + " --out " + straight + " " + common), 0);
    const io::ModelFile reference = io::read_model_file(straight);
    constexpr std::size_t kStopRound = 7;
    ASSERT_GT(reference.history.size(), kStopRound + 1) << "the run ends before round 7";

    // Interrupted after round 7 (checkpoints every 3 rounds, so the one on the signal counts).
    const std::string stopped = (dir.path / "stopped.h5").string();
    const std::string ckpt = stopped + ".ckpt";
    const fs::path log = dir.path / "stopped.log";
    EXPECT_EQ(run("learn --input " + data + " --out " + stopped + " --checkpoint-every 3 " +
                      "--interrupt-after-round " + std::to_string(kStopRound) + " " + common,
                  log),
              128 + 2)  // 128 + SIGINT, as main returns for a signal
        << test::file_bytes(log);
    ASSERT_TRUE(fs::exists(ckpt)) << "no checkpoint was written on the signal";
    EXPECT_FALSE(fs::exists(stopped)) << "an interrupted run must not leave a model file";
    const std::string text = test::file_bytes(log);
    EXPECT_NE(text.find("interrupted by signal 2 at round 7"), std::string::npos) << text;
    EXPECT_EQ(text.find("learn done"), std::string::npos) << "an interrupted run is not done";
    const io::Checkpoint c = io::read_checkpoint(ckpt);
    EXPECT_EQ(c.progress.round, kStopRound);
    ASSERT_EQ(c.history.size(), kStopRound + 1);  // rounds 0..7
    for (std::size_t r = 0; r <= kStopRound; ++r)
        EXPECT_EQ(std::memcmp(&c.history[r].bic, &reference.history[r].bic, sizeof(double)), 0);

    // Resumed with the default checkpoint interval: run.* settings may differ on resume.
    ASSERT_EQ(run("learn --input " + data + " --out " + stopped + " --resume " + common), 0);
    EXPECT_FALSE(fs::exists(ckpt)) << "the checkpoint should be removed once the model is written";
    expect_same_model(reference, io::read_model_file(stopped));
}

// The checkpoint interval is run.checkpoint_every; --checkpoint-every overrides it.
TEST(Resume, CheckpointEveryFlagOverridesTheConfig) {
    Dir dir;
    const std::string data = (dir.path / "tiny.h5").string();
    io::write_dataset_h5(data, simulate_preset("tiny", 5, SimulatorConfig{}), "");
    const std::string common = " --set learning.max_candidates=10 --set run.checkpoint_every=9";
    const std::string from_config = (dir.path / "config.h5").string();
    const std::string from_flag = (dir.path / "flag.h5").string();
    ASSERT_EQ(run("learn --input " + data + " --out " + from_config + common), 0);
    ASSERT_EQ(
        run("learn --input " + data + " --out " + from_flag + common + " --checkpoint-every 4"), 0);
    EXPECT_NE(io::read_model_file(from_config).config_yaml.find("  checkpoint_every: 9\n"),
              std::string::npos);
    EXPECT_NE(io::read_model_file(from_flag).config_yaml.find("  checkpoint_every: 4\n"),
              std::string::npos);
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
