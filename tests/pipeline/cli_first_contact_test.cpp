// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// What a new user meets first, run as a separate process: options and positional arguments in
// any order, messages that blame the right place, --out checked (and claimed against a second
// process) before any work.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "io/hdf5_dataset.hpp"
#include "io/las.hpp"
#include "io/model_file.hpp"
#include "io/pcd.hpp"
#include "io/ply.hpp"
#include "io/xyz.hpp"
#include "sim/simulator.hpp"
#include "tests/support/cli.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

struct Result {
    int exit_code = -1;
    std::string log;  ///< stdout and stderr
};

class CliFirstContactTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("recur3d_first_contact_" + std::string(info->name()) +
                                            "_" + std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string file(const std::string& name) const { return (dir_ / name).string(); }
    /// The path quoted for the shell.
    std::string q(const std::string& name) const {
        std::string quoted = file(name);
        quoted.insert(quoted.begin(), '\'');
        quoted.push_back('\'');
        return quoted;
    }

    Result run(const std::string& args) const {
        Result r;
        r.exit_code = test::run_recur3d(args, dir_ / "log.txt");
        r.log = test::file_bytes(dir_ / "log.txt");
        return r;
    }
    /// A small simulated data set (tiny preset) at `name`.
    void write_tiny(const std::string& name) const {
        io::write_dataset_h5(file(name), simulate_preset("tiny", 5, SimulatorConfig{}), "");
    }
    void write_text(const std::string& name, const std::string& text) const {
        std::ofstream(file(name)) << text;
    }

    fs::path dir_;
};

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST_F(CliFirstContactTest, OptionsAndPositionalsInAnyOrder) {
    write_tiny("in.h5");
    write_text("c.yaml", "input:\n  min_range_m: 0.1\n");
    // convert --config C IN --out X (the positional after a --config used to be taken as a
    // second config file, then "input is required").
    Result r = run("convert --config " + q("c.yaml") + " " + q("in.h5") + " --out " + q("o1.h5"));
    EXPECT_EQ(r.exit_code, 0) << r.log;
    EXPECT_TRUE(fs::exists(file("o1.h5")));
    // inspect --set k=v FILE (FILE used to be taken as a second --set value).
    r = run("inspect --set input.min_range_m=0.2 " + q("in.h5"));
    EXPECT_EQ(r.exit_code, 0) << r.log;
    EXPECT_TRUE(has(r.log, "data set")) << r.log;
    // inspect --config C FILE --set k=v (used to say "files is required").
    r = run("inspect --config " + q("c.yaml") + " " + q("in.h5") + " --set input.min_range_m=0.2");
    EXPECT_EQ(r.exit_code, 0) << r.log;
    // Repeated options still collect every value, wherever they are.
    r = run("inspect " + q("in.h5") + " --set input.min_range_m=0.2 " + q("o1.h5") +
            " --set input.drop_duplicates=false -q");
    EXPECT_EQ(r.exit_code, 0) << r.log;
    EXPECT_TRUE(has(r.log, file("in.h5") + ": data set")) << r.log;
    EXPECT_TRUE(has(r.log, file("o1.h5") + ": data set")) << r.log;
    // Common options after the subcommand name and before it.
    EXPECT_EQ(run("-q inspect " + q("in.h5")).exit_code, 0);
    EXPECT_EQ(run("inspect " + q("in.h5") + " --threads 1 -q").exit_code, 0);
}

TEST_F(CliFirstContactTest, HelpListsCommonOptionsAndDefaults) {
    for (const char* command : {"inspect", "convert", "learn", "render", "gallery", "reproduce"}) {
        const Result r = run(std::string(command) + " --help");
        EXPECT_EQ(r.exit_code, 0) << command;
        for (const char* option : {"--threads", "--quiet", "--verbose"})
            EXPECT_TRUE(has(r.log, option)) << command << " --help lacks " << option << "\n"
                                            << r.log;
    }
    const Result learn = run("learn --help");
    EXPECT_TRUE(has(learn.log, "--checkpoint-every UINT=")) << learn.log;
    EXPECT_TRUE(has(learn.log, "--config")) << learn.log;
    const Result gallery = run("gallery --help");
    EXPECT_TRUE(has(gallery.log, "1024]=16")) << gallery.log;  // --count
    EXPECT_TRUE(has(gallery.log, "--threads INT=0")) << gallery.log;
}

TEST_F(CliFirstContactTest, InvalidValueIsBlamedOnTheLayerThatSetIt) {
    write_tiny("in.h5");
    write_text("room.yaml", "features:\n  delta_m: 0.2\n");
    Result r =
        run("inspect --config " + q("room.yaml") + " --set features.delta_m=-1 " + q("in.h5"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(has(r.log, "--set features.delta_m=-1")) << r.log;
    EXPECT_FALSE(has(r.log, "room.yaml")) << "the file's value was valid:\n" << r.log;
    // A bad value in the file, repaired by a --set: accepted.
    write_text("bad.yaml", "features:\n  delta_m: -3\n");
    r = run("inspect --config " + q("bad.yaml") + " --set features.delta_m=0.3 " + q("in.h5"));
    EXPECT_EQ(r.exit_code, 0) << r.log;
    // Not repaired: blamed on the file.
    r = run("inspect --config " + q("bad.yaml") + " --set seed=3 " + q("in.h5"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(has(r.log, "bad.yaml")) << r.log;
    EXPECT_FALSE(has(r.log, "--set seed=3")) << r.log;
}

TEST_F(CliFirstContactTest, NegativeThreadCountIsOneShortLine) {
    write_tiny("in.h5");
    const Result r = run("inspect --threads -1 " + q("in.h5"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(has(r.log, "not a thread count")) << r.log;
    EXPECT_LT(r.log.size(), 200u) << "CLI11's bound of DBL_MAX printed in full?\n" << r.log;
}

TEST_F(CliFirstContactTest, OutIsCheckedBeforeTheInputIsRead) {
    write_text("a_file", "x");
    // The folder of --out cannot exist (a file is in the way). The input does not exist either:
    // the message must be about the output, which shows that it was checked first.
    for (const std::string& command : std::vector<std::string>{
             "learn --input " + q("none.h5") + " --out " + q("a_file/m.h5"),
             "convert " + q("none.h5") + " --out " + q("a_file/o.h5"),
             "features --input " + q("none.h5") + " --out " + q("a_file/f.h5"),
             "compress --input " + q("none.h5") + " --out " + q("a_file/c.r3d"),
             "reproduce --quick --out " + q("a_file/r")}) {
        const Result r = run(command);
        EXPECT_EQ(r.exit_code, 1) << command << "\n" << r.log;
        EXPECT_TRUE(has(r.log, file("a_file"))) << command << "\n" << r.log;
        EXPECT_FALSE(has(r.log, "none.h5")) << "the input was read first: " << command << "\n"
                                            << r.log;
    }
    // An existing folder is not a file name.
    fs::create_directories(file("folder"));
    const Result r = run("learn --input " + q("none.h5") + " --out " + q("folder"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(has(r.log, "is a folder")) << r.log;
}

TEST_F(CliFirstContactTest, LearnCreatesTheMissingFolderOfOut) {
    write_tiny("in.h5");
    const Result r =
        run("learn --input " + q("in.h5") + " --out " + q("new/sub/m.h5") + " --ply " +
            q("other/r.ply") + " --set learning.max_candidates=10 --set features.delta_m=0.08 -q");
    ASSERT_EQ(r.exit_code, 0) << r.log;
    EXPECT_GT(io::read_model_file(file("new/sub/m.h5")).alphabet.words.size(), 0u);
    EXPECT_TRUE(fs::exists(file("other/r.ply")));
    EXPECT_FALSE(fs::exists(file("new/sub/m.h5.lock"))) << "the lock file is removed at the end";
}

TEST_F(CliFirstContactTest, SecondWriterOfTheSameOutIsRefused) {
    write_tiny("in.h5");
    // Another process holds the output (the test plays it, with flock(2) on OUT.lock directly).
    const std::string lock = file("o.h5.lock");
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::write(fd, "4242\n", 5), 5);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    for (const std::string& command :
         std::vector<std::string>{"convert " + q("in.h5") + " --out " + q("o.h5"),
                                  "learn --input " + q("in.h5") + " --out " + q("o.h5") +
                                      " --set learning.max_candidates=10"}) {
        const Result r = run(command);
        EXPECT_EQ(r.exit_code, 1) << command << "\n" << r.log;
        EXPECT_TRUE(has(r.log, "being written by another process (pid 4242)")) << r.log;
        EXPECT_FALSE(fs::exists(file("o.h5"))) << command;
        EXPECT_FALSE(fs::exists(file("o.h5.ckpt"))) << command;
    }
    // Released (or its holder died): the next run goes ahead and removes the lock file.
    ::close(fd);
    const Result r = run("convert " + q("in.h5") + " --out " + q("o.h5"));
    EXPECT_EQ(r.exit_code, 0) << r.log;
    EXPECT_TRUE(fs::exists(file("o.h5")));
    EXPECT_FALSE(fs::exists(lock));
}

TEST_F(CliFirstContactTest, TwoLearnsOnOneOutDoNotBothWrite) {
    write_tiny("in.h5");
    // Both start together; whichever is second must be refused, never interleave files.
    const std::string args = "learn --input " + q("in.h5") + " --out " + q("m.h5") +
                             " --set learning.max_candidates=60 --set features.delta_m=0.08 -q";
    const std::string binary = RECUR3D_BINARY;
    std::string both = "(" + binary + " " + args;
    both += " >" + q("1.txt") + " 2>&1; echo $? >" + q("1.rc") + ") & ";
    both += binary + " " + args + " >" + q("2.txt") + " 2>&1; echo $? >" + q("2.rc") + "; wait";
    ASSERT_EQ(std::system(both.c_str()), 0);
    const int rc1 = std::stoi(test::file_bytes(file("1.rc")));
    const int rc2 = std::stoi(test::file_bytes(file("2.rc")));
    const std::string logs = test::file_bytes(file("1.txt")) + test::file_bytes(file("2.txt"));
    // One succeeds; the other either was refused by the lock or (if it started after the first
    // had finished) found nothing to race. Neither dies with a raw HDF5 error.
    EXPECT_TRUE(rc1 == 0 || rc2 == 0) << logs;
    if (rc1 != 0 || rc2 != 0) {
        EXPECT_TRUE(has(logs, "being written by another process")) << logs;
    }
    EXPECT_FALSE(has(logs, "HDF5")) << logs;
    EXPECT_GT(io::read_model_file(file("m.h5")).alphabet.words.size(), 0u);
    EXPECT_FALSE(fs::exists(file("m.h5.ckpt")));
    EXPECT_FALSE(fs::exists(file("m.h5.lock")));
}

// The first bytes of each format, as their specifications fix them.
TEST_F(CliFirstContactTest, ConvertWritesTheFormatItsExtensionNames) {
    Dataset one;
    one.name = "one";
    Scan s;
    s.name = "s";
    for (int i = 0; i < 50; ++i)
        s.points.emplace_back(0.25f * static_cast<float>(i), 1.0f + 0.125f * static_cast<float>(i),
                              -0.5f);
    s.T_world_sensor.translation() = Eigen::Vector3d(0, 0, 0);
    s.raw_points = s.points.size();
    one.scans.push_back(s);
    io::write_dataset_h5(file("in.h5"), one, "");
    const io::InputConfig keep_all = [] {
        io::InputConfig c;
        c.drop_duplicates = false;
        return c;
    }();
    const auto expect_points = [&](const Scan& got, const std::string& what) {
        ASSERT_EQ(got.points.size(), s.points.size()) << what;
        for (std::size_t i = 0; i < s.points.size(); ++i)
            EXPECT_EQ(got.points[i], s.points[i]) << what << " point " << i;
    };
    struct Case {
        std::string name;
        std::string magic;
    };
    for (const Case& c :
         {Case{"o.ply", "ply\nformat binary_little_endian 1.0\n"}, Case{"o.pcd", "# .PCD v0.7"},
          Case{"o.las", "LASF"}, Case{"o.xyz", "# x y z"}, Case{"o.h5", "\x89HDF\r\n\x1a\n"}}) {
        const Result r = run("convert " + q("in.h5") + " --out " + q(c.name) + " -q");
        ASSERT_EQ(r.exit_code, 0) << c.name << "\n" << r.log;
        EXPECT_EQ(test::file_bytes(file(c.name)).substr(0, c.magic.size()), c.magic) << c.name;
    }
    expect_points(io::read_ply(file("o.ply"), keep_all), "ply");
    expect_points(io::read_pcd(file("o.pcd"), keep_all), "pcd");
    expect_points(io::read_xyz(file("o.xyz"), keep_all), "xyz");
    expect_points(io::read_dataset_h5(file("o.h5")).scans.at(0), "h5");
    const Scan las = io::read_las(file("o.las"), keep_all);  // 0.1 mm integer steps
    ASSERT_EQ(las.points.size(), s.points.size());
    for (std::size_t i = 0; i < s.points.size(); ++i)
        EXPECT_LE((las.points[i] - s.points[i]).cwiseAbs().maxCoeff(), 0.5e-4f + 1e-6f) << i;
    // An extension nothing writes: refused before reading, with the ones that work.
    const Result r = run("convert " + q("in.h5") + " --out " + q("o.las2"));
    EXPECT_EQ(r.exit_code, 2) << r.log;
    EXPECT_TRUE(has(r.log, "cannot write '.las2' files; use .h5")) << r.log;
    EXPECT_FALSE(fs::exists(file("o.las2")));
}

TEST_F(CliFirstContactTest, ReconstructWritesPlyPcdXyzAndPlainPoints) {
    write_tiny("in.h5");
    ASSERT_EQ(run("learn --input " + q("in.h5") + " --out " + q("m.h5") +
                  " --set learning.max_candidates=10 --set features.delta_m=0.08 -q")
                  .exit_code,
              0);
    for (const char* name : {"r.ply", "r.pcd", "r.xyz", "r.h5"})
        ASSERT_EQ(run("reconstruct --model " + q("m.h5") + " --out " + q(name) + " -q").exit_code,
                  0)
            << name;
    ASSERT_EQ(run("reconstruct --model " + q("m.h5") + " --out " + q("plain.ply") + " --plain -q")
                  .exit_code,
              0);
    io::InputConfig keep_all;
    keep_all.drop_duplicates = false;
    const Scan coloured = io::read_ply(file("r.ply"), keep_all);
    ASSERT_GT(coloured.points.size(), 0u);
    EXPECT_TRUE(has(test::file_bytes(file("r.ply")).substr(0, 1500), "property uchar red"));
    EXPECT_FALSE(has(test::file_bytes(file("plain.ply")).substr(0, 1500), "red"));
    const std::vector<Scan> others{
        io::read_ply(file("plain.ply"), keep_all), io::read_pcd(file("r.pcd"), keep_all),
        io::read_xyz(file("r.xyz"), keep_all), io::read_dataset_h5(file("r.h5")).scans.at(0)};
    for (const Scan& other : others) {
        ASSERT_EQ(other.points.size(), coloured.points.size());
        for (std::size_t i = 0; i < other.points.size(); ++i)
            ASSERT_EQ(other.points[i], coloured.points[i]) << i;
    }
}

TEST_F(CliFirstContactTest, LearnWarnsAboutADeltaThatCannotWork) {
    write_tiny("in.h5");
    // The warning comes before the run (with -q too); the run goes on.
    const Result small = run("learn --input " + q("in.h5") + " --out " + q("m.h5") +
                             " --set learning.max_candidates=2 --set features.delta_m=0.004 -q");
    EXPECT_EQ(small.exit_code, 0) << small.log;
    EXPECT_TRUE(has(small.log, "features.delta_m = 0.004 m is below 1.5 point spacings"))
        << small.log;
    const Result fine = run("learn --input " + q("in.h5") + " --out " + q("m2.h5") +
                            " --set learning.max_candidates=2 --set features.delta_m=0.08 -q");
    EXPECT_EQ(fine.exit_code, 0) << fine.log;
    EXPECT_FALSE(has(fine.log, "features.delta_m =")) << fine.log;
}

TEST_F(CliFirstContactTest, RenderTakesAnySupportedInput) {
    write_tiny("in.h5");
    ASSERT_EQ(run("convert " + q("in.h5") + " --out " + q("in.pcd") + " -q").exit_code, 0);
    const std::string png_magic = "\x89PNG\r\n\x1a\n";
    for (const char* input : {"in.h5", "in.pcd"}) {
        const std::string out = std::string(input) + ".png";
        const Result r =
            run("render --input " + q(input) + " --out " + q(out) + " --width 120 --height 90");
        ASSERT_EQ(r.exit_code, 0) << input << "\n" << r.log;
        EXPECT_TRUE(has(r.log, "coloured by height")) << r.log;
        EXPECT_EQ(test::file_bytes(file(out)).substr(0, 8), png_magic) << input;
    }
    // --ply is still accepted (the old name).
    ASSERT_EQ(run("convert " + q("in.h5") + " --out " + q("in.ply") + " -q").exit_code, 0);
    EXPECT_EQ(run("render --ply " + q("in.ply") + " --out " + q("p.png") + " -q").exit_code, 0);
}

}  // namespace
}  // namespace recur3d
