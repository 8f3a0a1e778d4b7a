// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// compress across MPI ranks (issue 15) through the binary: `mpirun -np 2` and `-np 3` write the
// .r3d file one process writes, byte for byte, streamed and with learned words (then also the
// same model file); a rank that dies mid-run fails the job in bounded time and leaves no file.
// Skipped, saying why, in a build without MPI (-DRECUR3D_MPI=OFF) or without mpirun.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "io/model_file.hpp"
#include "tests/support/cli.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

#ifdef RECUR3D_MPIEXEC
constexpr const char* kMpiexec = RECUR3D_MPIEXEC;
#else
constexpr const char* kMpiexec = "";
#endif

// The exit status of `mpirun -np N recur3d ARGS` with `env` before it (log into `log`).
int run_mpi(int ranks, const std::string& args, const fs::path& log, const std::string& env = "") {
    // Root in CI containers needs Open MPI's consent; a waiting rank sleeps (pipeline/mpi.cpp),
    // so oversubscribing the two cores costs little.
    const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + env +
                            " " + kMpiexec + " --oversubscribe -np " + std::to_string(ranks) + " " +
                            RECUR3D_BINARY + " " + args + " >" + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class MpiCompress : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (std::string(kMpiexec).empty() || !fs::exists(kMpiexec)) return;
        dir_ = fs::temp_directory_path() / ("mpi_compress_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        ASSERT_EQ(
            test::run_recur3d("simulate --preset tiny_multi --out " + (dir_ / "scene.h5").string()),
            0);
    }
    static void TearDownTestSuite() {
        if (!dir_.empty()) fs::remove_all(dir_);
    }
    void SetUp() override {
        if (std::string(kMpiexec).empty())
            GTEST_SKIP() << "built without MPI (-DRECUR3D_MPI=OFF): no mpirun tests";
        if (!fs::exists(kMpiexec))
            GTEST_SKIP() << kMpiexec << " is absent: install openmpi-bin (scripts/setup.sh)";
    }
    static std::string scene() { return (dir_ / "scene.h5").string(); }
    static fs::path dir_;
};
fs::path MpiCompress::dir_;

// The streamed compress (no words): every scan coded on its owner, the file assembled on rank 0;
// without the cross-scan test (the default: scans coded at once on every rank) and with it (a
// chain: scan s tested against the decoded scans before it).
TEST_F(MpiCompress, StreamedFileIsByteIdenticalAtTwoAndThreeRanks) {
    for (const std::string cross : {"false", "true"}) {
        SCOPED_TRACE("codec.cross_scan=" + cross);
        const std::string set = " --set codec.cross_scan=" + cross;
        const fs::path one = dir_ / ("one_" + cross + ".r3d");
        ASSERT_EQ(
            test::run_recur3d("compress -q --input " + scene() + " --out " + one.string() + set),
            0);
        const std::string reference = test::file_bytes(one);
        ASSERT_GT(reference.size(), 100u);
        for (const int ranks : {2, 3}) {
            const std::string stem = "np" + std::to_string(ranks) + "_" + cross;
            const fs::path out = dir_ / (stem + ".r3d");
            const fs::path log = dir_ / (stem + ".log");
            ASSERT_EQ(
                run_mpi(ranks, "compress --input " + scene() + " --out " + out.string() + set, log),
                0)
                << test::file_bytes(log);
            EXPECT_EQ(test::file_bytes(out), reference) << ranks << " ranks";
            const std::string text = test::file_bytes(log);
            EXPECT_NE(text.find("streamed over " + std::to_string(ranks) + " MPI ranks"),
                      std::string::npos)
                << text;
            // Each rank coded its share (scan s on rank s mod N) and reported it.
            for (int r = 0; r < ranks; ++r)
                EXPECT_NE(text.find("compress: rank " + std::to_string(r) + ": "),
                          std::string::npos)
                    << text;
        }
    }
}

// Learned words: the rounds' candidates shared over the ranks (4 a round over 3 ranks: 2, 1,
// 1), one all-gather a round; the same alphabet, model and file.
TEST_F(MpiCompress, LearnedWordsGiveTheSameModelAndFile) {
    const std::string learn =
        " --set codec.words=learn --set learning.max_candidates=8"
        " --set learning.candidates_per_round=4 --set codec.learn_sample_points=0";
    const fs::path one = dir_ / "learn_one.r3d";
    ASSERT_EQ(
        test::run_recur3d("compress -q --input " + scene() + " --out " + one.string() + learn), 0);
    const io::ModelFile ref = io::read_model_file((dir_ / "learn_one.model.h5").string());
    ASSERT_GT(ref.history.size(), 1u);
    for (const int ranks : {2, 3}) {
        const std::string stem = "learn_np" + std::to_string(ranks);
        const fs::path out = dir_ / (stem + ".r3d");
        const fs::path log = dir_ / (stem + ".log");
        ASSERT_EQ(run_mpi(ranks,
                          "compress -q --input " + scene() + " --out " + out.string() + learn, log),
                  0)
            << test::file_bytes(log);
        EXPECT_EQ(test::file_bytes(out), test::file_bytes(one)) << ranks << " ranks";
        // The model file: every field but /timings (wall seconds differ between any two runs).
        const io::ModelFile m = io::read_model_file((dir_ / (stem + ".model.h5")).string());
        EXPECT_EQ(m.accepted_features, ref.accepted_features);
        ASSERT_EQ(m.alphabet.words.size(), ref.alphabet.words.size());
        for (std::size_t w = 0; w < m.alphabet.words.size(); ++w)
            EXPECT_EQ(m.alphabet.words[w].points, ref.alphabet.words[w].points);
        ASSERT_EQ(m.model.instances.size(), ref.model.instances.size());
        for (std::size_t i = 0; i < m.model.instances.size(); ++i) {
            EXPECT_EQ(m.model.instances[i].word, ref.model.instances[i].word);
            EXPECT_EQ(m.model.instances[i].feature, ref.model.instances[i].feature);
            EXPECT_TRUE(m.model.instances[i].T_world_word.matrix() ==
                        ref.model.instances[i].T_world_word.matrix());
        }
        ASSERT_EQ(m.history.size(), ref.history.size());
        for (std::size_t r = 0; r < m.history.size(); ++r) {
            EXPECT_EQ(m.history[r].bic, ref.history[r].bic) << "round " << r;
            EXPECT_EQ(m.history[r].accepted_feature, ref.history[r].accepted_feature);
        }
        EXPECT_EQ(m.bic, ref.bic);
        EXPECT_EQ(m.log_likelihood, ref.log_likelihood);
        EXPECT_EQ(m.epsilon_m, ref.epsilon_m);
        EXPECT_EQ(m.config_yaml, ref.config_yaml);
        EXPECT_EQ(m.input_hash, ref.input_hash);
        // Only rank 0 wrote: no second model file or checkpoint left behind.
        EXPECT_FALSE(fs::exists(dir_ / (stem + ".model.h5.ckpt")));
    }
}

// A rank killed after its first scans (a hidden test hook makes rank 1 SIGKILL itself): the job
// fails with a non-zero exit well within the time limit, says which rank died, and writes
// no file.
TEST_F(MpiCompress, KilledRankFailsTheJobWithoutOutput) {
    const fs::path out = dir_ / "killed.r3d";
    const fs::path log = dir_ / "killed.log";
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_mpi(2, "compress --input " + scene() + " --out " + out.string(), log,
                           "RECUR3D_TEST_FAIL_RANK=1 RECUR3D_TEST_FAIL_AFTER_SCANS=1 timeout 120");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string text = test::file_bytes(log);
    EXPECT_NE(rc, 0) << text;
    EXPECT_NE(rc, 124) << "the job hung until timeout(1) ended it:\n" << text;
    EXPECT_LT(s, 60.0) << text;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out.string() + ".tmp"));
    EXPECT_NE(text.find("rank 1"), std::string::npos) << text;
}

}  // namespace
}  // namespace recur3d
