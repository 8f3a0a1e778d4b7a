// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace recur3d::pipeline {

/// Wall seconds since `start` (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// One point of a work trace (e.g. a learning run after each round).
struct WorkSample {
    double seconds = 0.0;  ///< wall time since the start of the work
    std::size_t done = 0;  ///< units done (learning: candidates evaluated)
};

/// Seconds left of work of `total` units, from its trace (oldest first): the units left times
/// the seconds per unit of the recent work, over the last minute or the last 10 % of the units,
/// whichever is shorter (at least the last step). Learning candidates get cheaper as the
/// alphabet grows (a candidate visits the features whose best word it would become, fewer as the
/// words multiply: on 3DTK scan000 candidates 15–45 took 0.4 s each, the last hundred 0.03–0.1
/// s), so the rate since the start overestimates; the short window follows the drop. nullopt
/// until it means something: 10 % of the units or 30 s done, and two samples.
std::optional<double> remaining_work_s(std::span<const WorkSample> trace, std::size_t total);

/// A done/total progress line with rate and ETA for long work. The ETA is remaining_work_s of
/// the updates so far ("ETA ..." until it means something).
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
    /// Every update's (seconds, done), oldest first, for remaining_work_s (trimmed to the last
    /// minute once long).
    std::vector<WorkSample> trace_;
};

}  // namespace recur3d::pipeline
