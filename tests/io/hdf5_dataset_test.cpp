// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/hdf5_dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io/hdf5.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

class Hdf5DatasetTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ =
            fs::temp_directory_path() / ("recur3d_hdf5_dataset_test_" + std::string(info->name()) +
                                         "_" + std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string file(const std::string& name) const { return (dir_ / name).string(); }

    fs::path dir_;
};

template <class F>
std::string error_of(F f) {
    try {
        f();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "(no exception)";
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Three scans: a random one with an arbitrary pose, an empty one, and one with awkward values.
Dataset sample_dataset() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> coord(-50.0f, 50.0f);
    Dataset data;
    data.name = "sample";

    Scan a;
    a.name = "scan000";
    a.source = "/data/scan000.3d";
    for (int i = 0; i < 5000; ++i) a.points.emplace_back(coord(rng), coord(rng), coord(rng));
    a.T_world_sensor = Eigen::Translation3d(1.25, -3.5, 0.1) *
                       Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
    a.alpha_h_rad = 0.5 * M_PI / 180.0;
    a.alpha_v_rad = 0.25 * M_PI / 180.0;
    a.alpha_source = "estimated";
    a.raw_points = 5100;
    a.dropped = {10, 20, 25, 30, 40};
    data.scans.push_back(a);

    Scan empty;  // no points, unknown α, identity pose
    empty.name = "empty";
    data.scans.push_back(empty);

    Scan c;
    c.name = "scän ünïcode";
    c.source = "";
    c.points = {Point3f(std::numeric_limits<float>::denorm_min(), -0.0f, 1e-30f),
                Point3f(std::numeric_limits<float>::max(), 1.0f / 3.0f, -7.0f)};
    c.T_world_sensor.translation() = Eigen::Vector3d(1.0 / 3.0, -1e-300, 1e300);
    c.alpha_h_rad = 1.0 / 7.0;
    c.alpha_v_rad = std::nextafter(0.01, 1.0);
    c.alpha_source = "config";
    c.raw_points = 2;
    data.scans.push_back(c);
    return data;
}

void expect_bit_identical(const Dataset& got, const Dataset& want) {
    EXPECT_EQ(got.name, want.name);
    ASSERT_EQ(got.scans.size(), want.scans.size());
    for (std::size_t s = 0; s < want.scans.size(); ++s) {
        SCOPED_TRACE("scan " + std::to_string(s));
        const Scan& g = got.scans[s];
        const Scan& w = want.scans[s];
        EXPECT_EQ(g.name, w.name);
        EXPECT_EQ(g.source, w.source);
        EXPECT_TRUE(same_bits(g.alpha_h_rad, w.alpha_h_rad));
        EXPECT_TRUE(same_bits(g.alpha_v_rad, w.alpha_v_rad));
        EXPECT_EQ(g.alpha_source, w.alpha_source);
        EXPECT_EQ(g.raw_points, w.raw_points);
        EXPECT_EQ(g.dropped.non_finite, w.dropped.non_finite);
        EXPECT_EQ(g.dropped.zero_range, w.dropped.zero_range);
        EXPECT_EQ(g.dropped.too_near, w.dropped.too_near);
        EXPECT_EQ(g.dropped.out_of_range, w.dropped.out_of_range);
        EXPECT_EQ(g.dropped.duplicates, w.dropped.duplicates);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                EXPECT_TRUE(
                    same_bits(g.T_world_sensor.matrix()(r, c), w.T_world_sensor.matrix()(r, c)))
                    << "pose (" << r << "," << c << ")";
        ASSERT_EQ(g.points.size(), w.points.size());
        for (std::size_t i = 0; i < w.points.size(); ++i)
            for (int k = 0; k < 3; ++k)
                ASSERT_TRUE(same_bits(g.points[i][k], w.points[i][k])) << "point " << i;
    }
}

TEST_F(Hdf5DatasetTest, RoundTripIsBitExactIncludingEmptyScan) {
    const Dataset data = sample_dataset();
    write_dataset_h5(file("d.h5"), data, "seed: 1\n");
    EXPECT_FALSE(fs::exists(file("d.h5.tmp")));
    expect_bit_identical(read_dataset_h5(file("d.h5")), data);
}

TEST_F(Hdf5DatasetTest, EmptyDatasetRoundTrips) {
    Dataset data;
    data.name = "";
    write_dataset_h5(file("e.h5"), data, "");
    const Dataset back = read_dataset_h5(file("e.h5"));
    EXPECT_EQ(back.name, "");
    EXPECT_TRUE(back.scans.empty());
}

TEST_F(Hdf5DatasetTest, SchemaAsDocumented) {
    write_dataset_h5(file("s.h5"), sample_dataset(), "seed: 5\n");
    const H5File f = H5File::open_read(file("s.h5"));
    EXPECT_EQ(f.read_attr_string("/", "format"), "recur3d.dataset");
    EXPECT_EQ(f.read_attr_int64("/", "format_version"), 1);
    EXPECT_EQ(f.read_attr_string("/", "config"), "seed: 5\n");
    // The project version, as `recur3d --version` prints it (cli_data_test checks the binary).
    EXPECT_EQ(f.read_attr_string("/", "created_by"),
              std::string("recur3d ") + RECUR3D_VERSION_STRING);
    EXPECT_EQ(f.list("scans"), (std::vector<std::string>{"000000", "000001", "000002"}));
    EXPECT_EQ(f.read_attr_string("scans/000000", "units"), "m");
    EXPECT_EQ(f.shape("scans/000000/points"), (std::vector<std::size_t>{5000, 3}));
    EXPECT_EQ(f.shape("scans/000001/points"), (std::vector<std::size_t>{0, 3}));
    // Row-major pose: the translation is the last column, i.e. elements 3, 7, 11.
    const auto pose = f.read_2d<double>("scans/000000/T_world_sensor", 4, 4);
    EXPECT_EQ(pose.values[3], 1.25);
    EXPECT_EQ(pose.values[7], -3.5);
    EXPECT_EQ(pose.values[11], 0.1);
    EXPECT_EQ(pose.values[15], 1.0);
}

// "s" + std::to_string(i) trips GCC 12's false -Wrestrict (GCC bug 105329) under -Werror.
std::string scan_name(int i) {
    std::ostringstream o;
    o << 's' << i;
    return o.str();
}

TEST_F(Hdf5DatasetTest, ManyScansKeepOrder) {
    Dataset data;
    data.name = "many";
    for (int i = 0; i < 12; ++i) {
        Scan s;
        s.name = scan_name(i);
        s.points = {Point3f(static_cast<float>(i), 0, 0)};
        data.scans.push_back(s);
    }
    write_dataset_h5(file("m.h5"), data, "");
    const Dataset back = read_dataset_h5(file("m.h5"));
    ASSERT_EQ(back.scans.size(), 12u);
    for (int i = 0; i < 12; ++i)
        EXPECT_EQ(back.scans[static_cast<std::size_t>(i)].name, scan_name(i));
}

TEST_F(Hdf5DatasetTest, WrongFormatNameOrVersionGiveExactErrors) {
    {
        H5File f = H5File::create(file("features.h5"));
        write_format(f, "recur3d.features", 1);
        f.commit();
        H5File g = H5File::create(file("future.h5"));
        write_format(g, "recur3d.dataset", 2);
        g.commit();
    }
    EXPECT_EQ(error_of([&] { read_dataset_h5(file("features.h5")); }),
              file("features.h5") +
                  ": not a recur3d.dataset file (format attribute is 'recur3d.features')");
    EXPECT_EQ(
        error_of([&] { read_dataset_h5(file("future.h5")); }),
        file("future.h5") + ": recur3d.dataset version 2 is newer than this recur3d reads (≤ 1)");
}

TEST_F(Hdf5DatasetTest, MissingDatasetOrAttributeIsNamed) {
    {
        H5File f = H5File::create(file("nopoints.h5"));
        write_format(f, "recur3d.dataset", 1);
        f.write_attr_string("/", "name", "x");
        f.create_group("scans/000000");
        for (const char* key : {"name", "source", "units"})
            f.write_attr_string("scans/000000", key, key == std::string("units") ? "m" : "a");
        for (const char* key : {"alpha_h_rad", "alpha_v_rad"})
            f.write_attr_double("scans/000000", key, 0.01);
        for (const char* key : {"raw_points", "dropped_non_finite", "dropped_zero_range",
                                "dropped_out_of_range", "dropped_duplicates"})
            f.write_attr_uint64("scans/000000", key, 0);
        f.commit();
    }
    EXPECT_EQ(error_of([&] { read_dataset_h5(file("nopoints.h5")); }),
              file("nopoints.h5") + ": /scans/000000/points: dataset not found");

    {
        H5File f = H5File::create(file("noalpha.h5"));
        write_format(f, "recur3d.dataset", 1);
        f.write_attr_string("/", "name", "x");
        f.create_group("scans/000000");
        f.write_attr_string("scans/000000", "name", "a");
        f.write_attr_string("scans/000000", "source", "a");
        f.write_attr_string("scans/000000", "units", "m");
        f.commit();
    }
    EXPECT_EQ(error_of([&] { read_dataset_h5(file("noalpha.h5")); }),
              file("noalpha.h5") + ": attribute 'alpha_h_rad' of '/scans/000000' not found");
}

TEST_F(Hdf5DatasetTest, WrongPointShapeIsReported) {
    Dataset data = sample_dataset();
    data.scans.resize(1);
    write_dataset_h5(file("ok.h5"), data, "");
    // Rebuild the file by hand with N×4 points.
    {
        const H5File src = H5File::open_read(file("ok.h5"));
        H5File f = H5File::create(file("bad.h5"));
        write_format(f, "recur3d.dataset", 1);
        f.write_attr_string("/", "name", "x");
        const std::string g = "scans/000000";
        f.create_group(g);
        for (const char* key : {"name", "source", "units"})
            f.write_attr_string(g, key, src.read_attr_string(g, key));
        for (const char* key : {"alpha_h_rad", "alpha_v_rad"})
            f.write_attr_double(g, key, src.read_attr_double(g, key));
        for (const char* key : {"raw_points", "dropped_non_finite", "dropped_zero_range",
                                "dropped_out_of_range", "dropped_duplicates"})
            f.write_attr_uint64(g, key, src.read_attr_uint64(g, key));
        f.write_2d<float>(g + "/points", std::span<const float>(std::vector<float>(8, 1.0f)), 2, 4);
        f.commit();
    }
    const std::string message = error_of([&] { read_dataset_h5(file("bad.h5")); });
    EXPECT_NE(message.find(file("bad.h5") + ": /scans/000000/points: expected shape any×3"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("found 2×4"), std::string::npos) << message;
}

TEST_F(Hdf5DatasetTest, TruncatedFileErrorNamesTheFile) {
    write_dataset_h5(file("t.h5"), sample_dataset(), "");
    const auto size = fs::file_size(file("t.h5"));
    fs::resize_file(file("t.h5"), size / 2);
    const std::string message = error_of([&] { read_dataset_h5(file("t.h5")); });
    EXPECT_EQ(message.rfind(file("t.h5") + ": ", 0), 0u) << message;
    EXPECT_NE(message.find("truncated"), std::string::npos) << message;
}

TEST_F(Hdf5DatasetTest, NotHdf5AndMissingFile) {
    {
        std::ofstream out(file("x.h5"));
        out << "1 2 3\n";
    }
    EXPECT_EQ(error_of([&] { read_dataset_h5(file("x.h5")); }),
              file("x.h5") + ": not an HDF5 file (no HDF5 signature)");
    EXPECT_EQ(error_of([&] { read_dataset_h5(file("none.h5")); }),
              file("none.h5") + ": no such file");
}

TEST_F(Hdf5DatasetTest, IsHdf5FileChecksSignature) {
    write_dataset_h5(file("y.h5"), Dataset{}, "");
    {
        std::ofstream out(file("y.pcd"));
        out << "# .PCD v0.7\n";
    }
    EXPECT_TRUE(is_hdf5_file(file("y.h5")));
    EXPECT_FALSE(is_hdf5_file(file("y.pcd")));
    EXPECT_FALSE(is_hdf5_file(file("missing.h5")));
}

TEST_F(Hdf5DatasetTest, SameDatasetGivesSameBytes) {
    const Dataset data = sample_dataset();
    write_dataset_h5(file("a.h5"), data, "seed: 1\n");
    write_dataset_h5(file("b.h5"), data, "seed: 1\n");
    std::ifstream a(file("a.h5"), std::ios::binary), b(file("b.h5"), std::ios::binary);
    const std::string bytes_a{std::istreambuf_iterator<char>(a), {}};
    const std::string bytes_b{std::istreambuf_iterator<char>(b), {}};
    EXPECT_FALSE(bytes_a.empty());
    EXPECT_TRUE(bytes_a == bytes_b);
}

}  // namespace
}  // namespace recur3d::io
