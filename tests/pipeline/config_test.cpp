// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/cli.hpp"

namespace recur3d::pipeline {
namespace {

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// --config repeated: files apply in order over the defaults, each overriding only the keys it
// sets, then --set; an error names the files.
TEST(Config, LayeredConfigFilesOverrideInOrder) {
    const std::string dir = std::string(RECUR3D_SOURCE_DIR) + "/configs/";
    ConfigOptions o;
    o.config_paths = {dir + "paper_single_scene.yaml", dir + "option_fit.yaml"};
    o.overrides = {"refinement.iterations=3"};
    const PipelineConfig c = o.resolve();
    EXPECT_EQ(c.learning.max_candidates, 500u);        // first file (and the default)
    EXPECT_EQ(c.learning.candidates_per_round, 1u);    // first file
    EXPECT_EQ(c.learning.min_candidate_support, 20u);  // second file, same section
    EXPECT_EQ(c.refinement.iterations, 3u);            // --set last
    EXPECT_DOUBLE_EQ(c.features.delta_m, 0.10);

    const auto bad = std::filesystem::temp_directory_path() / "recur3d_layered_bad.yaml";
    std::ofstream(bad) << "refinement:\n  iterations: -1\n";
    ConfigOptions wrong;
    wrong.config_paths = {dir + "option_fit.yaml", bad.string()};
    try {
        (void)wrong.resolve();
        FAIL() << "a negative iteration count was accepted";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("recur3d_layered_bad.yaml"), std::string::npos)
            << e.what();
    }
    std::filesystem::remove(bad);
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
    c.input.format = io::InputFormat::kPcd;
    const PipelineConfig back = parse_config(to_yaml(c), "round trip");
    EXPECT_EQ(flatten(back), flatten(c));
}

// Enum-like options are parsed once, at config time, and written back as the same strings.
TEST(Config, EnumOptionsParseByNameAndWriteTheSameText) {
    const PipelineConfig c = parse_config(
        "input:\n  format: kitti\n  pose: frames\nfeatures:\n  descriptor:\n    "
        "frame_fallback: world_x\n    patch_sampling: interpolated\nlikelihood:\n  "
        "sigma_alpha: mean\n  criterion: mdl\n",
        "exp.yaml");
    EXPECT_EQ(c.input.format, io::InputFormat::kKitti);
    EXPECT_EQ(c.input.pose, io::PoseSource::kFrames);
    EXPECT_EQ(c.features.descriptor.frame_fallback, FrameFallback::kWorldX);
    EXPECT_EQ(c.features.descriptor.patch_sampling, PatchSampling::kInterpolated);
    EXPECT_EQ(c.likelihood.sigma_alpha, SigmaAlpha::kMean);
    EXPECT_EQ(c.likelihood.criterion, Criterion::kMdl);
    const std::string yaml = to_yaml(c);
    for (const char* line :
         {"  format: \"kitti\"\n", "  pose: \"frames\"\n", "    frame_fallback: \"world_x\"\n",
          "    patch_sampling: \"interpolated\"\n", "  sigma_alpha: \"mean\"\n",
          "  criterion: \"mdl\"\n"})
        EXPECT_NE(yaml.find(line), std::string::npos) << line;
    const auto flat = flatten(c);
    EXPECT_NE(std::find(flat.begin(), flat.end(),
                        std::pair<std::string, std::string>("likelihood.criterion", "mdl")),
              flat.end());
}

TEST(Config, UnknownEnumNameListsTheValidOnesWithKeyAndFile) {
    auto error = [](const std::string& yaml) {
        try {
            parse_config(yaml, "exp.yaml");
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no exception");
    };
    EXPECT_EQ(
        error("likelihood:\n  criterion: aic\n"),
        "config key 'likelihood.criterion' in exp.yaml: expected bic, mdl or bytes, found 'aic'");
    EXPECT_EQ(error("likelihood:\n  sigma_alpha: widest\n"),
              "config key 'likelihood.sigma_alpha' in exp.yaml: expected coarser, finer or mean, "
              "found 'widest'");
    EXPECT_EQ(error("input:\n  format: e57\n"),
              "config key 'input.format' in exp.yaml: expected auto, pcd, ply, xyz, kitti, 3dtk, "
              "h5, manifest or las, found 'e57'");
    // Names are exact: no case folding.
    EXPECT_EQ(error("input:\n  pose: Frames\n"),
              "config key 'input.pose' in exp.yaml: expected pose or frames, found 'Frames'");
    PipelineConfig c;
    EXPECT_THROW(apply_override(c, "features.descriptor.patch_sampling=nearest"),
                 std::runtime_error);
}

// run.* and render.* change no number: checkpoints and finished runs are matched without them.
TEST(Config, ResultSettingsLeaveOutRunAndRender) {
    PipelineConfig a, b;
    b.run.checkpoint_every = 3;
    b.run.scans_in_flight = 1;
    b.render.background = 0;
    EXPECT_NE(to_yaml(a), to_yaml(b));
    EXPECT_TRUE(same_result_settings(a, b));
    b.likelihood.lambda = 2.0;
    EXPECT_FALSE(same_result_settings(a, b));
    const std::string result = result_yaml(a);
    EXPECT_EQ(result.find("\nrun:"), std::string::npos);
    EXPECT_EQ(result.find("\nrender:"), std::string::npos);
    // The full text is the result text with the two sections appended.
    const std::string full = to_yaml(a);
    EXPECT_EQ(full.compare(0, result.size() - 1, result, 0, result.size() - 1), 0);
    EXPECT_NE(full.find("\nrun:\n  scans_in_flight: 4\n  checkpoint_every: 25\nrender:\n"),
              std::string::npos);
}

TEST(Config, RunAndRenderSectionsAreSetAndValidated) {
    PipelineConfig c;
    apply_override(c, "run.scans_in_flight=2");
    apply_override(c, "render.depth_fade=0.5");
    EXPECT_EQ(c.run.scans_in_flight, 2u);
    EXPECT_DOUBLE_EQ(c.render.depth_fade, 0.5);
    c.run.scans_in_flight = 0;
    try {
        validate(c, "exp.yaml");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "invalid config in exp.yaml: run.scans_in_flight must be >= 1");
    }
    c = PipelineConfig{};
    c.render.background = 300;
    EXPECT_THROW(validate(c, "exp.yaml"), std::runtime_error);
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
