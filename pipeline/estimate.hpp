// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Before a long run: its time and peak memory estimated from the input's size, with the
// per-point costs measured on this project's benchmarks (docs/performance.md), and a refusal
// when the memory would not fit the machine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace recur3d::pipeline {

/// What a run is expected to take.
struct RunEstimate {
    std::size_t points = 0;        ///< data points (estimated if the input is read lazily)
    double seconds = 0.0;          ///< wall time at the given thread count
    std::uint64_t peak_bytes = 0;  ///< peak resident memory
};

/// compress streamed without words: `scans` scans of about `points_per_scan` points, at most
/// `in_flight` of them in memory, on `threads` threads; with the cross-scan test
/// (codec.cross_scan) the decoded points of every scan are kept too.
RunEstimate estimate_streaming(std::size_t scans,
                               std::size_t points_per_scan,
                               std::size_t in_flight,
                               unsigned threads,
                               bool cross_scan);

/// Learning (learn, or compress with codec.words = learn / --alphabet) on `points` points:
/// the learner keeps about 9 KB a point (features, range images, neighbour sums).
RunEstimate estimate_learning(std::size_t points, unsigned threads);

/// Logs the estimate ("WHAT: about N points, ~T, peak ~M") and throws io::MemoryLimitError naming
/// the input, the estimate, the limit and `remedy` (the setting to change) if the peak exceeds
/// io::memory_limit() (--max-memory, by default the machine's RAM).
void check_estimate(const RunEstimate& estimate,
                    const std::string& what,
                    const std::string& input,
                    const std::string& remedy);

}  // namespace recur3d::pipeline
