// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "render/palette.hpp"
#include "stages/likelihood.hpp"
#include "stages/metrics.hpp"
#include "stages/reconstruction.hpp"

namespace recur3d::pipeline {

/// A model measured against a data set (the `evaluate` command).
struct Evaluation {
    Metrics metrics;
    BicTerms bic;
    Reconstruction reconstruction;
    double seconds = 0.0;  ///< wall time of this evaluation
};

/// Rebuilds R̂ from the model's alphabet and instances (ε from the file) and computes the
/// metrics and the criterion against `data` with σ from `config` (normally the model's own).
Evaluation evaluate_model(const io::ModelFile& model,
                          const Dataset& data,
                          const PipelineConfig& config);

/// The config a model file was made with (its "config" attribute).
PipelineConfig model_config(const io::ModelFile& model, const std::string& path);

/// Colours as in the paper's figures: the most used word yellow, other words blue.
inline constexpr Rgb kMostFrequentColour = kPaperMostUsedColour;
inline constexpr Rgb kOtherWordColour = kPaperOtherColour;

/// The most used word: the largest share of R̂'s points, instances × word size (ties to the
/// lower id; render/palette.hpp says why not the instance count); kNoWord for an empty model.
std::uint32_t most_frequent_word(const Alphabet& alphabet, const Model& model);

/// R̂ coloured by `scheme` (render/palette.hpp), plus (if `uncovered` is given) those points
/// appended in black, and the legend that says what the colours mean.
struct ColouredCloud {
    PointCloud points;
    std::vector<Rgb> rgb;
    Legend legend;
};
ColouredCloud colour_reconstruction(const io::ModelFile& model,
                                    const Reconstruction& r,
                                    const PointCloud* uncovered,
                                    ColourScheme scheme);

/// Original points with no R̂ point within factor·σ_i.
PointCloud uncovered_points(const PointCloud& data,
                            std::span<const double> sigmas,
                            const PointCloud& reconstruction,
                            double sigma_factor);

/// One JSON object with the metrics (keys in docs/formats.md and the README).
std::string metrics_json(const io::ModelFile& model, const Evaluation& e);

/// A human-readable table of the same numbers.
std::string metrics_text(const io::ModelFile& model, const Evaluation& e);

}  // namespace recur3d::pipeline
