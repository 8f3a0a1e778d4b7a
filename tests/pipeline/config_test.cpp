// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace recur3d::pipeline {
namespace {

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(Config, DefaultYamlEqualsStructDefaults) {
    const std::string path = std::string(RECUR3D_SOURCE_DIR) + "/configs/default.yaml";
    const PipelineConfig parsed = load_config_file(path);
    EXPECT_EQ(flatten(parsed), flatten(PipelineConfig{}));
    // And default.yaml lists every key: parse_config of the file alone must not rely on defaults.
    std::size_t keys_in_file = 0;
    std::istringstream lines(read_text(path));
    for (std::string line; std::getline(lines, line);) {
        const auto colon = line.find(':');
        if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
        if (colon + 1 < line.size()) ++keys_in_file;  // "key: value", not "section:"
    }
    EXPECT_EQ(keys_in_file, flatten(PipelineConfig{}).size());
}

TEST(Config, YamlRoundTrip) {
    PipelineConfig c;
    c.seed = 42;
    c.input.min_range_m = 0.5;
    c.input.format = "pcd";
    const PipelineConfig back = parse_config(to_yaml(c), "round trip");
    EXPECT_EQ(flatten(back), flatten(c));
}

TEST(Config, OverridesOnlyGivenKeys) {
    const PipelineConfig c = parse_config("input:\n  min_range_m: 0.5\n", "test");
    EXPECT_DOUBLE_EQ(c.input.min_range_m, 0.5);
    EXPECT_EQ(c.seed, PipelineConfig{}.seed);
    EXPECT_TRUE(c.input.drop_duplicates);
}

TEST(Config, RejectsUnknownKeyNamingIt) {
    try {
        parse_config("input:\n  min_rnage_m: 0.5\n", "exp.yaml");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "unknown config key 'input.min_rnage_m' in exp.yaml");
    }
}

TEST(Config, RejectsBadTypeNamingKeyAndValue) {
    try {
        parse_config("seed: -3\n", "exp.yaml");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(),
                     "config key 'seed' in exp.yaml: expected a non-negative integer, found '-3'");
    }
    EXPECT_THROW(parse_config("input:\n  min_range_m: abc\n", "x"), std::runtime_error);
    EXPECT_THROW(parse_config("input: 3\n", "x"), std::runtime_error);
}

TEST(Config, SetOverride) {
    PipelineConfig c;
    apply_override(c, "input.max_range_m=32.7");
    apply_override(c, "seed=7");
    EXPECT_DOUBLE_EQ(c.input.max_range_m, 32.7);
    EXPECT_EQ(c.seed, 7u);
    EXPECT_THROW(apply_override(c, "input.nope=1"), std::runtime_error);
    EXPECT_THROW(apply_override(c, "novalue"), std::runtime_error);
}

TEST(Config, ValidateNamesTheKey) {
    PipelineConfig c;
    c.input.min_range_m = -1.0;
    try {
        validate(c, "exp.yaml");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "invalid config in exp.yaml: input.min_range_m must be >= 0");
    }
}

}  // namespace
}  // namespace recur3d::pipeline
