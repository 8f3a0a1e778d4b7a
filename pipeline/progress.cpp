// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/progress.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace recur3d::pipeline {

std::optional<double> remaining_work_s(std::span<const WorkSample> trace, std::size_t total) {
    if (trace.size() < 2) return std::nullopt;
    const WorkSample& last = trace.back();
    if (last.done >= total) return 0.0;
    if (!(10 * last.done >= total || last.seconds >= 30.0)) return std::nullopt;
    // The window: back while it spans at most 60 s and 10 % of the units (at least one step).
    const double max_units = 0.1 * static_cast<double>(total);
    std::size_t from = trace.size() - 2;
    while (from > 0 && last.seconds - trace[from - 1].seconds <= 60.0 &&
           static_cast<double>(last.done - trace[from - 1].done) <= max_units)
        --from;
    const double dt = last.seconds - trace[from].seconds;
    const double dn = static_cast<double>(last.done) - static_cast<double>(trace[from].done);
    if (!(dt >= 0.0 && dn > 0.0)) return std::nullopt;
    return static_cast<double>(total - last.done) * dt / dn;
}

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
    if (!finished_ && enabled_ && tty_) std::fprintf(stderr, "\r\033[K");
}

std::string Progress::format_duration(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0.0) return "?";
    char buf[32];
    if (seconds < 60.0) {
        std::snprintf(buf, sizeof buf, "%.1fs", seconds);
    } else if (seconds < 3600.0) {
        const int s = static_cast<int>(seconds);
        std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
    } else {
        const int m = static_cast<int>(seconds / 60.0);
        std::snprintf(buf, sizeof buf, "%dh%02dm", m / 60, m % 60);
    }
    return buf;
}

std::string Progress::line(std::size_t done, const std::string& detail) const {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    const double pct =
        total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0;
    const std::optional<double> left = remaining_work_s(trace_, total_);
    const std::string eta = left ? format_duration(*left) : "...";
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %zu/%zu (%.0f%%) %.2f/s ETA %s", label_.c_str(), done,
                  total_, pct, rate, eta.c_str());
    std::string out = buf;
    if (!detail.empty()) out += "  " + detail;
    return out;
}

void Progress::update(std::size_t done, const std::string& detail) {
    done_ = done;
    trace_.push_back(WorkSample{seconds_since(start_), done});
    // Keep it short: remaining_work_s looks back one minute at most.
    if (trace_.size() > 4096 && trace_.back().seconds - trace_[2048].seconds > 60.0)
        trace_.erase(trace_.begin(), trace_.begin() + 2048);
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_print_).count();
    if (tty_) {
        if (since < 0.2 && done < total_) return;
        last_print_ = now;
        std::fprintf(stderr, "\r\033[K%s", line(done, detail).c_str());
        std::fflush(stderr);
    } else if (since >= 30.0) {
        last_print_ = now;
        spdlog::info("{}", line(done, detail));
    }
}

void Progress::finish(const std::string& detail) {
    if (finished_) return;
    finished_ = true;
    if (enabled_ && tty_) std::fprintf(stderr, "\r\033[K");
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    spdlog::info("{} done: {} in {}{}", label_, done_, format_duration(elapsed),
                 detail.empty() ? "" : ", " + detail);
}

}  // namespace recur3d::pipeline
