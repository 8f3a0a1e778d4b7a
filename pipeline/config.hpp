// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "codec/codec_config.hpp"
#include "io/input_config.hpp"
#include "render/render.hpp"
#include "sim/simulator.hpp"
#include "stages/alphabet_learning.hpp"
#include "stages/feature_extraction.hpp"
#include "stages/instance_reduction.hpp"
#include "stages/metrics.hpp"
#include "stages/pose_refinement.hpp"

namespace recur3d::pipeline {

/// How the drivers run. Nothing here changes a model: a run resumed or reused with other values
/// gives the same numbers (see result_yaml).
struct RunConfig {
    /// Flow graph: scans between reading and the sequencer at once (the limiter_node), which
    /// bounds the memory of range images and neighbourhoods; >= 1.
    std::size_t scans_in_flight = 4;
    /// Learning rounds between checkpoints; 0 = only on SIGINT/SIGTERM. `learn
    /// --checkpoint-every` overrides it.
    std::size_t checkpoint_every = 25;

    template <class V>
    void visit(V& v) {
        v("scans_in_flight", scans_in_flight);
        v("checkpoint_every", checkpoint_every);
    }
    void validate() const {
        if (scans_in_flight < 1) throw std::invalid_argument("scans_in_flight must be >= 1");
    }
};

/// Every parameter of a run. Each member is one stage's config; the YAML sections mirror the
/// members one to one (configs/default.yaml lists every key with its default).
///
/// A config struct takes part by having `template <class V> void visit(V& v)` that calls
/// `v("key", member)` for each field; a member that itself has `visit` is a nested section.
/// Fields may be bool, int, unsigned, std::size_t, std::uint64_t, double, std::string or an
/// enum with a names table (stages/enum_names.hpp), written and read by its names.
/// A struct may also have `void validate() const` throwing std::invalid_argument.
struct PipelineConfig {
    std::uint64_t seed = 1;               ///< seed of every random draw of the driver
    io::InputConfig input;                ///< how scans are read
    FeatureConfig features;               ///< range image, interest points, cover, descriptors
    WordConfig words;                     ///< word extraction (Eq. 1)
    ModelConfig model;                    ///< model construction by descriptor match
    ReconstructionConfig reconstruction;  ///< ε sparsification of R̂ (Eq. 3)
    LikelihoodConfig likelihood;          ///< σ, floor and criterion (Eqs. 4–13)
    LearningConfig learning;              ///< candidate rounds and stopping
    RefinementConfig refinement;          ///< instance poses fitted by ICP after learning (option)
    ReductionConfig reduction;            ///< instance reduction (sec. III-D)
    MetricsConfig metrics;                ///< evaluation
    SimulatorConfig simulator;            ///< `simulate` and `demo`: sensor noise, range, α, FOV
    codec::CodecConfig codec;             ///< the compact file: rate control, quantisation
    RunConfig run;                        ///< scans in flight, checkpoint interval
    RenderConfig render;                  ///< point size and shading of the pictures

    template <class V>
    void visit(V& v) {
        v("seed", seed);
        v("input", input);
        v("features", features);
        v("words", words);
        v("model", model);
        v("reconstruction", reconstruction);
        v("likelihood", likelihood);
        v("learning", learning);
        v("refinement", refinement);
        v("reduction", reduction);
        v("metrics", metrics);
        v("simulator", simulator);
        v("codec", codec);
        v("run", run);
        v("render", render);
    }
};

/// Parses YAML text over the defaults: keys the text sets override, others keep their default.
/// Unknown keys and badly typed values throw std::runtime_error naming the key and `origin`.
PipelineConfig parse_config(const std::string& yaml_text,
                            const std::string& origin,
                            const PipelineConfig& base = PipelineConfig{});

/// Reads a YAML file over the defaults (see parse_config).
PipelineConfig load_config_file(const std::string& path,
                                const PipelineConfig& base = PipelineConfig{});

/// Applies one `section.key=value` override (the CLI's --set); throws naming the key and
/// `origin` (where the assignment was written; "" = "--set ASSIGNMENT").
void apply_override(PipelineConfig& config,
                    const std::string& assignment,
                    const std::string& origin = "");

/// Runs every section's validate(); throws std::runtime_error "key: problem (origin)".
void validate(const PipelineConfig& config, const std::string& origin);

/// The full config as YAML, every key present; parse_config(to_yaml(c)) == c.
std::string to_yaml(const PipelineConfig& config);

/// The YAML of the sections that decide a run's numbers: every section but `run` and `render`
/// (the text to_yaml wrote before those two existed). Checkpoints, finished runs and cached
/// simulated data sets are matched on it, so changing how a run goes or how its pictures look
/// neither refuses a resume nor reruns a finished experiment.
std::string result_yaml(const PipelineConfig& config);

/// Whether two configs give the same numbers: result_yaml(a) == result_yaml(b).
bool same_result_settings(const PipelineConfig& a, const PipelineConfig& b);

/// Flat `section.key` → value text, in declaration order (for report headers and sweeps).
std::vector<std::pair<std::string, std::string>> flatten(const PipelineConfig& config);

}  // namespace recur3d::pipeline
