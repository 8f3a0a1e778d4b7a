// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Small text helpers shared by the reports that reproduce and sweep write (Markdown and CSV),
// and the call into the plotting scripts.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace recur3d::pipeline {

/// A CSV field, quoted (RFC 4180) if it holds a comma, a quote or a newline.
std::string csv_field(const std::string& s);

/// A Markdown table cell: '|' escaped.
std::string md_cell(const std::string& s);

/// "12.3 %" for 0.123.
std::string percent(double fraction);

/// "1,234,567".
std::string thousands(std::size_t n);

/// "2026-12-16 04:29 UTC".
std::string now_utc();

/// Parses a YAML file; std::runtime_error "PATH: not a readable YAML WHAT (reason)" otherwise.
YAML::Node load_yaml_file(const std::filesystem::path& path, const std::string& what);

/// Checks a map of a plan or sweep file: std::runtime_error "PATH: WHERE: unknown key 'K'" for
/// a key not in `allowed`, "PATH: WHERE: expected a mapping" if it is no map ("PATH: ..." when
/// `where` is empty).
void check_known_keys(const YAML::Node& node,
                      const std::set<std::string>& allowed,
                      const std::filesystem::path& path,
                      const std::string& where);

/// Runs scripts/NAME of the source tree with the Debian python3 (which has python3-matplotlib
/// and python3-h5py; a python3 earlier on PATH, e.g. pyenv's, usually has not). Logs a warning
/// and returns false if it fails.
bool run_python_script(const std::string& name, const std::vector<std::string>& args);

}  // namespace recur3d::pipeline
