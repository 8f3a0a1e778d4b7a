// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `recur3d view`: one self-contained HTML page (pipeline/view_page.hpp) of a model file or a
// compact file, with the original data if given; and the pages and index.html of `reproduce`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "codec/instance_coder.hpp"
#include "io/model_file.hpp"
#include "io/r3d_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/experiment.hpp"
#include "pipeline/reproduce.hpp"
#include "pipeline/view_page.hpp"

namespace recur3d::pipeline {

/// The page of a model file: R̂ coloured by word, and with `data` (may be null) the original
/// scans and, in black, the data points no R̂ point explains within 2σ_i (σ from `config`'s
/// likelihood section); the gallery of the words with instances, the BIC history and the
/// metrics (the file's, or measured against `data` if the file has none).
ViewPage model_view_page(const io::ModelFile& model,
                         const std::string& model_label,
                         const Dataset* data,
                         const std::string& data_label,
                         const PipelineConfig& config);

/// The page of a compact file: the decoded points (instance points coloured by word, directly
/// coded points in one colour), and with `data` the original scans, the uncovered points (2σ_i)
/// and inliers/outliers at σ and 2σ. `linked` is the alphabet of a file that links one.
ViewPage r3d_view_page(const io::R3dFile& file,
                       const codec::DecodedAlphabet* linked,
                       const std::string& file_label,
                       std::uint64_t file_bytes,
                       const Dataset* data,
                       const std::string& data_label,
                       const PipelineConfig& config);

/// render_view_page with the template embedded in the binary, written via PATH.tmp and a
/// rename. Throws std::runtime_error if the template was not built (no node at build time).
void write_view_page(const std::string& path, const ViewPage& page);

/// Whether this binary carries the page template.
bool view_template_available();

/// reproduce: DIR/NAME_view.html of a finished experiment (its data loaded again as
/// run_experiment did). Returns the page's path, or "" with a warning if the template is absent.
std::filesystem::path write_experiment_view(const Experiment& e,
                                            const ExperimentResult& result,
                                            const std::filesystem::path& cache_dir);

/// reproduce: OUT/index.html linking the tables, the plots and each experiment's pictures and
/// page (those that exist), with the main metrics of each experiment.
void write_reproduce_index(const std::filesystem::path& out, const std::vector<ReproduceRow>& rows);

}  // namespace recur3d::pipeline
