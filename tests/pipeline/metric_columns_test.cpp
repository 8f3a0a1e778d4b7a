// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The report columns: one definition, formats that keep the model file's numbers exactly.
#include "pipeline/metric_columns.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <set>

#include "pipeline/config.hpp"
#include "pipeline/evaluation.hpp"

namespace recur3d::pipeline {
namespace {

TEST(MetricColumns, KeysAreUniqueAndLookedUpByKey) {
    std::set<std::string_view> keys;
    for (const MetricColumn& c : kMetricColumns) {
        EXPECT_TRUE(keys.insert(c.key).second) << c.key;
        EXPECT_FALSE(c.header.empty()) << c.key;
        EXPECT_EQ(&metric_column(c.key), &c);
    }
    EXPECT_THROW(metric_column("no_such_metric"), std::logic_error);
}

// CSV reals read back to the same double, bit for bit.
TEST(MetricColumns, CsvTextRoundTripsEveryDouble) {
    for (const double x : {0.1, 1.0 / 3.0, 0.32665452337583484, 54936.44023494202, 1e-300,
                           std::numeric_limits<double>::max(), -26297.051146716145, 0.0}) {
        const std::string text = csv_text(MetricValue{x});
        EXPECT_EQ(std::strtod(text.c_str(), nullptr), x) << text;
    }
    EXPECT_EQ(csv_text(MetricValue{std::uint64_t{18446744073709551615ULL}}),
              "18446744073709551615");
    EXPECT_EQ(csv_text(MetricValue{std::string("learn")}), "learn");
}

TEST(MetricColumns, MarkdownFormatsByColumn) {
    EXPECT_EQ(md_text(metric_column("alphabet_size"), MetricValue{std::uint64_t{1234}}), "1234");
    EXPECT_EQ(md_text(metric_column("instances"), MetricValue{std::uint64_t{1234567}}),
              "1,234,567");
    EXPECT_EQ(md_text(metric_column("compression_rate"), MetricValue{0.355}), "35.5 %");
    EXPECT_EQ(md_text(metric_column("delta_m"), MetricValue{0.1}), "0.10 m");
    EXPECT_EQ(md_text(metric_column("bic"), MetricValue{848799.0485}), "848799");
    EXPECT_EQ(md_text(metric_column("runtime_s"), MetricValue{245.0}), "4m05s");
    EXPECT_EQ(md_text(metric_column("runtime_s"), MetricValue{std::string("7 min")}), "7 min");
}

TEST(MetricColumns, RowsQuoteFieldsAndKeepEmptyCellsNarrow) {
    EXPECT_EQ(csv_row({"a", "b,c", "", "say \"x\""}), "a,\"b,c\",,\"say \"\"x\"\"\"\n");
    EXPECT_EQ(md_row({"a", "", "b"}), "| a | | b |\n");
    EXPECT_EQ(md_header({"", "x", "y"}), "| | x | y |\n|---|---|---|\n");
}

// k follows the criterion of the config stored in the model file (Eq. 5, plus 7 per instance
// for mdl).
TEST(MetricColumns, ParameterCountComesFromTheFilesCriterion) {
    io::ModelFile f;
    f.metrics.word_points = 10;
    f.metrics.instances = 4;
    f.config_yaml = to_yaml(PipelineConfig{});
    EXPECT_EQ(RunNumbers::of_file(f).k, 30u);
    PipelineConfig mdl;
    mdl.likelihood.criterion = Criterion::kMdl;
    f.config_yaml = to_yaml(mdl);
    EXPECT_EQ(RunNumbers::of_file(f).k, 30u + 28u);
}

// evaluate --json keeps the keys documented in docs/formats.md, in that order.
TEST(MetricColumns, EvaluateJsonHasTheDocumentedKeysInOrder) {
    io::ModelFile f;
    f.timings_s = {{"learning", 2.5}, {"total", 3.0}};
    Evaluation e;
    e.metrics.compression_rate = 0.25;
    e.bic.k = 12;
    e.seconds = 0.5;
    const std::string json = metrics_json(f, e);
    std::size_t at = 0;
    for (const char* key : {"alphabet_size",
                            "instances",
                            "word_points",
                            "data_points",
                            "sparse_data_points",
                            "reconstruction_points",
                            "model_bytes",
                            "original_bytes",
                            "compression_rate",
                            "gzip_rate",
                            "inliers",
                            "outliers",
                            "inliers_2sigma",
                            "outliers_2sigma",
                            "ceiling_inliers",
                            "ceiling_inliers_2sigma",
                            "bic",
                            "log_likelihood",
                            "k",
                            "epsilon_m",
                            "delta_m",
                            "runtime_s",
                            "timings_s",
                            "evaluate_s"}) {
        std::string quoted = "\"";
        quoted += key;
        quoted += "\": ";
        const std::size_t next = json.find(quoted, at);
        ASSERT_NE(next, std::string::npos) << key << " missing or out of order in " << json;
        at = next;
    }
    EXPECT_NE(json.find("\"compression_rate\": 0.25,"), std::string::npos) << json;
    EXPECT_NE(json.find("\"k\": 12,"), std::string::npos) << json;
    EXPECT_NE(json.find("\"runtime_s\": 3, \"timings_s\": {\"learning\": 2.5, \"total\": 3}"),
              std::string::npos)
        << json;
    EXPECT_EQ(json.find("rounds"), std::string::npos);
}

}  // namespace
}  // namespace recur3d::pipeline
