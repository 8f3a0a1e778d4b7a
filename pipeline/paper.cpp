// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/paper.hpp"

#include <cstdio>

#include "pipeline/progress.hpp"

namespace recur3d::pipeline {

const PaperRow* paper_row(std::string_view key) {
    if (key == "single_scene") return &kPaperSingleScene;
    if (key == "corridor") return &kPaperCorridor;
    if (key == "outdoor") return &kPaperOutdoor;
    return nullptr;
}

std::string paper_comparison_table(const io::ModelFile& ours, const PaperRow& paper) {
    const Metrics& m = ours.metrics;
    double runtime = 0.0;
    for (const auto& [stage, s] : ours.timings_s)
        if (stage == "total") runtime = s;
    char buf[2048];
    std::snprintf(
        buf, sizeof buf,
        "| | \\|A\\| | delta | \\|M\\| | compression | gzip | inliers (sigma) | outliers (sigma) | "
        "inliers (2 sigma) | outliers (2 sigma) | runtime |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
        "| paper: %s | %d | %.2f m | %d | %.1f %% | %.1f %% | %.1f %% | %.1f %% | | | %s |\n"
        "| recur3d | %zu | %.2f m | %zu | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f "
        "%% "
        "| %s |\n",
        paper.data_set, paper.alphabet_size, paper.delta_m, paper.instances,
        100.0 * paper.compression_rate, 100.0 * paper.gzip_rate, 100.0 * paper.inliers,
        100.0 * paper.outliers, paper.runtime, m.alphabet_size, ours.alphabet.delta_m, m.instances,
        100.0 * m.compression_rate, 100.0 * m.gzip_rate, 100.0 * m.at_sigma.inlier_rate,
        100.0 * m.at_sigma.outlier_rate, 100.0 * m.at_2sigma.inlier_rate,
        100.0 * m.at_2sigma.outlier_rate, Progress::format_duration(runtime).c_str());
    return buf;
}

}  // namespace recur3d::pipeline
