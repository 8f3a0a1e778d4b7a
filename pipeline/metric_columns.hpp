// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The metric columns of every report, defined once: name, unit, where the value comes from and
// how it reads in CSV, JSON and Markdown. reproduce (table1.csv/.md, rebuild.md), sweep
// (sweep.csv/.md), the demo's paper comparison and `evaluate --json` all take their columns
// from kMetricColumns, so a number is formatted the same way everywhere and an empty row has
// as many cells as a full one by construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "io/model_file.hpp"
#include "stages/metrics.hpp"

namespace recur3d::pipeline {

/// A cell's value: a count, a real number or a text.
using MetricValue = std::variant<std::uint64_t, double, std::string>;

/// How a column reads in Markdown.
enum class MdFormat {
    kPlain,      ///< as in the CSV: "70"
    kThousands,  ///< a count with separators: "6,337"
    kPercent,    ///< a fraction as a percentage with one decimal: "35.5 %"
    kMetres,     ///< two decimals and the unit: "0.10 m"
    kGeneral6,   ///< six significant digits: "848799"
    kDuration,   ///< seconds as Progress::format_duration: "21.4s", "4m05s"
};

/// The numbers of one run, as every report sees them.
struct RunNumbers {
    const io::ModelFile& file;  ///< alphabet, history, timings, ε
    const Metrics& metrics;     ///< file.metrics, or those of a new evaluation
    double bic = 0.0;
    double log_likelihood = 0.0;
    std::size_t k = 0;  ///< parameter count of the criterion

    /// The file's own numbers (k from the criterion of the config stored in the file).
    static RunNumbers of_file(const io::ModelFile& file);
};

/// One metric column.
struct MetricColumn {
    std::string_view key;     ///< CSV header and JSON key
    std::string_view header;  ///< Markdown header
    std::string_view unit;    ///< "" for counts and fractions (rates are fractions, not %)
    MdFormat markdown;
    MetricValue (*value)(const RunNumbers&);
};

/// Every column, in the order of sweep.csv and evaluate --json.
extern const std::span<const MetricColumn> kMetricColumns;

/// The column `key`; std::logic_error for an unknown key (a bug in a report).
const MetricColumn& metric_column(std::string_view key);

/// A report's use of a column: by key, under another CSV name where the report always had one.
struct ReportColumn {
    std::string_view key;
    std::string_view csv_name = {};  ///< "" = the key
    std::string_view name() const { return csv_name.empty() ? key : csv_name; }
    const MetricColumn& column() const { return metric_column(key); }
};

/// CSV text: integers as they are, reals in the shortest form that reads back to the same
/// double (the CSV holds the model file's numbers exactly), texts as they are.
std::string csv_text(const MetricValue& v);

/// JSON text: reals with 10 significant digits, texts quoted.
std::string json_text(const MetricValue& v);

/// Markdown text in the column's format; a text value (the paper's "7 min") as it is.
std::string md_text(const MetricColumn& column, const MetricValue& v);

/// One CSV line: each field quoted as csv_field does, comma-separated, with the newline.
std::string csv_row(const std::vector<std::string>& fields);

/// One Markdown table row, "| a | b |\n"; an empty string is an empty cell ("| |").
std::string md_row(const std::vector<std::string>& cells);

/// A Markdown header row and its |---| rule.
std::string md_header(const std::vector<std::string>& headers);

/// The run time of a model file: its "total" timing in seconds (0 if absent).
double model_runtime_s(const io::ModelFile& model);

}  // namespace recur3d::pipeline
