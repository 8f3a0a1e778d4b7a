// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// End to end: `recur3d reproduce` on a tiny plan writes every row, plot and picture, and its
// table holds exactly the numbers of the model files it wrote.
#include "pipeline/reproduce.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "io/model_file.hpp"
#include "pipeline/metric_columns.hpp"
#include "pipeline/view_command.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d {
namespace {

namespace fs = std::filesystem;

const fs::path kPlan = fs::path(RECUR3D_SOURCE_DIR) / "tests" / "data" / "reproduce_tiny.yaml";

bool is_png(const fs::path& p) {
    const std::string b = test::file_bytes(p);
    return b.size() > 100 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(Reproduce, TinyPlanWritesEveryRowPlotAndPictureWithTheModelFilesNumbers) {
    const fs::path out = test::fresh_temp_dir("recur3d_reproduce_");
    ASSERT_EQ(
        test::run_recur3d("reproduce --quiet --plan " + kPlan.string() + " --out " + out.string(),
                          out / "log.txt"),
        0)
        << test::file_bytes(out / "log.txt");

    const auto rows = test::read_csv(out / "table1.csv");
    ASSERT_EQ(rows.size(), 4u);  // header + tiny + tiny_rebuild + absent
    const auto& h = rows[0];
    for (const auto& row : rows) ASSERT_EQ(row.size(), h.size());
    auto cell = [&](std::size_t r, const std::string& name) {
        const int c = test::column(h, name);
        EXPECT_GE(c, 0) << name;
        return c < 0 ? std::string() : rows[r][static_cast<std::size_t>(c)];
    };
    EXPECT_EQ(cell(1, "name"), "tiny");
    EXPECT_EQ(cell(1, "status"), "done");
    EXPECT_EQ(cell(1, "command"), "learn");
    EXPECT_EQ(cell(2, "name"), "tiny_rebuild");
    EXPECT_EQ(cell(2, "command"), "encode");
    EXPECT_EQ(cell(3, "name"), "absent");
    EXPECT_EQ(cell(3, "status"), "skipped");
    EXPECT_EQ(cell(1, "paper_instances"), "6337");  // DESIGN.md's Table I row

    for (std::size_t r = 1; r <= 2; ++r) {
        const std::string name = cell(r, "name");
        const io::ModelFile f = io::read_model_file((out / (name + "_model.h5")).string());
        const Metrics& m = f.metrics;
        auto number = [&](const std::string& col) {
            return std::strtod(cell(r, col).c_str(), nullptr);
        };
        // Shortest round-trip text: equal, not merely close.
        EXPECT_EQ(number("alphabet_size"), static_cast<double>(m.alphabet_size)) << name;
        EXPECT_EQ(number("instances"), static_cast<double>(m.instances)) << name;
        EXPECT_EQ(number("points"), static_cast<double>(m.data_points)) << name;
        EXPECT_EQ(number("delta_m"), f.alphabet.delta_m) << name;
        EXPECT_EQ(number("compression_rate"), m.compression_rate) << name;
        EXPECT_EQ(number("gzip_rate"), m.gzip_rate) << name;
        EXPECT_EQ(number("inliers"), m.at_sigma.inlier_rate) << name;
        EXPECT_EQ(number("outliers"), m.at_sigma.outlier_rate) << name;
        EXPECT_EQ(number("inliers_2sigma"), m.at_2sigma.inlier_rate) << name;
        EXPECT_EQ(number("outliers_2sigma"), m.at_2sigma.outlier_rate) << name;
        EXPECT_EQ(number("bic"), f.bic) << name;
        EXPECT_EQ(number("runtime_s"), pipeline::model_runtime_s(f)) << name;
        EXPECT_GT(m.instances, 0u) << name;

        for (const char* suffix : {"_recon.png", "_original.png", "_words.png"})
            EXPECT_TRUE(is_png(out / (name + suffix))) << name << suffix;
        EXPECT_TRUE(is_png(out / "plots" / (name + "_bic.png"))) << name;
        EXPECT_TRUE(is_png(out / "plots" / (name + "_instances.png"))) << name;
        EXPECT_GT(fs::file_size(out / (name + "_recon.ply")), 100u) << name;
        if (pipeline::view_template_available()) {  // the page of `recur3d view`
            EXPECT_NE(test::file_bytes(out / (name + "_view.html")).find("recur3d-meta"),
                      std::string::npos)
                << name;
        }
    }
    // index.html links the tables and each experiment's page, and names the skipped one.
    const std::string index = test::file_bytes(out / "index.html");
    EXPECT_NE(index.find("href=\"table1.md\""), std::string::npos);
    EXPECT_NE(index.find("href=\"plots/tiny_bic.png\""), std::string::npos);
    EXPECT_NE(index.find("skipped: real data not found"), std::string::npos);
    if (pipeline::view_template_available()) {
        EXPECT_NE(index.find("href=\"tiny_rebuild_view.html\""), std::string::npos);
    }
    // The rebuild used the learned alphabet, word for word.
    const io::ModelFile learned = io::read_model_file((out / "tiny_model.h5").string());
    const io::ModelFile rebuilt = io::read_model_file((out / "tiny_rebuild_model.h5").string());
    ASSERT_EQ(rebuilt.alphabet.words.size(), learned.alphabet.words.size());
    for (std::size_t w = 0; w < learned.alphabet.words.size(); ++w)
        EXPECT_EQ(rebuilt.alphabet.words[w].points, learned.alphabet.words[w].points);

    const std::string table = test::file_bytes(out / "table1.md");
    EXPECT_NE(table.find("| tiny |"), std::string::npos);
    EXPECT_NE(table.find("skipped: real data not found"), std::string::npos);
    EXPECT_NE(table.find("commit: "), std::string::npos);
    const std::string rebuild = test::file_bytes(out / "rebuild.md");
    EXPECT_NE(rebuild.find("| tiny_rebuild | tiny |"), std::string::npos);
    EXPECT_NE(rebuild.find("5,263"), std::string::npos);

    // Run again: finished experiments are reused, their model files untouched.
    const std::string before = test::file_bytes(out / "tiny_model.h5");
    ASSERT_EQ(test::run_recur3d("reproduce --quiet --no-plots --plan " + kPlan.string() +
                                " --out " + out.string()),
              0);
    const auto again = test::read_csv(out / "table1.csv");
    ASSERT_EQ(again.size(), 4u);
    EXPECT_EQ(again[1][static_cast<std::size_t>(test::column(again[0], "status"))], "reused");
    EXPECT_EQ(test::file_bytes(out / "tiny_model.h5"), before);
    fs::remove_all(out);
}

TEST(Reproduce, QuickAppliesThePlansReducedBudget) {
    const fs::path out = test::fresh_temp_dir("recur3d_reproduce_");
    ASSERT_EQ(test::run_recur3d("reproduce --quiet --quick --no-plots --plan " + kPlan.string() +
                                " --out " + out.string()),
              0);
    const io::ModelFile f = io::read_model_file((out / "tiny_model.h5").string());
    ASSERT_FALSE(f.history.empty());
    EXPECT_EQ(f.history.back().candidates_done, 20u);  // quick: learning.max_candidates=20
    EXPECT_NE(test::file_bytes(out / "table1.md").find("QUICK"), std::string::npos);
    fs::remove_all(out);
}

TEST(Reproduce, BadPlansAreRefusedNamingTheFileAndEntry) {
    const fs::path dir = test::fresh_temp_dir("recur3d_reproduce_");
    auto error = [&](const std::string& yaml) {
        test::write_bytes(dir / "plan.yaml", yaml);
        return test::error_of([&] { pipeline::load_plan(dir / "plan.yaml"); });
    };
    EXPECT_NE(error("experiments:\n  - {name: a, input: 'preset:tiny', colour: red}\n")
                  .find("experiment a: unknown key 'colour'"),
              std::string::npos);
    EXPECT_NE(error("experiments:\n  - {name: b, input: 'preset:tiny', alphabet_from: a}\n")
                  .find("names no earlier experiment"),
              std::string::npos);
    EXPECT_NE(error("experiments:\n  - {name: a, input: 'preset:tiny'}\n  - {name: a, input: "
                    "'preset:tiny'}\n")
                  .find("name used twice"),
              std::string::npos);
    EXPECT_NE(error("experiments: []\n").find("plan.yaml"), std::string::npos);
    EXPECT_NE(error("experiments:\n  - {name: a, input: 'preset:tiny', paper: table9}\n")
                  .find("paper 'table9'"),
              std::string::npos);
    // And the command exits non-zero, writing nothing.
    const fs::path out = dir / "out";
    EXPECT_NE(test::run_recur3d("reproduce --plan " + (dir / "plan.yaml").string() + " --out " +
                                out.string()),
              0);
    EXPECT_FALSE(fs::exists(out / "table1.csv"));
    fs::remove_all(dir);
}

}  // namespace
}  // namespace recur3d
