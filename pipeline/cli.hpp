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

/// Options every subcommand shares: accepted before the subcommand name and after it, and
/// listed in each subcommand's --help (add_common_options).
struct GlobalOptions {
    int threads = 0;       ///< worker threads; 0 = all cores
    bool quiet = false;    ///< logs only: no progress line, warnings and errors only
    bool verbose = false;  ///< debug logs
    /// --max-memory: inputs whose declared or estimated size exceeds it are refused (e.g. "8G");
    /// empty = the machine's RAM. main passes it to io::set_memory_limit.
    std::string max_memory;
};

/// Adds --threads, --quiet and --verbose (bound to `global`) to `app`.
void add_common_options(CLI::App& app, GlobalOptions& global);

/// Shows the default of every option of `app` and its subcommands in --help ("=VALUE"), except
/// for required options, flags, empty values and options whose help text states its own default
/// ("default: ..."), which would otherwise show a placeholder (a seed of 0, say).
void show_defaults(CLI::App& app);

/// Options of the commands that take a config: --config FILE (repeatable, later files override
/// the keys they set) and --set key=value. Each takes exactly one value per occurrence, so
/// options and positional arguments may come in any order.
struct ConfigOptions {
    std::vector<std::string> config_paths;
    std::vector<std::string> overrides;
    /// Adds --config and --set to a subcommand.
    void add_to(CLI::App& command);
    /// Defaults, then each file in order, then each --set in order, then validate(); UsageError on
    /// failure. A value that fails validation is blamed on the layer (file or --set) that made
    /// the config invalid.
    PipelineConfig resolve() const;
    /// Whether any --config or --set was given.
    bool given() const { return !config_paths.empty() || !overrides.empty(); }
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
void register_view_command(CLI::App& app, const GlobalOptions& global, Action& action);

}  // namespace recur3d::pipeline
