// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/cli.hpp"

#include <optional>

namespace recur3d::pipeline {
namespace {

// CLI11's NonNegativeNumber prints its upper bound, DBL_MAX, as 309 digits.
std::string check_thread_count(std::string& text) {
    try {
        std::size_t used = 0;
        const long n = std::stol(text, &used);
        if (used == text.size() && n >= 0 && n <= 65536) return "";
    } catch (const std::exception&) {
    }
    return "'" + text + "' is not a thread count: use 0 (all cores) or a positive number";
}

// Whether `config` passes validate(); the message if not.
std::optional<std::string> validation_error(const PipelineConfig& config,
                                            const std::string& origin) {
    try {
        validate(config, origin);
        return std::nullopt;
    } catch (const std::runtime_error& e) {
        return std::string(e.what());
    }
}

}  // namespace

void ConfigOptions::add_to(CLI::App& command) {
    // allow_extra_args(false): one value per --config/--set, so `--config C FILE` leaves FILE
    // to the positional arguments (a vector option would otherwise take both).
    command
        .add_option("--config,-c", config_paths,
                    "YAML config (keys not set keep their defaults); repeat to layer configs, "
                    "later files override the keys they set")
        ->allow_extra_args(false)
        ->check(CLI::ExistingFile);
    command
        .add_option("--set", overrides,
                    "override one key, e.g. --set features.delta_m=0.25 (repeatable; applied "
                    "after the --config files)")
        ->allow_extra_args(false)
        ->type_name("KEY=VALUE");
}

PipelineConfig ConfigOptions::resolve() const {
    try {
        // Every layer is validated as it is applied, so that an invalid value is blamed on the
        // layer that made it (a --set, not the config file under it). A layer may still repair
        // what an earlier one broke: only the final config has to be valid, and its first
        // problem is blamed on the layer that introduced that problem.
        PipelineConfig config;
        std::string problem;                  // the current config's first problem, "" if valid
        std::string blamed = "the defaults";  // the layer that introduced it
        const auto layer = [&](const std::string& origin) {
            const auto error = validation_error(config, "");
            const std::string now = error ? *error : "";
            if (now != problem) blamed = origin;
            problem = now;
        };
        for (const auto& path : config_paths) {
            config = load_config_file(path, config);
            layer(path);
        }
        for (const auto& assignment : overrides) {
            apply_override(config, assignment);
            layer("--set " + assignment);
        }
        validate(config, blamed);
        return config;
    } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
    }
}

void add_common_options(CLI::App& app, GlobalOptions& global) {
    app.add_option("--threads,-j", global.threads, "worker threads (0 = all cores)")
        ->check(CLI::Validator(check_thread_count, ""))
        ->capture_default_str();
    auto* quiet =
        app.add_flag("--quiet,-q", global.quiet, "warnings and errors only, no progress line");
    app.add_flag("--verbose,-v", global.verbose, "debug logs")->excludes(quiet);
    app.add_option("--max-memory", global.max_memory,
                   "refuse inputs that declare or need more memory than this, e.g. 8G, 512M "
                   "(default: the machine's RAM)")
        ->type_name("SIZE");
}

void show_defaults(CLI::App& app) {
    for (CLI::Option* opt : app.get_options()) {
        if (opt->get_required() || opt->get_expected_min() == 0 || opt->get_positional()) continue;
        if (opt->get_description().find("default") != std::string::npos) continue;
        if (!opt->get_default_str().empty()) continue;
        opt->capture_default_str();
        const std::string& d = opt->get_default_str();
        if (d == "[]" || d == "\"\"") opt->default_str("");
    }
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) show_defaults(*sub);
}

}  // namespace recur3d::pipeline
