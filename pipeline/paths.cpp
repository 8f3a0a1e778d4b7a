// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/paths.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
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

namespace {

// A probe file in `dir`: the rights that writing `name.tmp` and renaming it need.
void probe_folder(const std::filesystem::path& dir,
                  const std::string& name,
                  const std::string& what) {
    const std::filesystem::path probe = dir / (name + ".probe");
    {
        std::ofstream f(probe);
        if (!f)
            throw std::runtime_error(what + ": the folder " + dir.string() + " is not writable");
    }
    std::error_code ec;
    std::filesystem::remove(probe, ec);
}

void create_folder(const std::filesystem::path& dir, const std::string& what) {
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
        throw std::runtime_error(what + ": " + dir.string() + " is a file, not a folder");
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw std::runtime_error(what + ": cannot create the folder " + dir.string() + ": " +
                                 ec.message());
}

// The lock files this process holds (OutputLock is re-entrant within a process).
std::mutex g_locks_mutex;
std::set<std::string> g_locks_held;

}  // namespace

void check_output_path(const std::string& path) {
    const std::filesystem::path p(path);
    if (path.empty() || p.filename().empty())
        throw std::runtime_error("output '" + path + "': expected a file name, not a folder");
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec))
        throw std::runtime_error(path + ": is a folder; the output must be a file name");
    const std::filesystem::path parent = p.parent_path().empty() ? "." : p.parent_path();
    create_folder(parent, path);
    probe_folder(parent, p.filename().string(), path);
}

void check_output_folder(const std::filesystem::path& dir) {
    create_folder(dir, dir.string());
    probe_folder(dir, ".recur3d", dir.string());
}

OutputLock::OutputLock(const std::string& path)
    : lock_path_(std::filesystem::absolute(path + ".lock").lexically_normal().string()) {
    const std::scoped_lock guard(g_locks_mutex);
    if (g_locks_held.count(lock_path_) > 0) return;  // nested: the outer claim holds it
    // Retried if the file was unlinked by its previous holder between our open and flock, so
    // that two processes can never hold locks on two different inodes of the same name.
    for (int attempt = 0; attempt < 100; ++attempt) {
        const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd < 0)
            throw std::runtime_error(path + ": cannot create the lock file " + lock_path_ + ": " +
                                     std::strerror(errno));
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int err = errno;
            char buf[32] = {};
            const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
            ::close(fd);
            if (err != EWOULDBLOCK)
                throw std::runtime_error(path + ": cannot lock " + lock_path_ + ": " +
                                         std::strerror(err));
            std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
            while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' '))
                holder.pop_back();
            throw std::runtime_error(path + " is being written by another process" +
                                     (holder.empty() ? "" : " (pid " + holder + ")") +
                                     " (lock file " + lock_path_ +
                                     "); wait for it to finish or choose another output");
        }
        struct stat by_fd {};
        struct stat by_name {};
        if (::fstat(fd, &by_fd) == 0 && ::stat(lock_path_.c_str(), &by_name) == 0 &&
            by_fd.st_ino == by_name.st_ino && by_fd.st_dev == by_name.st_dev) {
            // The pid is only a hint for the message of a refused second process.
            const std::string pid = std::to_string(::getpid()) + "\n";
            const bool noted = ::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) ==
                                                              static_cast<ssize_t>(pid.size());
            (void)noted;
            fd_ = fd;
            g_locks_held.insert(lock_path_);
            return;
        }
        ::close(fd);  // unlinked under us: lock the new file of that name
    }
    throw std::runtime_error(path + ": could not take the lock file " + lock_path_);
}

OutputLock::~OutputLock() {
    if (fd_ < 0) return;
    const std::scoped_lock guard(g_locks_mutex);
    // Unlinked while still locked, so a process waiting on this inode sees it gone and retries.
    ::unlink(lock_path_.c_str());
    ::close(fd_);
    g_locks_held.erase(lock_path_);
}

}  // namespace recur3d::pipeline
