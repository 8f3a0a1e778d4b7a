// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// compress: a model of the data (learned, or encoded with a known alphabet, or none), then the
// compact file from it (pipeline/compact).
#pragma once

#include <string>

#include "pipeline/compact.hpp"
#include "pipeline/config.hpp"

namespace recur3d::pipeline {

/// What the command asks for besides the config.
struct CompressRequest {
    std::string input_path;     ///< recorded in the log
    std::string alphabet_path;  ///< "" = learn (codec.words) ; else a model file's alphabet
    bool show_progress = true;
    bool serial = false;  ///< the serial driver instead of the flow graph
};

/// The compact file and how it was made.
struct CompressOutcome {
    CompactResult compact;
    std::size_t instances = 0;      ///< instances in the file
    double inliers_estimate = 0.0;  ///< share of points rate control counted within σ_i
    double learn_s = 0.0;           ///< features, learning and reduction
    double codec_s = 0.0;           ///< quantisation, coding, rate control
};

/// Runs the model stage as configured and builds the compact file.
CompressOutcome compress_dataset(const Dataset& data,
                                 const PipelineConfig& config,
                                 const CompressRequest& request);

/// The config text a compact file stores: the keys that differ from the defaults of this
/// version, as flat `section.key: value` lines (the decoder needs none of them).
std::string compact_config_text(const PipelineConfig& config);

}  // namespace recur3d::pipeline
