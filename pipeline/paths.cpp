// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/paths.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <thread>

extern char** environ;

namespace recur3d::pipeline {
namespace {

// stdout of a command line (first line, trailing newline removed); "" on failure.
std::string first_line_of(const std::string& command) {
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
    if (!pipe) return "";
    std::array<char, 512> buf{};
    std::string out;
    if (std::fgets(buf.data(), buf.size(), pipe.get()) != nullptr) out = buf.data();
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

}  // namespace

std::filesystem::path source_tree() {
    if (const char* env = std::getenv("RECUR3D_SOURCE_DIR"); env != nullptr && *env != '\0')
        return env;
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const auto above = exe.parent_path().parent_path();
        if (std::filesystem::exists(above / "scripts" / "plot_model.py")) return above;
    }
    return RECUR3D_BUILT_FROM;
}

std::string source_commit() {
    const std::string dir = shell_quote(source_tree().string());
    const std::string commit =
        first_line_of("git -C " + dir + " rev-parse --short=12 HEAD 2>/dev/null");
    if (commit.empty()) return "unknown";
    const std::string dirty =
        first_line_of("git -C " + dir + " status --porcelain --untracked-files=no 2>/dev/null");
    return dirty.empty() ? commit : commit + "-dirty";
}

std::string machine_description() {
    std::string cpu = "unknown CPU";
    std::ifstream cpuinfo("/proc/cpuinfo");
    for (std::string line; std::getline(cpuinfo, line);) {
        if (line.rfind("model name", 0) == 0) {
            cpu = line.substr(line.find(':') + 2);
            break;
        }
    }
    double mem_gib = 0.0;
    std::ifstream meminfo("/proc/meminfo");
    for (std::string key; meminfo >> key;) {
        if (key == "MemTotal:") {
            double kib = 0.0;
            meminfo >> kib;
            mem_gib = kib / (1024.0 * 1024.0);
            break;
        }
    }
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s, %u cores, %.0f GiB", cpu.c_str(),
                  std::thread::hardware_concurrency(), mem_gib);
    return buf;
}

int run_program(const std::vector<std::string>& argv) {
    if (argv.empty()) return -1;
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void check_output_path(const std::string& path) {
    const std::filesystem::path p(path);
    const std::filesystem::path parent = p.parent_path().empty() ? "." : p.parent_path();
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec)
        throw std::runtime_error(path + ": cannot create the folder " + parent.string() + ": " +
                                 ec.message());
    // A probe file next to the output: the same rights the final rename needs.
    const std::filesystem::path probe = parent / (p.filename().string() + ".probe");
    {
        std::ofstream f(probe);
        if (!f)
            throw std::runtime_error(path + ": the folder " + parent.string() + " is not writable");
    }
    std::filesystem::remove(probe, ec);
}

}  // namespace recur3d::pipeline
