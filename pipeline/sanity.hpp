// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Warnings, with the numbers, for settings that cannot make sense for the data at hand: said
// before a long run rather than found in its results.
#pragma once

#include <string>
#include <vector>

#include "pipeline/config.hpp"
#include "stages/types.hpp"

namespace recur3d::pipeline {

/// What the checks measured, for the messages and the tests.
struct DataScale {
    double median_range_m = 0.0;   ///< median sensor-to-point distance (a sample of ≤ 20,000)
    double alpha_rad = 0.0;        ///< median over scans of (α_h + α_v) / 2; 0 = unknown
    double point_spacing_m = 0.0;  ///< median_range_m · tan(alpha_rad): neighbours' distance
};

/// Median range, α and point spacing of `data`.
DataScale data_scale(const Dataset& data);

/// The warnings for `data` under `config` (empty if none):
/// - δ below 1.5 point spacings at the median range (about one instance per point, no words);
/// - δ above half the median range (a word as big as the view: nothing repeats, words do not fit);
/// - several scans all at the identity pose (a folder without poses, merged as if seen from one
///   place);
/// - α given (file or config) but the estimate from the points differs by more than 50 %.
std::vector<std::string> settings_warnings(const Dataset& data, const PipelineConfig& config);

/// Logs settings_warnings at warn level.
void warn_about_settings(const Dataset& data, const PipelineConfig& config);

}  // namespace recur3d::pipeline
