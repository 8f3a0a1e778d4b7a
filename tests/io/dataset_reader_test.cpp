// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/dataset_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/hdf5_dataset.hpp"
#include "io/kitti_bin.hpp"
#include "io/pcd.hpp"
#include "io/ply.hpp"
#include "io/xyz.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::keep_all;
using test::write_bytes;

fs::path temp_dir() { return test::fresh_temp_dir("recur3d_dataset_reader_test_"); }

constexpr double kPi = 3.14159265358979323846;

// A spherical grid of points on a sphere of radius r: α_h × α_v, 40 × 20 steps.
PointCloud grid(double r, double alpha_h_deg, double alpha_v_deg) {
    PointCloud pts;
    for (int i = 0; i < 40; ++i)
        for (int j = -10; j < 10; ++j) {
            const double az = i * alpha_h_deg * kPi / 180.0, el = j * alpha_v_deg * kPi / 180.0;
            pts.emplace_back(Eigen::Vector3d(r * std::cos(el) * std::cos(az),
                                             r * std::cos(el) * std::sin(az), r * std::sin(el))
                                 .cast<float>());
        }
    return pts;
}

TEST(DatasetReader, FolderInNameOrderAllFormats) {
    const fs::path dir = temp_dir();
    const PointCloud pts = grid(5.0, 1.0, 2.0);
    Scan s;
    s.points = pts;
    write_pcd((dir / "b.pcd").string(), s, PcdEncoding::kBinaryCompressed);
    write_ply((dir / "a.ply").string(), pts, nullptr, PlyEncoding::kBinaryLittleEndian);
    write_xyz((dir / "d.xyz").string(), pts);
    write_kitti_bin((dir / "c.bin").string(), pts);
    std::ofstream(dir / "README.md") << "not a scan\n";
    const Dataset d = read_dataset(dir.string());
    EXPECT_EQ(d.name, fs::path(dir).filename().string());
    ASSERT_EQ(d.scans.size(), 4u);
    const char* names[4] = {"a", "b", "c", "d"};
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(d.scans[i].name, names[i]);
        ASSERT_EQ(d.scans[i].points.size(), pts.size());
        EXPECT_EQ(d.scans[i].points, pts);
        // No α given: estimated from the grid.
        EXPECT_NEAR(d.scans[i].alpha_h_rad * 180.0 / kPi, 1.0, 0.1);
        EXPECT_NEAR(d.scans[i].alpha_v_rad * 180.0 / kPi, 2.0, 0.2);
    }
    EXPECT_EQ(d.total_points(), 4 * pts.size());
    // format restricts a folder to that format's files.
    InputConfig c;
    c.format = InputFormat::kXyz;
    EXPECT_EQ(read_dataset(dir.string(), c).scans.size(), 1u);
    // A source reads lazily, scan by scan, what read_dataset reads; max_scans keeps the first.
    const ScanSource source(dir.string());
    ASSERT_EQ(source.size(), 4u);
    EXPECT_EQ(source.read(2).points, d.scans[2].points);
    EXPECT_EQ(source.read(3).name, "d");
    InputConfig first;
    first.max_scans = 2;
    const Dataset two = read_dataset(dir.string(), first);
    ASSERT_EQ(two.scans.size(), 2u);
    EXPECT_EQ(two.scans[1].name, "b");
    EXPECT_EQ(ScanSource(dir.string(), first).size(), 2u);
    fs::remove_all(dir);
}

TEST(DatasetReader, GatesDuplicatesAndAlphaFromConfig) {
    const fs::path dir = temp_dir();
    // Ranges 0 (zero), 0.2 (below min), 1, 1 again (duplicate), 5 (at max), 7 (beyond), NaN.
    std::ofstream(dir / "g.xyz") << "0 0 0\n0.2 0 0\n1 0 0\n1 0 0\n0 5 0\n0 0 7\nnan 0 0\n0 2 0\n";
    InputConfig c;
    c.min_range_m = 0.5;
    c.max_range_m = 5.0;
    c.alpha_h_deg = 0.1;
    c.alpha_v_deg = 0.2;
    Dataset d = read_dataset((dir / "g.xyz").string(), c);
    ASSERT_EQ(d.scans.size(), 1u);
    const Scan& s = d.scans[0];
    EXPECT_EQ(s.raw_points, 8u);
    EXPECT_EQ(s.points.size(), 2u);
    EXPECT_EQ(s.dropped.zero_range, 1u);  // 0 0 0
    EXPECT_EQ(s.dropped.too_near, 1u);    // 0.2 0 0, below min_range_m
    EXPECT_EQ(s.dropped.duplicates, 1u);
    EXPECT_EQ(s.dropped.out_of_range, 2u);
    EXPECT_EQ(s.dropped.non_finite, 1u);
    EXPECT_EQ(s.raw_points, s.points.size() + s.dropped.total());
    EXPECT_NEAR(s.alpha_h_rad, 0.1 * kPi / 180.0, 1e-15);
    EXPECT_NEAR(s.alpha_v_rad, 0.2 * kPi / 180.0, 1e-15);
    c.drop_duplicates = false;
    EXPECT_EQ(read_dataset((dir / "g.xyz").string(), c).scans[0].points.size(), 3u);
    fs::remove_all(dir);
}

TEST(DatasetReader, Hdf5IsDispatchedAndGatesReapplied) {
    const fs::path dir = temp_dir();
    Dataset d;
    d.name = "h";
    Scan s;
    s.name = "scan000";
    s.points = {{1, 0, 0}, {3, 0, 0}};
    s.alpha_h_rad = 0.01;
    s.alpha_v_rad = 0.02;
    s.raw_points = 5;
    s.dropped.non_finite = 3;
    d.scans.push_back(s);
    const std::string path = (dir / "d.h5").string();
    write_dataset_h5(path, d, "");
    InputConfig c;
    c.max_range_m = 2.0;
    const Dataset r = read_dataset(path, c);
    ASSERT_EQ(r.scans.size(), 1u);
    EXPECT_EQ(r.scans[0].points.size(), 1u);
    EXPECT_EQ(r.scans[0].raw_points, 5u);
    EXPECT_EQ(r.scans[0].dropped.non_finite, 3u);
    EXPECT_EQ(r.scans[0].dropped.out_of_range, 1u);
    EXPECT_EQ(r.scans[0].alpha_h_rad, 0.01);  // from the file
    EXPECT_EQ(r.scans[0].alpha_v_rad, 0.02);
    fs::remove_all(dir);
}

TEST(DatasetReader, Errors) {
    const fs::path dir = temp_dir();
    const std::string missing = (dir / "nope.pcd").string();
    EXPECT_EQ(error_of([&] { read_dataset(missing); }), missing + ": no such file or folder");
    const std::string odd = (dir / "scan.e57").string();
    std::ofstream(odd) << "x";
    EXPECT_EQ(
        error_of([&] { read_dataset(odd); }),
        odd +
            ": unknown file type '.e57'; expected .pcd .ply .xyz .txt .asc .bin .3d .las .yaml "
            ".yml .h5 .hdf5 or a folder, or set input.format");
    const fs::path empty = dir / "empty";
    fs::create_directories(empty);
    EXPECT_EQ(error_of([&] { read_dataset(empty.string()); }),
              empty.string() +
                  ": expected scan files (.pcd .ply .xyz .txt .asc .bin .3d) in the "
                  "folder, found none");
    InputConfig bad;
    bad.min_range_m = -1;
    EXPECT_EQ(error_of([&] { read_dataset(odd, bad); }),
              odd + ": input settings: min_range_m must be >= 0");
    EXPECT_FALSE(supported_formats().empty());
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d::io
