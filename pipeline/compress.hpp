// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// compress: a model of the data (learned with the bytes criterion, encoded with a known
// alphabet, or none), then the compact file from it (pipeline/compact). The learning goes
// through the one run path (run_experiment), with its progress, checkpoints and resume.
#pragma once

#include <string>

#include "io/dataset_reader.hpp"
#include "pipeline/compact.hpp"
#include "pipeline/config.hpp"
#include "pipeline/experiment.hpp"

namespace recur3d::pipeline {

/// What the command asks for besides the config.
struct CompressRequest {
    std::string input_path;     ///< the data set's path (recorded in the model file)
    std::string alphabet_path;  ///< "" = learn (if codec.words is learn); else a model file's
    std::string model_path;     ///< the model file of the learning run (kept: its alphabet can
                                ///< encode other scans with --alphabet); "" = none is written
    ResumePolicy resume = ResumePolicy::kRefuse;
    bool show_progress = true;
    bool serial = false;            ///< the serial driver instead of the flow graph
    RoundEvaluator evaluate_round;  ///< learning rounds (empty: in process; MPI: over the ranks)
    bool write_outputs = true;      ///< false: write no model file (MPI ranks other than 0)
    bool alphabet_linked = false;   ///< the alphabet goes to its own file (--link-alphabet), paid
                                    ///< once for every file that links it, not by this one
};

/// The compact file and how it was made.
struct CompressOutcome {
    CompactResult compact;
    std::size_t instances = 0;           ///< instances in the file
    double inliers_estimate = 0.0;       ///< share of points rate control counted within σ_i
    double bits_per_point_direct = 0.0;  ///< bits a point when every point is coded directly
    std::size_t direct_bytes = 0;        ///< size of that file (0 if it was not made)
    bool words_dropped = false;          ///< the model's file was not smaller: coded directly
    double learn_s = 0.0;                ///< features, learning and reduction
    double codec_s = 0.0;                ///< quantisation, coding, rate control
    std::size_t points = 0;              ///< data points coded (after the input's cleaning)
    std::size_t scans = 0;               ///< scans coded
};

/// Runs the model stage as configured and builds the compact file.
CompressOutcome compress_dataset(const Dataset& data,
                                 const PipelineConfig& config,
                                 const CompressRequest& request);

/// compress of a data set streamed scan by scan from `source`, every point coded directly
/// (codec.words = none, no --alphabet): a flow graph reads a scan (serially: the source is not
/// thread-safe), computes its σ_i (in parallel with other scans), and hands the scans in
/// data-set order to the compact encoder; at most run.scans_in_flight scans are in memory at
/// once. Memory: those scans, plus the decoded points the cross-scan test keeps, plus the coded
/// bytes. The same file as compress_dataset on the whole data set, bit for bit.
CompressOutcome compress_streaming(const io::ScanSource& source,
                                   const PipelineConfig& config,
                                   const CompressRequest& request);

/// The totals of a file coded directly (points, inliers, bits a point) from its scan reports,
/// and the per-scan log lines: the end of compress_streaming, shared with the MPI driver.
void complete_direct_outcome(CompressOutcome& out);

/// The config text a compact file stores: the keys that differ from the defaults of this
/// version, as flat `section.key: value` lines (the decoder needs none of them); the `run`
/// section (threads' scheduling, checkpoints) is left out: it does not change the file.
std::string compact_config_text(const PipelineConfig& config);

}  // namespace recur3d::pipeline
