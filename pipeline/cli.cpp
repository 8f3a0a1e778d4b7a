// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/cli.hpp"

namespace recur3d::pipeline {

void ConfigOptions::add_to(CLI::App& command) {
    command.add_option("--config,-c", config_path, "YAML config (keys not set keep their defaults)")
        ->check(CLI::ExistingFile);
    command.add_option("--set", overrides, "override one key, e.g. --set features.delta_m=0.25")
        ->type_name("KEY=VALUE");
}

PipelineConfig ConfigOptions::resolve() const {
    try {
        PipelineConfig config = config_path.empty() ? PipelineConfig{} : load_config_file(config_path);
        for (const auto& assignment : overrides) apply_override(config, assignment);
        validate(config, config_path.empty() ? "the defaults" : config_path);
        return config;
    } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
    }
}

}  // namespace recur3d::pipeline
