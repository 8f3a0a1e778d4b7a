// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>

#include "io/memory_limit.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/learning_session.hpp"
#include "pipeline/mpi.hpp"

namespace {

// The size of the last allocation that failed, recorded by the operator new below, so the error
// can say what was asked for (0 = none recorded).
std::atomic<std::size_t> g_failed_allocation{0};

std::string failed_allocation_text() {
    const std::size_t n = g_failed_allocation.load();
    if (n == 0) return "";
    return ": allocating " + std::to_string(n) + " bytes (" + recur3d::io::format_bytes(n) +
           ") failed";
}

// "recur3d learn --input X --out Y": the inputs the failed command was given.
std::string command_line(int argc, char** argv) {
    std::string s = "recur3d";
    for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
    return s;
}

}  // namespace

#ifndef RECUR3D_SANITIZED  // io/memory_limit.hpp
// Replaces the global operator new of this program only to remember the size of a failed
// allocation (the sanitizers bring their own and are left alone). Same semantics otherwise:
// the new-handler loop, then std::bad_alloc. Every other form of new forwards to this one.
void* operator new(std::size_t n) {
    if (n == 0) n = 1;
    for (;;) {
        if (void* p = std::malloc(n)) return p;
        if (const std::new_handler h = std::get_new_handler()) {
            h();
        } else {
            g_failed_allocation.store(n);
            throw std::bad_alloc();
        }
    }
}
// GCC pairs the free below with the malloc above only after inlining, and warns without cause.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

int main(int argc, char** argv) {
    using namespace recur3d::pipeline;
    // Before any thread: the coder's buffers stay in the heap (io/memory_limit.hpp).
    recur3d::io::tune_allocator();
    // MPI only when mpirun or srun started this process; otherwise a job of one (pipeline/mpi).
    const mpi::Session mpi_session(argc, argv);
    const mpi::Communicator& comm = mpi::world();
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
    if (comm.distributed()) {
        // Rank 0 logs the run; the others only what goes wrong (or everything with --verbose).
        spdlog::set_pattern(fmt::format("[%H:%M:%S.%e] [%^%l%$] [rank {}] %v", comm.rank()));
        if (comm.rank() != 0 && !global.verbose) spdlog::set_level(spdlog::level::warn);
    }

    if (!global.max_memory.empty()) {
        const auto bytes = recur3d::io::parse_byte_size(global.max_memory);
        if (!bytes || *bytes == 0) {
            spdlog::error("--max-memory: expected a size such as 8G, 512M or 1048576, found '{}'",
                          global.max_memory);
            return 2;
        }
        recur3d::io::set_memory_limit(*bytes);
    }
    spdlog::debug("memory limit {} ({})", recur3d::io::memory_limit(),
                  recur3d::io::format_bytes(recur3d::io::memory_limit()));

    // The only place that limits the thread count of the whole process (STYLE.md).
    const int threads = global.threads > 0 ? global.threads : tbb::info::default_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    const int rc = [&]() -> int {
        try {
            return action ? action() : 2;
        } catch (const Interrupted& e) {
            spdlog::warn("{}", e.what());
            return 128 + g_interrupt_signal.load();
        } catch (const UsageError& e) {
            spdlog::error("{}", e.what());
            return 2;
        } catch (const std::bad_alloc&) {
            // Readers check what a file declares against --max-memory first; this is what is left:
            // an estimate that fell short, or a machine with less free memory than RAM.
            spdlog::error(
                "{}: out of memory{} (std::bad_alloc); the input is too large for this "
                "machine's free memory (--max-memory {})",
                command_line(argc, argv), failed_allocation_text(),
                recur3d::io::format_bytes(recur3d::io::memory_limit()));
            return 1;
        } catch (const std::length_error& e) {
            spdlog::error("{}: a size beyond what this machine can address was asked for{} ({})",
                          command_line(argc, argv), failed_allocation_text(), e.what());
            return 1;
        } catch (const std::exception& e) {
            spdlog::error("{}", e.what());
            return 1;
        }
    }();
    // A failed rank ends the whole job at once: the others would wait for it for ever.
    if (rc != 0 && comm.distributed()) {
        spdlog::error("{} failed (exit {}): ending the job", mpi::rank_label(), rc);
        comm.abort(rc);
    }
    return rc;
}
