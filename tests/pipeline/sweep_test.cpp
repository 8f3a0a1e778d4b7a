// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `recur3d sweep`: the grid, restarts that skip finished points, shards merged equal to the
// unsharded sweep, and checkpoints that are refused rather than overwritten.
#include "pipeline/sweep.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/model_file.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

const fs::path kSweep = fs::path(RECUR3D_SOURCE_DIR) / "tests" / "data" / "sweep_tiny.yaml";

int sweep(const std::string& args, const fs::path& log = {}) {
    return test::run_recur3d("sweep --quiet --no-plots --config " + kSweep.string() + " " + args,
                             log);
}

// The table without the columns that are measured times (they differ between runs).
std::vector<std::vector<std::string>> without_times(std::vector<std::vector<std::string>> rows) {
    const int c = test::column(rows.at(0), "runtime_s");
    for (auto& r : rows) r.erase(r.begin() + c);
    return rows;
}

TEST(Sweep, GridIsTheProductWithTheFirstKeySlowest) {
    const pipeline::Sweep s = pipeline::load_sweep(kSweep);
    ASSERT_EQ(s.points.size(), 4u);
    ASSERT_EQ(s.keys, (std::vector<std::string>{"features.delta_m", "likelihood.lambda"}));
    EXPECT_EQ(s.points[1].name, "p001");
    EXPECT_EQ(s.points[1].values[0].second, "0.08");
    EXPECT_EQ(s.points[1].values[1].second, "2");
    EXPECT_DOUBLE_EQ(s.points[2].config.features.delta_m, 0.12);
    EXPECT_DOUBLE_EQ(s.points[2].config.likelihood.lambda, 1.0);
    for (const auto& p : s.points) EXPECT_EQ(p.config.learning.max_candidates, 12u);
}

TEST(Sweep, ShardsAndBadFilesAreChecked) {
    EXPECT_EQ(pipeline::parse_shard("1/4").index, 1u);
    EXPECT_EQ(pipeline::parse_shard("1/4").count, 4u);
    for (const char* bad : {"4/4", "1", "a/2", "1/0", "1/2x", "-1/2"})
        EXPECT_THROW(pipeline::parse_shard(bad), std::invalid_argument) << bad;
    const fs::path dir = test::fresh_temp_dir("recur3d_sweep_");
    auto error = [&](const std::string& yaml) {
        test::write_bytes(dir / "s.yaml", yaml);
        return test::error_of([&] { pipeline::load_sweep(dir / "s.yaml"); });
    };
    EXPECT_NE(error("input: preset:tiny\ngrid: {features.delta_m: [0.1]}\ncolour: red\n")
                  .find("unknown key 'colour'"),
              std::string::npos);
    EXPECT_NE(error("input: preset:tiny\ngrid: {features.no_such_key: [1]}\n").find("no_such_key"),
              std::string::npos);
    EXPECT_NE(error("input: preset:tiny\ngrid: {features.delta_m: [-1]}\n").find("delta_m"),
              std::string::npos);
    EXPECT_NE(error("input: preset:tiny\n").find("grid"), std::string::npos);
    fs::remove_all(dir);
}

TEST(Sweep, RestartSkipsFinishedPointsAndShardsMergeToTheSameTable) {
    const fs::path root = test::fresh_temp_dir("recur3d_sweep_");
    const fs::path full = root / "full";
    ASSERT_EQ(sweep("--out " + full.string(), root / "full.log"), 0)
        << test::file_bytes(root / "full.log");
    const auto table = test::read_csv(full / "sweep.csv");
    ASSERT_EQ(table.size(), 5u);
    const int status = test::column(table[0], "status");
    for (std::size_t r = 1; r < table.size(); ++r) {
        ASSERT_EQ(table[r].size(), table[0].size());
        EXPECT_EQ(table[r][static_cast<std::size_t>(status)], "done");
    }
    // The table holds the model files' numbers exactly.
    const io::ModelFile p2 = io::read_model_file((full / "points" / "p002_model.h5").string());
    EXPECT_EQ(
        std::stod(table[3][static_cast<std::size_t>(test::column(table[0], "compression_rate"))]),
        p2.metrics.compression_rate);
    EXPECT_EQ(std::stoul(table[3][static_cast<std::size_t>(test::column(table[0], "instances"))]),
              p2.metrics.instances);
    EXPECT_TRUE(fs::exists(full / "sweep.md"));
    EXPECT_NE(test::file_bytes(full / "sweep.log").find("sweep: 4/4 points done"),
              std::string::npos);

    // Restart after one point's model file is lost: only that point runs again.
    const std::string p0 = test::file_bytes(full / "points" / "p000_model.h5");
    const auto p0_time = fs::last_write_time(full / "points" / "p000_model.h5");
    fs::remove(full / "points" / "p001_model.h5");
    ASSERT_EQ(sweep("--out " + full.string()), 0);
    EXPECT_EQ(fs::last_write_time(full / "points" / "p000_model.h5"), p0_time);
    EXPECT_EQ(test::file_bytes(full / "points" / "p000_model.h5"), p0);
    ASSERT_TRUE(fs::exists(full / "points" / "p001_model.h5"));
    const std::string log = test::file_bytes(full / "sweep.log");
    std::size_t skipped = 0;
    for (std::size_t at = 0; (at = log.find("finished earlier", at)) != std::string::npos; ++at)
        ++skipped;
    EXPECT_EQ(skipped, 3u);
    EXPECT_EQ(without_times(test::read_csv(full / "sweep.csv")), without_times(table));

    // Two shards on two "machines" (folders), merged: the same table and the same alphabets.
    const fs::path a = root / "shard_a", b = root / "shard_b";
    ASSERT_EQ(sweep("--shard 0/2 --out " + a.string()), 0);
    ASSERT_EQ(sweep("--shard 1/2 --out " + b.string()), 0);
    EXPECT_FALSE(fs::exists(a / "sweep.csv"));  // a shard alone writes no table
    EXPECT_TRUE(fs::exists(a / "points" / "p002_model.h5"));
    EXPECT_FALSE(fs::exists(a / "points" / "p001_model.h5"));
    // Merging without the other shard marks its points missing and exits 1.
    EXPECT_EQ(sweep("--merge --out " + a.string()), 1);
    ASSERT_EQ(sweep("--merge --out " + a.string() + " --from " + b.string()), 0);
    EXPECT_EQ(without_times(test::read_csv(a / "sweep.csv")), without_times(table));
    for (const char* p : {"p000", "p001", "p002", "p003"}) {
        const fs::path shard_dir = (std::string(p) == "p001" || std::string(p) == "p003") ? b : a;
        const io::ModelFile x =
            io::read_model_file((full / "points" / (std::string(p) + "_model.h5")).string());
        const io::ModelFile y =
            io::read_model_file((shard_dir / "points" / (std::string(p) + "_model.h5")).string());
        ASSERT_EQ(x.alphabet.words.size(), y.alphabet.words.size()) << p;
        for (std::size_t w = 0; w < x.alphabet.words.size(); ++w)
            EXPECT_EQ(x.alphabet.words[w].points, y.alphabet.words[w].points) << p;
        EXPECT_EQ(x.accepted_features, y.accepted_features) << p;
    }
    fs::remove_all(root);
}

TEST(Sweep, ACorruptCheckpointIsRefusedAndKept) {
    const fs::path out = test::fresh_temp_dir("recur3d_sweep_");
    fs::create_directories(out / "points");
    const fs::path ckpt = out / "points" / "p000_model.h5.ckpt";
    test::write_bytes(ckpt, "not a checkpoint");
    EXPECT_NE(sweep("--out " + out.string(), out / "log.txt"), 0);
    EXPECT_NE(test::file_bytes(out / "log.txt").find("p000_model.h5.ckpt"), std::string::npos)
        << test::file_bytes(out / "log.txt");
    EXPECT_EQ(test::file_bytes(ckpt), "not a checkpoint");
    EXPECT_FALSE(fs::exists(out / "points" / "p000_model.h5"));
    fs::remove_all(out);
}

}  // namespace
}  // namespace recur3d
