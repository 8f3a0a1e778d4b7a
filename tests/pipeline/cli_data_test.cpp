// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `recur3d inspect` and `recur3d convert`, run as a separate process.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "io/hdf5.hpp"
#include "io/hdf5_dataset.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

struct Result {
    int exit_code = -1;
    std::string out;
    std::string err;
};

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class CliDataTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("recur3d_cli_data_test_" + std::string(info->name()) +
                                            "_" + std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string file(const std::string& name) const { return (dir_ / name).string(); }

    /// Runs `recur3d ARGS` with stdout and stderr captured to files.
    Result run(const std::string& args) const {
        const std::string command = std::string("'") + RECUR3D_BINARY + "' " + args + " >'" +
                                    file("stdout.txt") + "' 2>'" + file("stderr.txt") + "'";
        const int status = std::system(command.c_str());
        Result r;
        r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(file("stdout.txt"));
        r.err = slurp(file("stderr.txt"));
        return r;
    }

    fs::path dir_;
};

/// Two scans: 100 points on a line and an empty one; the sensor of the first at (1, 2, 3).
Dataset two_scans() {
    Dataset data;
    data.name = "twoscans";
    Scan a;
    a.name = "first";
    a.source = "made/by/test";
    for (int i = 0; i < 100; ++i) a.points.emplace_back(0.5f * static_cast<float>(i), -1.0f, 2.0f);
    a.T_world_sensor.translation() = Eigen::Vector3d(1, 2, 3);
    a.alpha_h_rad = 0.5 * M_PI / 180.0;
    a.alpha_v_rad = 0.25 * M_PI / 180.0;
    a.alpha_source = "config";
    a.raw_points = 103;
    a.dropped.non_finite = 3;
    data.scans.push_back(a);
    Scan b;
    b.name = "second";
    data.scans.push_back(b);
    return data;
}

TEST_F(CliDataTest, InspectPrintsEveryScan) {
    io::write_dataset_h5(file("in.h5"), two_scans(), "");
    const Result r = run("inspect '" + file("in.h5") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("data set 'twoscans', 2 scans"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("scan 0 'first' from made/by/test"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("points   100 of 103 read; dropped 3 (non-finite 3, zero range 0"),
              std::string::npos)
        << r.out;
    // Bounding box of x = 0 … 49.5, y = −1, z = 2.
    EXPECT_NE(r.out.find("min (0.000, -1.000, 2.000) m, max (49.500, -1.000, 2.000) m"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("at (1.000, 2.000, 3.000) m, roll 0.00 pitch 0.00 yaw 0.00 deg"),
              std::string::npos)
        << r.out;
    // read_dataset re-applies the input settings to .h5 input, so α now counts as from the file.
    EXPECT_NE(r.out.find("h 0.5000 deg, v 0.2500 deg (file)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("scan 1 'second'"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(no points)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("total: 2 scans, 100 points of 103 read; dropped 3"), std::string::npos)
        << r.out;
}

TEST_F(CliDataTest, InspectBadFileExitsOneAndNamesIt) {
    io::write_dataset_h5(file("good.h5"), two_scans(), "");
    {
        std::ofstream bad(file("bad.h5"));
        bad << "this is not HDF5\n";
    }
    const Result r = run("inspect '" + file("good.h5") + "' '" + file("bad.h5") + "'");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(file("bad.h5")), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("data set 'twoscans'"), std::string::npos) << "good file still shown";
}

TEST_F(CliDataTest, UnknownOptionExitsTwo) {
    io::write_dataset_h5(file("in.h5"), two_scans(), "");
    EXPECT_EQ(run("inspect --no-such-option '" + file("in.h5") + "'").exit_code, 2);
    EXPECT_EQ(run("convert '" + file("in.h5") + "' --out '" + file("o.h5") + "' --bogus").exit_code,
              2);
    EXPECT_EQ(run("convert '" + file("in.h5") + "'").exit_code, 2) << "--out is required";
    EXPECT_EQ(run("inspect --set no.such.key=1 '" + file("in.h5") + "'").exit_code, 2);
}

TEST_F(CliDataTest, ConvertWritesSameDataAndConfig) {
    const Dataset data = two_scans();
    io::write_dataset_h5(file("in.h5"), data, "");
    const Result r = run("convert '" + file("in.h5") + "' --out '" + file("sub/out.h5") +
                         "' --set seed=77 --set input.drop_duplicates=false");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(file("sub/out.h5.tmp")));
    const Dataset back = io::read_dataset_h5(file("sub/out.h5"));
    ASSERT_EQ(back.scans.size(), 2u);
    EXPECT_EQ(back.name, data.name);
    ASSERT_EQ(back.scans[0].points.size(), 100u);
    for (std::size_t i = 0; i < 100; ++i)
        EXPECT_EQ(back.scans[0].points[i], data.scans[0].points[i]) << i;
    EXPECT_TRUE(back.scans[1].points.empty());
    EXPECT_EQ(back.scans[0].T_world_sensor.translation(), Eigen::Vector3d(1, 2, 3));
    const std::string config =
        io::H5File::open_read(file("sub/out.h5")).read_attr_string("/", "config");
    EXPECT_NE(config.find("seed: 77"), std::string::npos) << config;
    EXPECT_NE(config.find("drop_duplicates: false"), std::string::npos) << config;
}

TEST_F(CliDataTest, ConvertOfBadInputLeavesNoOutput) {
    {
        std::ofstream bad(file("bad.h5"));
        bad << "garbage";
    }
    const Result r = run("convert '" + file("bad.h5") + "' --out '" + file("out.h5") + "'");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(file("bad.h5")), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(file("out.h5")));
    EXPECT_FALSE(fs::exists(file("out.h5.tmp")));

    const Result missing = run("convert '" + file("none.h5") + "' --out '" + file("out.h5") + "'");
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find(file("none.h5")), std::string::npos) << missing.err;
    EXPECT_FALSE(fs::exists(file("out.h5")));
    EXPECT_FALSE(fs::exists(file("out.h5.tmp")));
}

}  // namespace
}  // namespace recur3d
