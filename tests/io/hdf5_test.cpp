// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/hdf5.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

class Hdf5Test : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("recur3d_hdf5_test_" + std::string(info->name()) + "_" +
                                            std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string file(const std::string& name) const { return (dir_ / name).string(); }

    fs::path dir_;
};

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Expects f() to throw std::runtime_error whose message contains every fragment.
template <class F>
void expect_error(F f, const std::vector<std::string>& fragments) {
    try {
        f();
        FAIL() << "no exception; expected one containing '" << fragments.front() << "'";
    } catch (const std::runtime_error& e) {
        const std::string message = e.what();
        for (const auto& fragment : fragments)
            EXPECT_NE(message.find(fragment), std::string::npos)
                << "message '" << message << "' lacks '" << fragment << "'";
    }
}

template <class T>
std::vector<T> pattern(std::size_t n) {
    std::vector<T> v(n);
    std::mt19937_64 rng(42);
    for (auto& x : v) {
        if constexpr (std::is_floating_point_v<T>) {
            x = static_cast<T>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng));
        } else {
            x = static_cast<T>(rng());
        }
    }
    return v;
}

template <class T>
void round_trip_type(const std::string& path) {
    const auto small = pattern<T>(7);
    const auto large = pattern<T>(3 * 20000);  // chunked and deflated
    const auto extremes =
        std::vector<T>{std::numeric_limits<T>::lowest(), std::numeric_limits<T>::max(),
                       std::numeric_limits<T>::min(), T(0)};
    {
        H5File f = H5File::create(path);
        f.write_1d("a/small", small);
        f.write_1d("a/extremes", extremes);
        f.write_2d<T>("a/large", std::span<const T>(large), 20000, 3);
        f.write_2d<T>("a/empty", std::span<const T>(), 0, 3);
        f.write_1d("a/empty1", std::vector<T>{});
        f.commit();
    }
    const H5File f = H5File::open_read(path);
    EXPECT_EQ(f.read_1d<T>("a/small"), small);
    EXPECT_EQ(f.read_1d<T>("/a/extremes"), extremes);
    const auto large_read = f.read_2d<T>("a/large", kAnyExtent, 3);
    EXPECT_EQ(large_read.rows, 20000u);
    EXPECT_EQ(large_read.cols, 3u);
    EXPECT_EQ(large_read.values, large);
    const auto empty = f.read_2d<T>("a/empty");
    EXPECT_EQ(empty.rows, 0u);
    EXPECT_EQ(empty.cols, 3u);
    EXPECT_TRUE(empty.values.empty());
    EXPECT_TRUE(f.read_1d<T>("a/empty1").empty());
    EXPECT_EQ(f.shape("a/large"), (std::vector<std::size_t>{20000, 3}));
}

TEST_F(Hdf5Test, RoundTripEveryElementType) {
    round_trip_type<float>(file("f.h5"));
    round_trip_type<double>(file("d.h5"));
    round_trip_type<std::int32_t>(file("i32.h5"));
    round_trip_type<std::uint32_t>(file("u32.h5"));
    round_trip_type<std::uint8_t>(file("u8.h5"));
    round_trip_type<std::int64_t>(file("i64.h5"));
    round_trip_type<std::uint64_t>(file("u64.h5"));
}

TEST_F(Hdf5Test, LargeArraysAreCompressed) {
    // 1 MB of a repetitive pattern must take far less on disk when deflated, and not when level 0.
    std::vector<float> values(256 * 1024);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i % 16);
    {
        H5File f = H5File::create(file("z.h5"));
        f.write_1d("v", values);
        f.commit();
        H5File g = H5File::create(file("raw.h5"));
        g.write_1d("v", values, 0);
        g.commit();
    }
    EXPECT_LT(fs::file_size(file("z.h5")), values.size() * sizeof(float) / 10);
    EXPECT_GT(fs::file_size(file("raw.h5")), values.size() * sizeof(float));
    EXPECT_EQ(H5File::open_read(file("z.h5")).read_1d<float>("v"), values);
    EXPECT_EQ(H5File::open_read(file("raw.h5")).read_1d<float>("v"), values);
}

TEST_F(Hdf5Test, AttributesRoundTrip) {
    const std::string yaml = "seed: 1\ninput:\n  format: auto\n" + std::string(70000, '#');
    {
        H5File f = H5File::create(file("attr.h5"));
        f.create_group("g/h");
        f.write_1d("g/data", std::vector<double>{1.0, 2.0});
        f.write_attr_string("/", "name", "corridor");
        f.write_attr_string("/", "empty", "");
        f.write_attr_string("/", "config", yaml);  // > 64 KiB
        f.write_attr_double("g/h", "alpha", 0.00872664625997);
        f.write_attr_double("g/h", "alpha", -2.5);  // replaces
        f.write_attr_int64("g", "i", std::numeric_limits<std::int64_t>::min());
        f.write_attr_uint64("g", "u", std::numeric_limits<std::uint64_t>::max());
        f.write_attr_doubles("g/data", "v", std::vector<double>{0.1, -0.2, 1e300});
        f.write_attr_doubles("g/data", "none", std::vector<double>{});
        f.commit();
    }
    const H5File f = H5File::open_read(file("attr.h5"));
    EXPECT_EQ(f.read_attr_string("/", "name"), "corridor");
    EXPECT_EQ(f.read_attr_string("", "empty"), "");
    EXPECT_EQ(f.read_attr_string("/", "config"), yaml);
    EXPECT_EQ(f.read_attr_double("/g/h", "alpha"), -2.5);
    EXPECT_EQ(f.read_attr_int64("g", "i"), std::numeric_limits<std::int64_t>::min());
    EXPECT_EQ(f.read_attr_uint64("g", "u"), std::numeric_limits<std::uint64_t>::max());
    EXPECT_EQ(f.read_attr_doubles("g/data", "v"), (std::vector<double>{0.1, -0.2, 1e300}));
    EXPECT_TRUE(f.read_attr_doubles("g/data", "none").empty());
    EXPECT_TRUE(f.has_attr("g", "i"));
    EXPECT_FALSE(f.has_attr("g", "missing"));
}

TEST_F(Hdf5Test, GroupsHasAndSortedList) {
    {
        H5File f = H5File::create(file("g.h5"));
        f.create_group("scans/000002");
        f.create_group("scans/000000");
        f.create_group("scans/000010");
        f.create_group("scans/000001");
        f.create_group("scans/000001");  // idempotent
        f.write_1d("scans/b_data", std::vector<std::uint8_t>{1});
        f.commit();
    }
    const H5File f = H5File::open_read(file("g.h5"));
    EXPECT_TRUE(f.has("/"));
    EXPECT_TRUE(f.has("scans"));
    EXPECT_TRUE(f.has("/scans/000010"));
    EXPECT_TRUE(f.has("scans/b_data"));
    EXPECT_FALSE(f.has("scans/000003"));
    EXPECT_FALSE(f.has("nothing/deeper/still"));
    EXPECT_EQ(f.list("scans"),
              (std::vector<std::string>{"000000", "000001", "000002", "000010", "b_data"}));
    EXPECT_EQ(f.list("/"), (std::vector<std::string>{"scans"}));
    expect_error([&] { f.list("scans/b_data"); }, {"g.h5", "scans/b_data", "expected a group"});
    expect_error([&] { f.list("nope"); }, {"g.h5", "/nope", "no such group"});
}

TEST_F(Hdf5Test, ShapeAndTypeMismatchesSayExpectedAndFound) {
    {
        H5File f = H5File::create(file("m.h5"));
        f.write_2d<float>("pts", std::span<const float>(pattern<float>(12)), 4, 3);
        f.write_1d("ids", std::vector<std::uint32_t>{1, 2, 3});
        f.create_group("grp");
        f.commit();
    }
    const H5File f = H5File::open_read(file("m.h5"));
    expect_error([&] { f.read_2d<double>("pts"); },
                 {"m.h5", "/pts", "expected float64 elements, found float32"});
    expect_error([&] { f.read_2d<float>("pts", kAnyExtent, 4); },
                 {"m.h5", "/pts", "expected shape any×4", "found 4×3"});
    expect_error([&] { f.read_2d<float>("pts", 5, 3); }, {"expected shape 5×3", "found 4×3"});
    expect_error([&] { f.read_1d<float>("pts"); }, {"expected shape any (rank 1)", "(rank 2)"});
    expect_error([&] { f.read_1d<std::int32_t>("ids"); },
                 {"/ids", "expected int32 elements, found uint32"});
    expect_error([&] { f.read_1d<std::uint64_t>("ids"); }, {"expected uint64", "found uint32"});
    expect_error([&] { f.read_1d<float>("missing"); }, {"m.h5", "/missing", "dataset not found"});
    expect_error([&] { f.read_1d<float>("grp"); }, {"/grp", "expected a dataset, found a group"});
    // Writing shape/size disagreements and duplicates.
    H5File w = H5File::create(file("w.h5"));
    expect_error([&] { w.write_2d<float>("x", std::span<const float>(pattern<float>(5)), 2, 3); },
                 {"w.h5", "/x", "needs 6 values, got 5"});
    w.write_1d("y", std::vector<float>{1.0f});
    expect_error([&] { w.write_1d("y", std::vector<float>{2.0f}); }, {"/y", "already exists"});
    expect_error([&] { w.write_1d("z", std::vector<float>{2.0f}, 10); }, {"deflate level"});
}

TEST_F(Hdf5Test, MissingOrMistypedAttributeIsNamed) {
    {
        H5File f = H5File::create(file("a.h5"));
        f.create_group("s");
        f.write_attr_double("s", "alpha", 1.0);
        f.write_attr_string("s", "name", "x");
        f.commit();
    }
    const H5File f = H5File::open_read(file("a.h5"));
    expect_error([&] { f.read_attr_double("s", "alpha_v_rad"); },
                 {"a.h5", "attribute 'alpha_v_rad' of '/s' not found"});
    expect_error([&] { f.read_attr_string("s", "alpha"); },
                 {"attribute 'alpha' of '/s'", "expected one string, found 1 of float64"});
    expect_error([&] { f.read_attr_int64("s", "alpha"); }, {"expected one int64", "float64"});
    expect_error([&] { f.read_attr_double("s", "name"); }, {"expected one float64", "string"});
    expect_error([&] { f.read_attr_double("t", "alpha"); }, {"a.h5", "/t", "no such group"});
}

TEST_F(Hdf5Test, UncommittedFileIsRemovedAndTargetUntouched) {
    const std::string path = file("out.h5");
    {
        std::ofstream old(path);
        old << "previous content";
    }
    {
        H5File f = H5File::create(path);
        EXPECT_TRUE(fs::exists(path + ".tmp"));
        f.write_1d("x", std::vector<double>{1.0});
    }  // no commit: e.g. an exception while writing
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    EXPECT_EQ(read_bytes(path), "previous content");

    {
        H5File f = H5File::create(path);
        f.write_1d("x", std::vector<double>{1.0});
        f.commit();
        EXPECT_FALSE(fs::exists(path + ".tmp"));
        expect_error([&] { f.write_1d("y", std::vector<double>{1.0}); }, {"closed"});
    }
    EXPECT_EQ(H5File::open_read(path).read_1d<double>("x"), std::vector<double>{1.0});

    // Move assignment closes (and removes) the file it replaces.
    H5File a = H5File::create(file("a.h5"));
    a = H5File::create(file("b.h5"));
    EXPECT_FALSE(fs::exists(file("a.h5.tmp")));
    EXPECT_TRUE(fs::exists(file("b.h5.tmp")));
}

TEST_F(Hdf5Test, OpenReadRejectsMissingAndNonHdf5Files) {
    expect_error([&] { H5File::open_read(file("absent.h5")); }, {"absent.h5", "no such file"});
    {
        std::ofstream text(file("text.h5"));
        text << "ply\nformat ascii 1.0\n";
    }
    expect_error([&] { H5File::open_read(file("text.h5")); }, {"text.h5", "not an HDF5 file"});
    { std::ofstream empty(file("empty.h5")); }
    expect_error([&] { H5File::open_read(file("empty.h5")); }, {"empty.h5", "not an HDF5 file"});
    expect_error([&] { H5File::open_read(dir_.string()); }, {"is a directory"});
    expect_error([&] { H5File::create(file("no/such/dir/x.h5")); }, {"x.h5", "cannot create"});
}

TEST_F(Hdf5Test, ReadOnlyFileRejectsWrites) {
    {
        H5File f = H5File::create(file("r.h5"));
        f.commit();
    }
    H5File f = H5File::open_read(file("r.h5"));
    expect_error([&] { f.create_group("g"); }, {"r.h5", "read-only"});
    expect_error([&] { f.write_attr_double("/", "a", 1.0); }, {"r.h5", "read-only"});
    expect_error([&] { f.commit(); }, {"r.h5", "read-only"});
}

TEST_F(Hdf5Test, CheckFormatNamesFileNameAndVersion) {
    const auto make = [&](const std::string& name, const std::string& format, std::int64_t v) {
        H5File f = H5File::create(file(name));
        if (!format.empty()) write_format(f, format, v);
        f.commit();
    };
    make("ok.h5", "recur3d.dataset", 1);
    make("other.h5", "recur3d.features", 1);
    make("new.h5", "recur3d.dataset", 3);
    make("bare.h5", "", 0);
    EXPECT_EQ(check_format(H5File::open_read(file("ok.h5")), "recur3d.dataset", 1), 1);
    expect_error([&] { check_format(H5File::open_read(file("other.h5")), "recur3d.dataset", 1); },
                 {file("other.h5") +
                  ": not a recur3d.dataset file (format attribute is 'recur3d.features')"});
    expect_error(
        [&] { check_format(H5File::open_read(file("new.h5")), "recur3d.dataset", 2); },
        {file("new.h5") + ": recur3d.dataset version 3 is newer than this recur3d reads (≤ 2)"});
    expect_error([&] { check_format(H5File::open_read(file("bare.h5")), "recur3d.dataset", 1); },
                 {file("bare.h5") + ": not a recur3d.dataset file (no format attribute)"});
}

TEST_F(Hdf5Test, SameContentGivesSameBytes) {
    const auto write = [&](const std::string& name) {
        H5File f = H5File::create(file(name));
        write_format(f, "recur3d.dataset", 1);
        f.create_group("scans/000000");
        f.write_attr_string("scans/000000", "name", "scan000");
        f.write_2d<float>("scans/000000/points", std::span<const float>(pattern<float>(30000)),
                          10000, 3);
        f.commit();
    };
    write("one.h5");
    // A second apart: an object header that stored its modification time would differ.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    write("two.h5");
    EXPECT_EQ(read_bytes(file("one.h5")), read_bytes(file("two.h5")));
}

}  // namespace
}  // namespace recur3d::io
