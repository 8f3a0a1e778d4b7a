// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Running the recur3d binary from tests, and reading what it wrote.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace recur3d::test {

/// Runs `recur3d ARGS` (stdout and stderr into `log` if given, else discarded); exit status,
/// or -1 if it did not exit normally.
inline int run_recur3d(const std::string& args, const std::filesystem::path& log = {}) {
    const std::string sink = log.empty() ? "/dev/null" : log.string();
    const std::string cmd = std::string(RECUR3D_BINARY) + " " + args + " >" + sink + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The whole file as bytes ("" if it cannot be read).
inline std::string file_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A CSV file as rows of fields (double quotes handled), header first.
inline std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& p) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(file_bytes(p));
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> fields(1);
        bool quoted = false;
        for (std::size_t i = 0; i < line.size(); ++i) {
            const char c = line[i];
            if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                fields.back() += '"';
                ++i;
            } else if (c == '"') {
                quoted = !quoted;
            } else if (c == ',' && !quoted) {
                fields.emplace_back();
            } else {
                fields.back() += c;
            }
        }
        rows.push_back(std::move(fields));
    }
    return rows;
}

/// Column index of `name` in a CSV header; -1 if absent.
inline int column(const std::vector<std::string>& header, const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return static_cast<int>(i);
    return -1;
}

}  // namespace recur3d::test
