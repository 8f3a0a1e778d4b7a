// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "io/model_file.hpp"
#include "pipeline/metric_columns.hpp"

namespace recur3d::pipeline {

/// One row of the paper's Table I (Ruhnke et al., IROS 2010), as DESIGN.md lists it.
struct PaperRow {
    const char* data_set;
    int alphabet_size;
    double delta_m;
    int instances;
    double compression_rate;  ///< fraction
    double gzip_rate;         ///< fraction
    double inliers;           ///< fraction, at σ (the paper's definition)
    double outliers;          ///< fraction, at σ
    const char* runtime;
};

inline constexpr PaperRow kPaperSingleScene{
    "single indoor scene (53,408 pts)", 70, 0.10, 6337, 0.355, 0.333, 0.952, 0.073, "7 min"};
inline constexpr PaperRow kPaperCorridor{
    "corridor, 31 scans", 114, 0.10, 123930, 0.155, 0.198, 0.981, 0.104, "66 min"};
inline constexpr PaperRow kPaperOutdoor{"360° outdoor", 410,   0.25,  115995,  0.206,
                                        0.202,          0.872, 0.082, "12.5 h"};

/// The paper's scene rebuilding (IV-B): the second corridor scene encoded with the first's
/// alphabet.
struct PaperRebuild {
    int alphabet_size;  ///< the single scene's alphabet, used for the second scene
    int instances;
    double inliers;   ///< fraction, at σ
    double outliers;  ///< fraction, at σ
};
inline constexpr PaperRebuild kPaperRebuild{70, 5263, 0.89, 0.15};

/// The Table I row named "single_scene", "corridor" or "outdoor"; nullptr for any other name.
const PaperRow* paper_row(std::string_view key);

/// The paper's value of a metric column (pipeline/metric_columns.hpp), nullopt where the paper
/// gives none; the run time is the paper's text ("7 min").
std::optional<MetricValue> paper_value(const PaperRow& paper, std::string_view key);
std::optional<MetricValue> paper_value(const PaperRebuild& paper, std::string_view key);

/// A Markdown table: our run's metrics beside the paper's row (inliers/outliers at σ and 2σ).
std::string paper_comparison_table(const io::ModelFile& ours, const PaperRow& paper);

}  // namespace recur3d::pipeline
