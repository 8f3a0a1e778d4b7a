// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/cli.hpp"

namespace recur3d::pipeline {

void ConfigOptions::add_to(CLI::App& command) {
    command
        .add_option("--config,-c", config_paths,
                    "YAML config (keys not set keep their defaults); repeat to layer configs, "
                    "later files override the keys they set")
        ->check(CLI::ExistingFile);
    command.add_option("--set", overrides, "override one key, e.g. --set features.delta_m=0.25")
        ->type_name("KEY=VALUE");
}

PipelineConfig ConfigOptions::resolve() const {
    try {
        PipelineConfig config;
        std::string origin;
        for (const auto& path : config_paths) {
            config = load_config_file(path, config);
            if (!origin.empty()) origin += " + ";
            origin += path;
        }
        for (const auto& assignment : overrides) apply_override(config, assignment);
        validate(config, origin.empty() ? "the defaults" : origin);
        return config;
    } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
    }
}

}  // namespace recur3d::pipeline
