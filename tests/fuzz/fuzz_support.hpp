// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// What every fuzz target shares: logging off, a per-process scratch file for readers that take a
// path, and the rule for what counts as a finding. A hostile input may make a reader throw a
// clean error (std::runtime_error and its kin, std::invalid_argument, std::out_of_range); it must
// never crash, hang, trip a sanitizer, or ask for memory it cannot have: std::bad_alloc and
// std::length_error, like a crash, abort so that libFuzzer keeps the input.
#pragma once

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>
#include <string>

namespace recur3d::fuzz {

/// The folder of this process's scratch files (tmpfs when /dev/shm exists), removed at exit.
inline const std::filesystem::path& scratch_dir() {
    // Never destroyed (still reachable), so the exit handler can use it after static destructors.
    static const std::filesystem::path* dir = [] {
        std::error_code ec;
        const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                               ? std::filesystem::path("/dev/shm")
                                               : std::filesystem::temp_directory_path();
        auto* d = new std::filesystem::path(base / ("recur3d_fuzz_" + std::to_string(::getpid())));
        std::filesystem::create_directories(*d);
        std::atexit([] {
            std::error_code ignored;
            std::filesystem::remove_all(scratch_dir(), ignored);
        });
        return d;
    }();
    return *dir;
}

/// Writes the bytes to scratch_dir()/name (replacing the last input) and returns the path.
inline std::string write_scratch(const std::string& name, const std::uint8_t* data, std::size_t n) {
    const std::string path = (scratch_dir() / name).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
    return path;
}

/// Removes a scratch file (a sibling the target wrote for the last input).
inline void remove_scratch(const std::string& name) {
    std::error_code ignored;
    std::filesystem::remove(scratch_dir() / name, ignored);
}

/// Logging off: readers warn per input, which would drown libFuzzer's output.
inline void quiet() { spdlog::set_level(spdlog::level::off); }

[[noreturn]] inline void finding(const char* kind, const char* what) {
    std::fprintf(stderr, "recur3d fuzz finding: %s: %s\n", kind, what);
    std::abort();
}

/// Runs f on one input: a clean error is fine, an allocation failure is a finding.
template <class F>
void expect_clean(F&& f) {
    try {
        f();
    } catch (const std::bad_alloc& e) {
        finding("std::bad_alloc (an allocation the input asked for failed)", e.what());
    } catch (const std::length_error& e) {
        finding("std::length_error (a size beyond max_size)", e.what());
    } catch (const std::exception&) {
        // A clean refusal naming the problem: what a hostile file should get.
    }
}

}  // namespace recur3d::fuzz
