// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/metric_columns.hpp"

#include <spdlog/fmt/fmt.h>

#include <sstream>
#include <stdexcept>

#include "pipeline/config.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/report.hpp"
#include "stages/likelihood.hpp"

namespace recur3d::pipeline {
namespace {

using V = MetricValue;

V count(std::size_t n) { return static_cast<std::uint64_t>(n); }

// clang-format off
constexpr MetricColumn kColumns[] = {
    {"alphabet_size", "\\|A\\|", "words", MdFormat::kPlain,
     [](const RunNumbers& r) { return count(r.metrics.alphabet_size); }},
    {"instances", "\\|M\\|", "instances", MdFormat::kThousands,
     [](const RunNumbers& r) { return count(r.metrics.instances); }},
    {"word_points", "word points", "points", MdFormat::kThousands,
     [](const RunNumbers& r) { return count(r.metrics.word_points); }},
    {"data_points", "points", "points", MdFormat::kThousands,
     [](const RunNumbers& r) { return count(r.metrics.data_points); }},
    {"sparse_data_points", "points after epsilon", "points", MdFormat::kThousands,
     [](const RunNumbers& r) { return count(r.metrics.sparse_data_points); }},
    {"reconstruction_points", "\\|R^\\|", "points", MdFormat::kThousands,
     [](const RunNumbers& r) { return count(r.metrics.reconstruction_points); }},
    {"model_bytes", "model bytes", "bytes", MdFormat::kThousands,
     [](const RunNumbers& r) { return V{r.metrics.model_bytes}; }},
    {"original_bytes", "original bytes", "bytes", MdFormat::kThousands,
     [](const RunNumbers& r) { return V{r.metrics.original_bytes}; }},
    {"compression_rate", "compression", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.compression_rate}; }},
    {"gzip_rate", "gzip", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.gzip_rate}; }},
    {"inliers", "inliers (sigma)", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.at_sigma.inlier_rate}; }},
    {"outliers", "outliers (sigma)", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.at_sigma.outlier_rate}; }},
    {"inliers_2sigma", "inliers (2 sigma)", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.at_2sigma.inlier_rate}; }},
    {"outliers_2sigma", "outliers (2 sigma)", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.at_2sigma.outlier_rate}; }},
    {"ceiling_inliers", "ceiling (sigma)", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.ceiling_inlier_rate}; }},
    {"ceiling_inliers_2sigma", "ceiling (2 sigma)", "", MdFormat::kPercent,
     [](const RunNumbers& r) { return V{r.metrics.ceiling_inlier_rate_2sigma}; }},
    {"bic", "BIC", "", MdFormat::kGeneral6,
     [](const RunNumbers& r) { return V{r.bic}; }},
    {"log_likelihood", "ln L", "nats", MdFormat::kGeneral6,
     [](const RunNumbers& r) { return V{r.log_likelihood}; }},
    {"k", "k", "parameters", MdFormat::kPlain,
     [](const RunNumbers& r) { return count(r.k); }},
    {"epsilon_m", "epsilon", "m", MdFormat::kGeneral6,
     [](const RunNumbers& r) { return V{r.file.epsilon_m}; }},
    {"delta_m", "delta", "m", MdFormat::kMetres,
     [](const RunNumbers& r) { return V{r.file.alphabet.delta_m}; }},
    // Round records, round 0 (the empty alphabet) included.
    {"rounds", "rounds", "rounds", MdFormat::kPlain,
     [](const RunNumbers& r) { return count(r.file.history.size()); }},
    {"runtime_s", "runtime", "s", MdFormat::kDuration,
     [](const RunNumbers& r) { return V{model_runtime_s(r.file)}; }},
    {"command", "command", "", MdFormat::kPlain,
     [](const RunNumbers& r) { return V{r.file.command}; }},
};
// clang-format on

double as_double(const MetricValue& v) {
    if (const auto* n = std::get_if<std::uint64_t>(&v)) return static_cast<double>(*n);
    if (const auto* d = std::get_if<double>(&v)) return *d;
    throw std::logic_error("a text metric value where a number was expected");
}

}  // namespace

const std::span<const MetricColumn> kMetricColumns(kColumns);

RunNumbers RunNumbers::of_file(const io::ModelFile& file) {
    const LikelihoodConfig likelihood =
        parse_config(file.config_yaml, "model file config").likelihood;
    const Metrics& m = file.metrics;
    return RunNumbers{file, m, file.bic, file.log_likelihood,
                      parameter_count(m.word_points, m.instances, likelihood)};
}

const MetricColumn& metric_column(std::string_view key) {
    for (const MetricColumn& c : kMetricColumns)
        if (c.key == key) return c;
    throw std::logic_error("no metric column '" + std::string(key) + "'");
}

std::string csv_text(const MetricValue& v) {
    if (const auto* n = std::get_if<std::uint64_t>(&v)) return std::to_string(*n);
    if (const auto* d = std::get_if<double>(&v)) return fmt::format("{}", *d);
    return std::get<std::string>(v);
}

std::string json_text(const MetricValue& v) {
    if (const auto* s = std::get_if<std::string>(&v)) {
        std::string q = "\"";
        for (const char c : *s) {
            if (c == '"' || c == '\\') q += '\\';
            q += c;
        }
        return q + "\"";
    }
    std::ostringstream o;
    o.precision(10);
    if (const auto* n = std::get_if<std::uint64_t>(&v))
        o << *n;
    else
        o << std::get<double>(v);
    return o.str();
}

std::string md_text(const MetricColumn& column, const MetricValue& v) {
    if (const auto* s = std::get_if<std::string>(&v)) return *s;
    switch (column.markdown) {
        case MdFormat::kPlain:
            return csv_text(v);
        case MdFormat::kThousands:
            if (const auto* n = std::get_if<std::uint64_t>(&v)) return thousands(*n);
            return thousands(static_cast<std::size_t>(as_double(v)));
        case MdFormat::kPercent:
            return percent(as_double(v));
        case MdFormat::kMetres:
            return fmt::format("{:.2f} m", as_double(v));
        case MdFormat::kGeneral6:
            return fmt::format("{:.6g}", as_double(v));
        case MdFormat::kDuration:
            return Progress::format_duration(as_double(v));
    }
    return csv_text(v);
}

std::string csv_row(const std::vector<std::string>& fields) {
    std::string line;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        if (i > 0) line += ',';
        line += csv_field(fields[i]);
    }
    return line + "\n";
}

std::string md_row(const std::vector<std::string>& cells) {
    std::string line = "|";
    for (const std::string& c : cells) {
        if (!c.empty()) line += ' ' + c;
        line += " |";
    }
    return line + "\n";
}

std::string md_header(const std::vector<std::string>& headers) {
    std::string rule = "|";
    for (std::size_t i = 0; i < headers.size(); ++i) rule += "---|";
    return md_row(headers) + rule + "\n";
}

double model_runtime_s(const io::ModelFile& model) {
    for (const auto& [stage, s] : model.timings_s)
        if (stage == "total") return s;
    return 0.0;
}

}  // namespace recur3d::pipeline
