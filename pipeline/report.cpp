// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/report.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/sinks/sink.h>
#include <spdlog/spdlog.h>

#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "pipeline/paths.hpp"

namespace recur3d::pipeline {

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string md_cell(const std::string& text) {
    std::string s;
    for (const char c : text) {
        if (c == '|') s += '\\';
        s += c;
    }
    return s;
}

std::string percent(double fraction) { return fmt::format("{:.1f} %", 100.0 * fraction); }

std::string thousands(std::size_t n) {
    const std::string digits = std::to_string(n);
    std::string s;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) s += ',';
        s += digits[i];
    }
    return s;
}

std::string now_utc() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
    return buf;
}

YAML::Node load_yaml_file(const std::filesystem::path& path, const std::string& what) {
    try {
        return YAML::LoadFile(path.string());
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(path.string() + ": not a readable YAML " + what + " (" + e.what() +
                                 ")");
    }
}

void check_known_keys(const YAML::Node& node,
                      const std::set<std::string>& allowed,
                      const std::filesystem::path& path,
                      const std::string& where) {
    const std::string at = path.string() + ": " + (where.empty() ? "" : where + ": ");
    if (!node.IsMap()) throw std::runtime_error(at + "expected a mapping");
    for (const auto& kv : node) {
        const auto key = kv.first.as<std::string>();
        if (!allowed.contains(key)) throw std::runtime_error(at + "unknown key '" + key + "'");
    }
}

bool run_python_script(const std::string& name, const std::vector<std::string>& args) {
    const auto script = source_tree() / "scripts" / name;
    const std::string python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    std::vector<std::string> argv{python, script.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    // --quiet: the scripts print the paths they wrote, which is info, not a warning. The
    // terminal's level is the first sink's (sweep adds a log file at info after it).
    const auto& logger = spdlog::default_logger();
    const bool quiet =
        !logger->should_log(spdlog::level::info) ||
        (!logger->sinks().empty() && !logger->sinks().front()->should_log(spdlog::level::info));
    if (quiet) argv.emplace_back("--quiet");
    const int status = run_program(argv);
    if (status != 0) spdlog::warn("{} failed (exit status {})", script.string(), status);
    return status == 0;
}

}  // namespace recur3d::pipeline
