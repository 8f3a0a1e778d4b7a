// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/paper.hpp"

#include <cstdint>
#include <vector>

namespace recur3d::pipeline {

const PaperRow* paper_row(std::string_view key) {
    if (key == "single_scene") return &kPaperSingleScene;
    if (key == "corridor") return &kPaperCorridor;
    if (key == "outdoor") return &kPaperOutdoor;
    return nullptr;
}

std::optional<MetricValue> paper_value(const PaperRow& paper, std::string_view key) {
    const auto count = [](int n) { return MetricValue{static_cast<std::uint64_t>(n)}; };
    if (key == "alphabet_size") return count(paper.alphabet_size);
    if (key == "delta_m") return paper.delta_m;
    if (key == "instances") return count(paper.instances);
    if (key == "compression_rate") return paper.compression_rate;
    if (key == "gzip_rate") return paper.gzip_rate;
    if (key == "inliers") return paper.inliers;
    if (key == "outliers") return paper.outliers;
    if (key == "runtime_s") return std::string(paper.runtime);
    return std::nullopt;
}

std::optional<MetricValue> paper_value(const PaperRebuild& paper, std::string_view key) {
    const auto count = [](int n) { return MetricValue{static_cast<std::uint64_t>(n)}; };
    if (key == "alphabet_size") return count(paper.alphabet_size);
    if (key == "instances") return count(paper.instances);
    if (key == "inliers") return paper.inliers;
    if (key == "outliers") return paper.outliers;
    return std::nullopt;
}

std::string paper_comparison_table(const io::ModelFile& ours, const PaperRow& paper) {
    static constexpr std::string_view kKeys[] = {
        "alphabet_size", "delta_m",  "instances",      "compression_rate", "gzip_rate",
        "inliers",       "outliers", "inliers_2sigma", "outliers_2sigma",  "runtime_s"};
    std::vector<std::string> headers{""};
    std::vector<std::string> theirs{"paper: " + std::string(paper.data_set)};
    std::vector<std::string> mine{"recur3d"};
    const RunNumbers n = RunNumbers::of_file(ours);
    for (const std::string_view key : kKeys) {
        const MetricColumn& c = metric_column(key);
        headers.emplace_back(c.header);
        const auto v = paper_value(paper, key);
        theirs.push_back(v ? md_text(c, *v) : "");
        mine.push_back(md_text(c, c.value(n)));
    }
    return md_header(headers) + md_row(theirs) + md_row(mine);
}

}  // namespace recur3d::pipeline
