// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/hdf5_dataset.hpp"
#include "sim/simulator.hpp"
#include "tests/support/cli.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& tag) {
    const fs::path dir =
        fs::temp_directory_path() / ("recur3d_simulate_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

int run(const std::string& args) { return test::run_recur3d(args); }

std::string bytes(const fs::path& p) { return test::file_bytes(p); }

TEST(SimulateCommand, SameSeedSameFileBitForBit) {
    const fs::path dir = temp_dir("seed");
    ASSERT_EQ(run("simulate --preset tiny --seed 3 --out " + (dir / "a.h5").string()), 0);
    ASSERT_EQ(run("simulate --preset tiny --seed 3 -j 1 --out " + (dir / "b.h5").string()), 0);
    ASSERT_EQ(run("simulate --preset tiny --seed 4 --out " + (dir / "c.h5").string()), 0);
    EXPECT_EQ(bytes(dir / "a.h5"), bytes(dir / "b.h5"));
    EXPECT_NE(bytes(dir / "a.h5"), bytes(dir / "c.h5"));
    // The file holds exactly what the stage simulates for that seed.
    const Dataset read = io::read_dataset_h5((dir / "a.h5").string());
    const Dataset expected = simulate_preset("tiny", 3, SimulatorConfig{});
    ASSERT_EQ(read.scans.size(), 1u);
    ASSERT_EQ(read.scans[0].points.size(), expected.scans[0].points.size());
    EXPECT_EQ(std::memcmp(read.scans[0].points.data(), expected.scans[0].points.data(),
                          expected.scans[0].points.size() * sizeof(Point3f)),
              0);
    EXPECT_TRUE(read.scans[0].T_world_sensor.isApprox(expected.scans[0].T_world_sensor, 0.0));
    EXPECT_DOUBLE_EQ(read.scans[0].alpha_h_rad, expected.scans[0].alpha_h_rad);
    fs::remove_all(dir);
}

TEST(SimulateCommand, NoiseAndSetReachTheSimulator) {
    const fs::path dir = temp_dir("noise");
    ASSERT_EQ(run("simulate --preset tiny --noise 0 --out " + (dir / "a.h5").string()), 0);
    ASSERT_EQ(run("simulate --preset tiny --set simulator.noise_sigma_m=0 --out " +
                  (dir / "b.h5").string()),
              0);
    SimulatorConfig quiet;
    quiet.noise_sigma_m = 0.0;
    const Dataset expected = simulate_preset("tiny", 1, quiet);
    for (const char* name : {"a.h5", "b.h5"}) {
        const Dataset read = io::read_dataset_h5((dir / name).string());
        ASSERT_EQ(read.scans.size(), 1u);
        ASSERT_EQ(read.scans[0].points.size(), expected.scans[0].points.size()) << name;
        EXPECT_EQ(std::memcmp(read.scans[0].points.data(), expected.scans[0].points.data(),
                              expected.scans[0].points.size() * sizeof(Point3f)),
                  0)
            << name;
    }
    fs::remove_all(dir);
}

TEST(SimulateCommand, UsageErrorsExitTwo) {
    const fs::path dir = temp_dir("usage");
    EXPECT_EQ(run("simulate --preset nope --out " + (dir / "a.h5").string()), 2);
    EXPECT_EQ(run("simulate --preset tiny"), 2);  // --out missing
    EXPECT_EQ(run("simulate --preset tiny --noise -1 --out " + (dir / "a.h5").string()), 2);
    EXPECT_EQ(run("simulate --preset tiny --set simulator.alpha_h_deg=0 --out " +
                  (dir / "a.h5").string()),
              2);
    EXPECT_FALSE(fs::exists(dir / "a.h5"));
    fs::remove_all(dir);
}

TEST(DemoCommand, WritesCorridorPerson) {
    const fs::path dir = temp_dir("demo");
    ASSERT_EQ(run("demo --out " + (dir / "out").string()), 0);
    const Dataset read = io::read_dataset_h5((dir / "out" / "corridor_person.h5").string());
    ASSERT_EQ(read.scans.size(), 1u);
    EXPECT_GE(read.scans[0].points.size(), 50000u);
    EXPECT_LE(read.scans[0].points.size(), 56000u);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d
