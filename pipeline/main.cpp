// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "pipeline/cli.hpp"
#include "pipeline/learning_session.hpp"

int main(int argc, char** argv) {
    using namespace recur3d::pipeline;
    CLI::App app{"recur3d: compact models of 3D laser range data (Ruhnke et al., IROS 2010)"};
    app.require_subcommand(1);
    app.fallthrough();  // global flags are also accepted after the subcommand name
    GlobalOptions global;
    add_common_options(app, global);
    app.set_version_flag("--version", std::string("recur3d ") + RECUR3D_VERSION_STRING);

    Action action;
    register_data_commands(app, global, action);
    register_simulate_commands(app, global, action);
    register_model_commands(app, global, action);
    register_render_commands(app, global, action);
    register_features_commands(app, global, action);
    register_reproduce_command(app, global, action);
    register_sweep_command(app, global, action);
    register_compress_commands(app, global, action);
    register_view_command(app, global, action);
    // Each subcommand also takes the common options itself, so its --help lists them.
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        add_common_options(*sub, global);
    show_defaults(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }

    auto logger = spdlog::stderr_color_mt("recur3d");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    spdlog::set_level(global.quiet ? spdlog::level::warn
                                   : (global.verbose ? spdlog::level::debug : spdlog::level::info));

    // The only place that limits the thread count of the whole process (STYLE.md).
    const int threads = global.threads > 0 ? global.threads : tbb::info::default_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    try {
        return action ? action() : 2;
    } catch (const Interrupted& e) {
        spdlog::warn("{}", e.what());
        return 128 + g_interrupt_signal.load();
    } catch (const UsageError& e) {
        spdlog::error("{}", e.what());
        return 2;
    } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 1;
    }
}
