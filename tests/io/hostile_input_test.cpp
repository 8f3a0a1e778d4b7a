// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Regression tests of issue 14 (hostile input): every crash, abort, hang and oversized allocation
// the probe and the fuzzers found, each with its (minimised) input. A hostile file gets a clear
// error naming the file and the problem, never a crash, a loop or an allocation it merely claims.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "io/dataset_reader.hpp"
#include "io/hdf5.hpp"
#include "io/hdf5_dataset.hpp"
#include "io/memory_limit.hpp"
#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "stages/feature_extraction.hpp"
#include "stages/range_image.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::keep_all;
using test::write_bytes;

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

std::string pcd_header(const std::string& sizes,
                       const std::string& counts,
                       const std::string& points,
                       const std::string& data) {
    return "VERSION 0.7\nFIELDS x y z\nSIZE " + sizes + "\nTYPE F F F\nCOUNT " + counts +
           "\nPOINTS " + points + "\nDATA " + data + "\n";
}

// ---- PCD: declared sizes and counts inconsistent with the fields (crashed features, learn) ----

TEST(HostileInput, PcdCountsThatWrapAreRefused) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "wrap.pcd").string();
    // SIZE × COUNT of field z wraps 64 bits to a small record: the reader used to index past the
    // body (ASan: heap-buffer-overflow).
    write_bytes(
        p, pcd_header("4 4 4", "1 1 4611686018427387905", "1", "binary") + std::string(12, '\0'));
    const std::string e = error_of([&] { io::read_dataset(p, keep_all()); });
    EXPECT_TRUE(contains(e, p)) << e;
    EXPECT_TRUE(contains(e, "overflows 64 bits")) << e;
}

TEST(HostileInput, PcdPointCountBeyondTheBytesIsRefusedBeforeAllocating) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "many.pcd").string();
    // 10^12 points declared, 12 bytes present: refused from the sizes, nothing allocated.
    for (const std::string data : {"ascii", "binary"}) {
        write_bytes(p, pcd_header("4 4 4", "1 1 1", "1000000000000", data) + "1 2 3\n");
        const std::string e = error_of([&] { io::read_dataset(p, keep_all()); });
        EXPECT_TRUE(contains(e, p)) << e;
        EXPECT_TRUE(contains(e, "1000000000000 points")) << e;
    }
    // WIDTH × HEIGHT overflowing 64 bits.
    write_bytes(p,
                "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\nHEIGHT 4294967296\n"
                "DATA ascii\n1 2 3\n");
    const std::string e = error_of([&] { io::read_dataset(p, keep_all()); });
    EXPECT_TRUE(contains(e, "WIDTH x HEIGHT")) << e;
    EXPECT_TRUE(contains(e, "overflows 64 bits")) << e;
}

TEST(HostileInput, PlyVertexCountBeyondTheBytesIsRefused) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "many.ply").string();
    write_bytes(p,
                "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n" +
                    std::string(24, '\0'));
    // Nothing is allocated for the 4·10^9 vertices (96 GB): the reader stops at the end of the
    // bytes and says so.
    const std::string e = error_of([&] { io::read_dataset(p, keep_all()); });
    EXPECT_TRUE(contains(e, p)) << e;
    EXPECT_TRUE(contains(e, "item 2 of 4000000000, found the end of the file")) << e;
}

// ---- HDF5: shapes that claim what is not stored (5.8 GB allocated before a bare bad_alloc) ----

/// A one-scan data set whose points dataset is replaced by a chunked n × 3 float dataset with
/// nothing written: HDF5 reports the extents, the file holds no data.
std::string dataset_claiming(const fs::path& dir, hsize_t n) {
    const std::string p = (dir / "claims.h5").string();
    Dataset d;
    d.name = "claims";
    Scan s;
    s.name = "s";
    s.alpha_h_rad = s.alpha_v_rad = 0.01;
    s.points = {Point3f(1, 2, 3)};
    d.scans.push_back(s);
    io::write_dataset_h5(p, d, "");
    const std::string group = "scans/" + io::H5File::open_read(p).list("scans").front();
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(H5Ldelete(f, (group + "/points").c_str(), H5P_DEFAULT), 0);
    const hsize_t dims[2] = {n, 3}, chunk[2] = {1024, 3};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 2, chunk);
    const hid_t ds = H5Dcreate2(f, (group + "/points").c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                dcpl, H5P_DEFAULT);
    EXPECT_GE(ds, 0);
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(f);
    return p;
}

TEST(HostileInput, Hdf5ShapeClaimingHundredsOfMillionsOfPointsIsRefused) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = dataset_claiming(dir, 400'000'000);
    const std::string e = error_of([&] { io::read_dataset(p); });
    EXPECT_TRUE(contains(e, p)) << e;
    EXPECT_TRUE(contains(e, "/points")) << e;
    EXPECT_TRUE(contains(e, "4800000000 bytes declared by its shape")) << e;
    EXPECT_TRUE(contains(e, "bytes stored")) << e;
}

TEST(HostileInput, MaxMemoryRefusesWithTheNumberAndTheSetting) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "ten.pcd").string();
    std::string text = pcd_header("4 4 4", "1 1 1", "10", "ascii");
    for (int i = 1; i <= 10; ++i) text += std::to_string(i) + " 0 0\n";
    write_bytes(p, text);
    io::set_memory_limit(512);
    std::string e;
    try {
        io::read_dataset(p, keep_all());
    } catch (const io::MemoryLimitError& x) {
        e = x.what();
    }
    io::set_memory_limit(0);
    EXPECT_TRUE(contains(e, p)) << e;
    EXPECT_TRUE(contains(e, "reading 10 points (80 bytes each) needs 800 bytes")) << e;
    EXPECT_TRUE(contains(e, "more than --max-memory 512")) << e;
    EXPECT_EQ(io::parse_byte_size("8G"), std::uint64_t{8} << 30);
    EXPECT_EQ(io::parse_byte_size("1.5KiB"), 1536U);
    EXPECT_EQ(io::parse_byte_size("512"), 512U);
    EXPECT_FALSE(io::parse_byte_size("8X"));
    EXPECT_FALSE(io::parse_byte_size("99999999999T"));
    EXPECT_GT(io::memory_limit(), std::uint64_t{1} << 28);  // the machine's RAM by default

    // The command line: the setting in the message, exit 1, and a malformed setting is a usage
    // error (exit 2).
    const fs::path log = dir / "log.txt";
    EXPECT_EQ(test::run_recur3d("--max-memory 0.5K inspect " + p, log), 1);
    EXPECT_TRUE(contains(test::file_bytes(log), "more than --max-memory 512"))
        << test::file_bytes(log);
    EXPECT_EQ(test::run_recur3d("--max-memory lots inspect " + p, log), 2);
    EXPECT_EQ(test::run_recur3d("--max-memory 1G inspect " + p, log), 0);
}

// ---- Model files: index arrays inconsistent (crashed encode, evaluate, reconstruct) ----

io::ModelFile small_model() {
    io::ModelFile m;
    m.alphabet.delta_m = 0.1;
    m.alphabet.patch_size = 2;
    for (int w = 0; w < 3; ++w) {
        Word word;
        word.descriptor = {0.1F, -1.0F, 0.5F, 1.0F};
        for (int p = 0; p <= w; ++p) word.points.emplace_back(0.01F * static_cast<float>(p), 0, 0);
        m.alphabet.words.push_back(word);
    }
    m.model.instances.push_back(Instance{1, Eigen::Isometry3d::Identity(), 0});
    m.epsilon_m = 0.01;
    m.history.push_back(RoundRecord{});
    return m;
}

/// Overwrites a 1-D uint64 or float64 dataset of an existing file with the same number of values.
template <class T>
void overwrite(const std::string& path, const std::string& dataset, const std::vector<T>& v) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_UINT64;
    EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << dataset;
    H5Dclose(d);
    H5Fclose(f);
}

void overwrite_attr(const std::string& path,
                    const std::string& object,
                    const std::string& name,
                    double value) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t o = H5Oopen(f, object.c_str(), H5P_DEFAULT);
    EXPECT_GE(H5Adelete(o, name.c_str()), 0) << name;
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(o, name.c_str(), H5T_IEEE_F64LE, scalar, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), 0) << name;
    H5Aclose(a);
    H5Sclose(scalar);
    H5Oclose(o);
    H5Fclose(f);
}

TEST(HostileInput, ModelIndexArraysAreCheckedBeforeUse) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "model.h5").string();
    io::write_model_file(p, small_model());
    ASSERT_NO_THROW(io::read_model_file(p));
    // Offsets 0 1 3 6 → 0 5 3 6: word 0 would read points 0..4 of 6, word 1 points 5..2: the
    // loader used to read past the points before its "not ascending" check (ASan).
    overwrite<std::uint64_t>(p, "alphabet/point_offsets", {0, 5, 3, 6});
    const std::string e = error_of([&] { io::read_model_file(p); });
    EXPECT_EQ(e, p + ": alphabet/point_offsets is not ascending (entry 2 = 3 < 5)");
}

TEST(HostileInput, ModelAttributesMustBeFiniteAndInRange) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "model.h5").string();
    io::write_model_file(p, small_model());
    overwrite_attr(p, "alphabet", "delta_m", std::numeric_limits<double>::infinity());
    EXPECT_EQ(error_of([&] { io::read_model_file(p); }),
              p + ": alphabet: delta_m must be a finite length > 0, found inf");
    io::write_model_file(p, small_model());
    overwrite_attr(p, "model", "epsilon_m", -0.5);
    EXPECT_EQ(error_of([&] { io::read_model_file(p); }),
              p + ": model: epsilon_m must be a finite length > 0, found -0.500000");
}

TEST(HostileInput, CheckpointCountersMustMatchItsHistory) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const std::string p = (dir / "run.ckpt").string();
    io::Checkpoint c;
    c.history.push_back(RoundRecord{});
    c.history.push_back(RoundRecord{1, 3, 0, 1.0, -1.0, 0, 0, 0, -1, 3});
    c.progress = {1, 3, 3};
    io::write_checkpoint(p, c);
    ASSERT_NO_THROW(io::read_checkpoint(p));
    c.progress.candidates_done = std::numeric_limits<std::size_t>::max();
    io::write_checkpoint(p, c);
    EXPECT_EQ(error_of([&] { io::read_checkpoint(p); }),
              p + ": checkpoint claims 18446744073709551615 candidates done and 3 failures in a "
                  "row, its last history row 3 and 3");
}

// ---- Data sets without scans or points (an abort in learn: the flow graph after a throw) ----

TEST(HostileInput, LearnOnADataSetWithoutScansOrPointsIsAnError) {
    const fs::path dir = test::fresh_temp_dir("recur3d_hostile_");
    const fs::path log = dir / "log.txt";
    Dataset none;
    none.name = "none";
    io::write_dataset_h5((dir / "none.h5").string(), none, "");
    EXPECT_EQ(test::run_recur3d("learn --input " + (dir / "none.h5").string() + " --out " +
                                    (dir / "a.h5").string(),
                                log),
              1);
    EXPECT_TRUE(contains(test::file_bytes(log), (dir / "none.h5").string() + ": no scans"))
        << test::file_bytes(log);
    EXPECT_FALSE(fs::exists(dir / "a.h5"));

    // Scans without points: setup (a flow-graph node) throws; the error reaches main cleanly.
    Dataset empty;
    empty.name = "empty";
    for (int i = 0; i < 2; ++i) {
        Scan s;
        s.name = "s" + std::to_string(i);
        s.alpha_h_rad = s.alpha_v_rad = 0.01;
        empty.scans.push_back(s);
    }
    io::write_dataset_h5((dir / "empty.h5").string(), empty, "");
    EXPECT_EQ(test::run_recur3d("learn --input " + (dir / "empty.h5").string() + " --out " +
                                    (dir / "b.h5").string(),
                                log),
              1);
    const std::string text = test::file_bytes(log);
    EXPECT_TRUE(contains(text, (dir / "empty.h5").string() + ": no points")) << text;
    EXPECT_FALSE(contains(text, "terminate")) << text;
    EXPECT_FALSE(fs::exists(dir / "b.h5"));
}

// ---- Configs: .inf, .nan and duplicate keys were accepted silently ----

TEST(HostileInput, ConfigNumbersMustBeFiniteAndKeysUnique) {
    using pipeline::parse_config;
    auto err = [](const std::string& yaml) {
        return error_of([&] {
            const pipeline::PipelineConfig c = parse_config(yaml, "c.yaml");
            pipeline::validate(c, "c.yaml");
        });
    };
    EXPECT_TRUE(contains(err("features: {delta_m: .inf}\n"),
                         "features.delta_m must be a finite "
                         "number, found inf"));
    EXPECT_TRUE(contains(err("input: {alpha_h_deg: .nan}\n"),
                         "input.alpha_h_deg must be a finite "
                         "number, found nan"));
    EXPECT_TRUE(contains(err("seed: 1\nseed: 2\n"), "config key 'seed' in c.yaml: given twice"));
    EXPECT_EQ(err("seed: 1\n"), "");
}

// ---- Stages: a tiny α looped forever; coordinates near 1e30 overflowed the feature grid ----

TEST(HostileInput, TinyAngularResolutionStillGivesABoundedImage) {
    Scan s;
    s.name = "tiny_alpha";
    s.alpha_h_rad = s.alpha_v_rad = 1e-9 * 3.14159265358979323846 / 180.0;
    for (int i = 0; i < 50; ++i)
        s.points.emplace_back(5.0F, 0.1F * static_cast<float>(i), 0.05F * static_cast<float>(i));
    const auto t0 = std::chrono::steady_clock::now();
    RangeImageConfig config;
    const RangeImage image(s, config);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
    EXPECT_GE(image.height(), 1);
    EXPECT_LE(static_cast<double>(image.width()) * image.height(),
              static_cast<double>(config.max_pixels));
    EXPECT_EQ(image.occupied(), 50U);
}

TEST(HostileInput, HugeCoordinatesGiveAnErrorOrFeaturesNotUndefinedBehaviour) {
    Scan s;
    s.name = "far";
    s.alpha_h_rad = s.alpha_v_rad = 0.02;
    for (int i = 0; i < 200; ++i)
        s.points.emplace_back(1e30F * static_cast<float>(1 + i % 3), 1e29F * static_cast<float>(i),
                              static_cast<float>(i));
    FeatureConfig config;
    config.delta_m = 0.5;
    // Under UBSan (RECUR3D_SANITIZE) a signed overflow here aborts the test; elsewhere it must
    // still end with features or a clean error.
    try {
        extract_scan_features(s, 0, config);
    } catch (const std::exception& e) {
        EXPECT_TRUE(contains(e.what(), "far") || contains(e.what(), "cell")) << e.what();
    }
}

}  // namespace
}  // namespace recur3d
