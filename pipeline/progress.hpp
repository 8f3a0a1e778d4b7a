// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>
#include <string>
#include <utility>

namespace recur3d::pipeline {

/// Wall seconds since `start` (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// A done/total progress line with rate and ETA for long work. The ETA is the work left divided
/// by the rate over the last minute (not since the start: the first learning candidates are the
/// slowest, so a mean since the start overestimates by up to 10x), and it is shown only once 5 %
/// of the work and 10 s have passed ("ETA ..." until then).
/// On a terminal it redraws one line on stderr (at most 5 times a second); otherwise (a log
/// file, a cluster job) it logs an info line every 30 s, so overnight logs show the pace.
/// Disabled (e.g. --quiet), it prints nothing; finish() still logs one info line. Destroyed
/// without finish() (the work stopped early, e.g. on a signal), it only clears its line.
class Progress {
public:
    Progress(std::string label, std::size_t total, bool enabled);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    /// Reports `done` of total, with a free text (e.g. "|A| 12, BIC 4.1e5") after the numbers.
    void update(std::size_t done, const std::string& detail = "");
    /// Ends the line and logs the elapsed time and mean rate.
    void finish(const std::string& detail = "");

    /// "1h02m", "4m05s", "12.3s".
    static std::string format_duration(double seconds);

private:
    std::string line(std::size_t done, const std::string& detail) const;

    std::string label_;
    std::size_t total_;
    bool enabled_;
    bool tty_;
    bool finished_ = false;
    std::size_t done_ = 0;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_print_;
    /// (time, done) samples of the last minute, oldest first: the rate for the ETA.
    mutable std::deque<std::pair<std::chrono::steady_clock::time_point, std::size_t>> window_;
};

}  // namespace recur3d::pipeline
