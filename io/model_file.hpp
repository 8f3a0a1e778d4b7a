// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "stages/learning_records.hpp"
#include "stages/metrics.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// Format name and version of model files (root attributes "format", "format_version").
inline constexpr const char* kModelFormat = "recur3d.model";
inline constexpr int kModelFormatVersion = 1;

/// Everything a model file holds (schema in docs/formats.md).
struct ModelFile {
    Alphabet alphabet;                 ///< /alphabet: usable on its own (encode)
    Model model;                       ///< /model: the instances
    double epsilon_m = 0.0;            ///< ε of R̂, metres
    std::vector<RoundRecord> history;  ///< /history: one row per learning round (empty for encode)
    std::vector<std::uint32_t> accepted_features;  ///< features whose words were accepted, in order
    bool has_metrics = false;                      ///< /metrics present
    Metrics metrics;                               ///< /metrics
    double bic = 0.0;                              ///< criterion of the final model
    double log_likelihood = 0.0;                   ///< ln L of the final model
    bool has_reduction = false;                    ///< /reduction present
    ReductionReport reduction;                     ///< /reduction
    std::vector<std::pair<std::string, double>> timings_s;  ///< /timings: stage → wall seconds
    std::string command;                                    ///< "learn" or "encode"
    std::string config_yaml;                                ///< the full effective config
    std::string input_name;                                 ///< data set name
    std::string input_path;                                 ///< the path it was read from
    std::uint64_t input_hash = 0;    ///< content hash of the input points (dataset_hash)
    std::uint64_t input_points = 0;  ///< N
    std::uint64_t seed = 0;          ///< the run's seed
};

/// Writes PATH via PATH.tmp and a rename; throws std::runtime_error naming the file.
void write_model_file(const std::string& path, const ModelFile& contents);

/// Reads a whole model file; checks the format name and version first.
ModelFile read_model_file(const std::string& path);

/// Reads only /alphabet (of a model file), for encoding other data with a known alphabet.
Alphabet read_alphabet(const std::string& path);

/// Reads what encoding other data with a model file's alphabet needs: the format check, the
/// root attributes (the run's config among them), /alphabet and the model's ε. The instances,
/// the history, the metrics and the timings stay empty: a model's instances can be millions of
/// poses, read for nothing when only its words are used.
ModelFile read_model_alphabet(const std::string& path);

/// Format name and version of learning checkpoints.
inline constexpr const char* kCheckpointFormat = "recur3d.checkpoint";
inline constexpr int kCheckpointFormatVersion = 1;

/// The state of an interrupted learning run: enough to continue it to the same model. The
/// alphabet is rebuilt by replaying accepted_features (deterministic); the candidate draws are
/// a function of the seed, so the RNG state is the number of candidates consumed.
struct Checkpoint {
    std::string config_yaml;       ///< effective config of the run (must match on resume)
    std::string input_path;        ///< what was being learned
    std::uint64_t input_hash = 0;  ///< dataset_hash of it (must match on resume)
    std::uint64_t seed = 0;
    std::vector<std::uint32_t> accepted_features;  ///< in acceptance order
    std::vector<RoundRecord> history;              ///< every round so far, round 0 first
    LearningProgress progress;                     ///< rounds, candidates consumed, failures
};

/// Writes a checkpoint via PATH.tmp and a rename (an old checkpoint stays until the new one is
/// whole).
void write_checkpoint(const std::string& path, const Checkpoint& checkpoint);

/// Reads a checkpoint; a missing, corrupt or foreign file is an error naming it.
Checkpoint read_checkpoint(const std::string& path);

/// FNV-1a 64 over every scan's point coordinates (bit patterns) and sensor pose: the identity
/// of the input a model was made from.
std::uint64_t dataset_hash(const Dataset& data);

}  // namespace recur3d::io
