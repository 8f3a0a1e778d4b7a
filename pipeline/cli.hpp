// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/config.hpp"

namespace recur3d::pipeline {

/// A usage or config error: main exits 2 for these, 1 for everything else.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Options every subcommand shares (set on the top-level app, accepted after the subcommand).
struct GlobalOptions {
    int threads = 0;       ///< worker threads; 0 = all cores
    bool quiet = false;    ///< logs only: no progress line, warnings and errors only
    bool verbose = false;  ///< debug logs
    /// --max-memory: inputs whose declared or estimated size exceeds it are refused (e.g. "8G");
    /// empty = the machine's RAM. main passes it to io::set_memory_limit.
    std::string max_memory;
};

/// Options of the commands that take a config: --config FILE (repeatable, later files override
/// the keys they set) and --set key=value.
struct ConfigOptions {
    std::vector<std::string> config_paths;
    std::vector<std::string> overrides;
    /// Adds --config and --set to a subcommand.
    void add_to(CLI::App& command);
    /// Defaults, then each file in order, then each --set in order, then validate(); UsageError on
    /// failure.
    PipelineConfig resolve() const;
};

/// The action a parsed subcommand leaves behind; main runs it inside its error handling.
using Action = std::function<int()>;

/// Each registers its subcommands; the callback stores the action to run.
void register_data_commands(CLI::App& app, const GlobalOptions& global, Action& action);
void register_simulate_commands(CLI::App& app, const GlobalOptions& global, Action& action);
void register_model_commands(CLI::App& app, const GlobalOptions& global, Action& action);
void register_render_commands(CLI::App& app, const GlobalOptions& global, Action& action);
void register_features_commands(CLI::App& app, const GlobalOptions& global, Action& action);
void register_reproduce_command(CLI::App& app, const GlobalOptions& global, Action& action);
void register_sweep_command(CLI::App& app, const GlobalOptions& global, Action& action);
void register_compress_commands(CLI::App& app, const GlobalOptions& global, Action& action);

}  // namespace recur3d::pipeline
