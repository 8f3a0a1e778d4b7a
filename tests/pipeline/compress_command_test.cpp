// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// compress / decompress / inspect / measure through the binary: a round trip on a simulated
// multi-scan set, the same bytes at 1 and 2 threads, damaged files refused with the section
// named, outputs by extension, and a linked alphabet.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/hdf5_dataset.hpp"
#include "io/ply.hpp"
#include "io/r3d_file.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

class CompressCommand : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // Outside a test there is no test name for fresh_temp_dir: the suite's folder by pid.
        dir_ = fs::temp_directory_path() / ("compress_command_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        ASSERT_EQ(
            test::run_recur3d("simulate --preset tiny_multi --out " + (dir_ / "scene.h5").string()),
            0);
    }
    static void TearDownTestSuite() { fs::remove_all(dir_); }
    static fs::path dir_;
};
fs::path CompressCommand::dir_;

// The estimate before a run: above --max-memory the run is refused at once, with the estimate,
// the limit and the settings to change, and nothing is written.
TEST_F(CompressCommand, EstimateAboveTheMemoryLimitIsRefusedBeforeWork) {
    const fs::path scene = dir_ / "scene.h5";
    const fs::path out = dir_ / "refused.r3d";
    const fs::path log = dir_ / "refused.log";
    EXPECT_EQ(
        test::run_recur3d(
            "compress --max-memory 1M --input " + scene.string() + " --out " + out.string(), log),
        1);
    const std::string text = test::file_bytes(log);
    EXPECT_NE(text.find("more than --max-memory 1.00 MiB"), std::string::npos) << text;
    EXPECT_NE(text.find("input.max_scans"), std::string::npos) << text;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out.string() + ".tmp"));
    // Within the limit the same command runs.
    EXPECT_EQ(test::run_recur3d("compress --max-memory 4G --input " + scene.string() + " --out " +
                                out.string()),
              0);
    EXPECT_TRUE(fs::exists(out));
}

TEST_F(CompressCommand, RoundTripMeetsTheTargetAndIsThreadIndependent) {
    const fs::path scene = dir_ / "scene.h5";
    const fs::path a = dir_ / "a.r3d", b = dir_ / "b.r3d";
    ASSERT_EQ(test::run_recur3d("compress --threads 1 --input " + scene.string() + " --out " +
                                a.string() + " --target-inliers 0.97"),
              0);
    ASSERT_EQ(test::run_recur3d("compress --threads 2 --input " + scene.string() + " --out " +
                                b.string() + " --target-inliers 0.97"),
              0);
    EXPECT_EQ(test::file_bytes(a), test::file_bytes(b));
    EXPECT_FALSE(fs::exists(a.string() + ".tmp"));

    // Decoded to every output format; the HDF5 data set keeps every scan's pose.
    for (const char* ext : {".ply", ".pcd", ".h5"}) {
        const fs::path out = dir_ / (std::string("a_decoded") + ext);
        ASSERT_EQ(test::run_recur3d("decompress " + a.string() + " --out " + out.string()), 0)
            << ext;
        EXPECT_TRUE(fs::exists(out)) << ext;
    }
    const Dataset original = io::read_dataset_h5(scene.string());
    const Dataset decoded = io::read_dataset_h5((dir_ / "a_decoded.h5").string());
    ASSERT_EQ(decoded.scans.size(), original.scans.size());
    for (std::size_t s = 0; s < decoded.scans.size(); ++s)
        EXPECT_TRUE(
            decoded.scans[s].T_world_sensor.isApprox(original.scans[s].T_world_sensor, 1e-12));
    const std::string ply = test::file_bytes(dir_ / "a_decoded.ply");
    EXPECT_NE(ply.find("comment recur3d scan"), std::string::npos);

    // The metric on the decoded file: at least the target at σ.
    const fs::path json = dir_ / "measure.json";
    ASSERT_EQ(test::run_recur3d("measure --json --input " + scene.string() + " --decoded " +
                                    (dir_ / "a_decoded.ply").string() + " --bytes " +
                                    std::to_string(fs::file_size(a)),
                                json),
              0);
    const std::string m = test::file_bytes(json);
    const auto at = m.find("\"inliers\": ");
    ASSERT_NE(at, std::string::npos) << m;
    EXPECT_GE(std::stod(m.substr(at + 11)), 0.97) << m;

    // inspect names every section.
    const fs::path log = dir_ / "inspect.txt";
    ASSERT_EQ(test::run_recur3d("inspect " + a.string(), log), 0);
    const std::string report = test::file_bytes(log);
    for (const char* tag : {"CONF", "SCAN", "ALPH", "INST", "RESI"})
        EXPECT_NE(report.find(tag), std::string::npos) << tag;
}

TEST_F(CompressCommand, DamagedFilesAreRefusedNamingTheSection) {
    const fs::path a = dir_ / "d.r3d";
    ASSERT_EQ(test::run_recur3d("compress --input " + (dir_ / "scene.h5").string() + " --out " +
                                a.string()),
              0);
    std::vector<io::R3dSection> sections;
    io::read_r3d(a.string(), &sections);
    std::string bytes = test::file_bytes(a);
    std::size_t begin = 12;
    for (const auto& s : sections) {
        std::string bad = bytes;
        bad[begin + 16 + (s.bytes - 16) / 2] ^= 0x5A;  // a payload byte of this section
        const fs::path p = dir_ / ("bad_" + s.tag + ".r3d");
        std::ofstream(p, std::ios::binary) << bad;
        const fs::path log = dir_ / ("bad_" + s.tag + ".txt");
        EXPECT_EQ(test::run_recur3d(
                      "decompress " + p.string() + " --out " + (dir_ / "x.ply").string(), log),
                  1);
        const std::string e = test::file_bytes(log);
        EXPECT_NE(e.find("section " + s.tag), std::string::npos) << e;
        EXPECT_NE(e.find(p.filename().string()), std::string::npos) << e;
        begin += s.bytes;
    }
    EXPECT_FALSE(fs::exists(dir_ / "x.ply"));  // nothing half-written
    std::ofstream(dir_ / "cut.r3d", std::ios::binary) << bytes.substr(0, bytes.size() - 7);
    const fs::path log = dir_ / "cut.txt";
    EXPECT_EQ(test::run_recur3d("decompress " + (dir_ / "cut.r3d").string() + " --out " +
                                    (dir_ / "x.ply").string(),
                                log),
              1);
    EXPECT_NE(test::file_bytes(log).find("truncated"), std::string::npos);
    EXPECT_EQ(test::run_recur3d("decompress " + a.string() + " --out " + (dir_ / "x.las").string()),
              2);
}

// A known alphabet encodes the scans; linked, the alphabet is stored once in its own file, the
// .r3d keeps its hash, and decoding needs that file.
// compress --alphabet places the words (codec.known_alphabet = place, the default) without the
// learner: the same bytes at 1 and 2 threads, instances in the file, no larger than the direct
// coding, and a decoded file that meets the inlier target; the learner's way (the paper's scene
// rebuilding) still works.
TEST_F(CompressCommand, KnownAlphabetPlacedIsThreadIndependentAndMeetsTheTarget) {
    const fs::path scene = dir_ / "scene.h5";
    const fs::path model = dir_ / "placed_words.h5";
    ASSERT_EQ(test::run_recur3d("learn --input " + scene.string() + " --out " + model.string() +
                                " --set learning.max_candidates=20 "
                                "--set learning.candidates_per_round=5"),
              0);
    const fs::path a = dir_ / "placed1.r3d", b = dir_ / "placed2.r3d", json = dir_ / "placed.json";
    // Linked, the alphabet is not paid by this small file: its scans keep the instances that
    // make them smaller.
    const std::string link = " --link-alphabet " + (dir_ / "placed.r3a").string();
    ASSERT_EQ(test::run_recur3d("compress --json --threads 1 --input " + scene.string() +
                                    " --alphabet " + model.string() + link + " --out " + a.string(),
                                json),
              0);
    ASSERT_EQ(test::run_recur3d("compress --threads 2 --input " + scene.string() + " --alphabet " +
                                model.string() + link + " --out " + b.string()),
              0);
    EXPECT_EQ(test::file_bytes(a), test::file_bytes(b));
    const std::string js = test::file_bytes(json);
    const auto at = js.find("\"instances\": ");
    ASSERT_NE(at, std::string::npos) << js;
    EXPECT_GT(std::stoul(js.substr(at + 13)), 0U) << js;
    EXPECT_FALSE(fs::exists(dir_ / "placed1.model.h5"));  // no learner, no model file
    // A scan whose instances do not make it smaller is coded directly, and instances that do
    // not pay for the alphabet stored with them are not kept: never larger than the file
    // without words.
    const fs::path d = dir_ / "placed_direct.r3d", e = dir_ / "placed_embedded.r3d";
    ASSERT_EQ(test::run_recur3d("compress --input " + scene.string() + " --out " + d.string()), 0);
    ASSERT_EQ(test::run_recur3d("compress --input " + scene.string() + " --alphabet " +
                                model.string() + " --out " + e.string()),
              0);
    EXPECT_LE(fs::file_size(e), fs::file_size(d));
    EXPECT_LE(fs::file_size(a), fs::file_size(d));

    const fs::path ply = dir_ / "placed_decoded.ply", m = dir_ / "placed_measure.json";
    ASSERT_EQ(test::run_recur3d("decompress " + a.string() + " --out " + ply.string()), 0);
    ASSERT_EQ(test::run_recur3d("measure --json --input " + scene.string() + " --decoded " +
                                    ply.string() + " --bytes " + std::to_string(fs::file_size(a)),
                                m),
              0);
    const std::string measured = test::file_bytes(m);
    const auto in = measured.find("\"inliers\": ");
    ASSERT_NE(in, std::string::npos) << measured;
    EXPECT_GE(std::stod(measured.substr(in + 11)), 0.95) << measured;

    const fs::path c = dir_ / "learner.r3d";
    ASSERT_EQ(
        test::run_recur3d("compress --input " + scene.string() + " --alphabet " + model.string() +
                          " --out " + c.string() + " --set codec.known_alphabet=learner"),
        0);
    EXPECT_EQ(
        test::run_recur3d("decompress " + c.string() + " --out " + (dir_ / "learner.ply").string()),
        0);
}

TEST_F(CompressCommand, KnownAlphabetLinkedByHash) {
    const fs::path scene = dir_ / "scene.h5";
    const fs::path model = dir_ / "words.h5";
    ASSERT_EQ(test::run_recur3d(
                  "learn --input " + scene.string() + " --out " + model.string() +
                  " --set learning.max_candidates=20 --set learning.candidates_per_round=5"),
              0);
    const fs::path x = dir_ / "linked.r3d", alphabet = dir_ / "shared.r3a";
    ASSERT_EQ(
        test::run_recur3d("compress --input " + scene.string() + " --alphabet " + model.string() +
                          " --link-alphabet " + alphabet.string() + " --out " + x.string()),
        0);
    const io::R3dFile f = io::read_r3d(x.string());
    EXPECT_EQ(f.alphabet.link, "shared.r3a");
    EXPECT_TRUE(f.alphabet.bytes.empty());
    EXPECT_EQ(io::read_r3a(alphabet.string()).hash, f.alphabet.hash);
    EXPECT_EQ(test::run_recur3d("decompress " + x.string() + " --out " + (dir_ / "l.ply").string()),
              0);
    fs::remove(alphabet);
    const fs::path log = dir_ / "nolink.txt";
    EXPECT_EQ(
        test::run_recur3d("decompress " + x.string() + " --out " + (dir_ / "m.ply").string(), log),
        1);
    EXPECT_NE(test::file_bytes(log).find("shared.r3a"), std::string::npos);
}

}  // namespace
}  // namespace recur3d
