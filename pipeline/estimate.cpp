// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/estimate.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "io/memory_limit.hpp"
#include "pipeline/progress.hpp"

namespace recur3d::pipeline {
namespace {

// The costs, measured with /usr/bin/time -v on corridor_31, campus_360 and building_100
// (scripts/bench_large.py, results/large; docs/performance.md has the memory model).
constexpr double kBaseBytes = 40.0e6;           // binary, TBB, HDF5, the output being built
constexpr double kScanBytesPerPoint = 100.0;    // a scan in flight: points, σ, cells, rate control
constexpr double kDecodedBytesPerPoint = 20.0;  // a data point's share of the decoded index
constexpr double kCodedBytesPerPoint = 0.5;     // the coded file, kept until it is written
// One thread, corridor_31 on the slower of this machine's cores (docs/performance.md): 1.81 s
// for 1.67 M points without the cross-scan test, 2.77 s with it.
constexpr double kStreamPointsPerSecond = 900.0e3;
constexpr double kCrossScanPointsPerSecond = 600.0e3;
constexpr double kLearnBytesPerPoint = 9.2e3;    // 15.4 GB for corridor_31's 1.67 M points
constexpr double kLearnPointsPerSecond = 1.1e3;  // 26 min for corridor_31 on one core

double mib(std::uint64_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

}  // namespace

RunEstimate estimate_streaming(std::size_t scans,
                               std::size_t points_per_scan,
                               std::size_t in_flight,
                               unsigned threads,
                               bool cross_scan) {
    RunEstimate e;
    e.points = scans * points_per_scan;
    const double window = static_cast<double>(std::min(scans, in_flight + 1));
    const double per_point = kCodedBytesPerPoint + (cross_scan ? kDecodedBytesPerPoint : 0.0);
    e.peak_bytes = static_cast<std::uint64_t>(
        kBaseBytes + window * static_cast<double>(points_per_scan) * kScanBytesPerPoint +
        static_cast<double>(e.points) * per_point);
    // 1.4× on this machine's two unequal cores (docs/performance.md).
    const double speedup = 1.0 + 0.4 * (std::max(threads, 1U) - 1);
    e.seconds = static_cast<double>(e.points) /
                ((cross_scan ? kCrossScanPointsPerSecond : kStreamPointsPerSecond) * speedup);
    return e;
}

RunEstimate estimate_learning(std::size_t points, unsigned threads) {
    RunEstimate e;
    e.points = points;
    e.peak_bytes =
        static_cast<std::uint64_t>(kBaseBytes + static_cast<double>(points) * kLearnBytesPerPoint);
    const double speedup = 1.0 + 0.5 * (std::max(threads, 1U) - 1);
    e.seconds = static_cast<double>(points) / (kLearnPointsPerSecond * speedup);
    return e;
}

void check_estimate(const RunEstimate& e,
                    const std::string& what,
                    const std::string& input,
                    const std::string& remedy) {
    // --max-memory, by default the machine's RAM (io/memory_limit).
    const std::uint64_t limit = io::memory_limit();
    spdlog::info("{} {}: about {} points, estimated {} and {:.0f} MiB peak (limit: {})", what,
                 input, e.points, Progress::format_duration(e.seconds), mib(e.peak_bytes),
                 io::format_bytes(limit));
    if (e.peak_bytes > limit)
        throw io::MemoryLimitError(
            fmt::format("{} {}: about {} points need an estimated {:.0f} MiB, more than "
                        "--max-memory {} (default: the machine's RAM); {}",
                        what, input, e.points, mib(e.peak_bytes), io::format_bytes(limit), remedy));
}

}  // namespace recur3d::pipeline
