// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/compress.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>

#include "io/model_file.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/run.hpp"
#include "stages/likelihood.hpp"

namespace recur3d::pipeline {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string compact_config_text(const PipelineConfig& config) {
    const auto defaults = flatten(PipelineConfig{});
    std::string text;
    for (const auto& [key, value] : flatten(config)) {
        const auto it = std::find_if(defaults.begin(), defaults.end(),
                                     [&](const auto& d) { return d.first == key; });
        if (it == defaults.end() || it->second != value) text += key + ": " + value + "\n";
    }
    return text;
}

CompressOutcome compress_dataset(const Dataset& data,
                                 const PipelineConfig& given,
                                 const CompressRequest& request) {
    PipelineConfig config = given;
    CompressOutcome out;
    const auto t0 = std::chrono::steady_clock::now();
    std::unique_ptr<Alphabet> known;
    if (!request.alphabet_path.empty()) {
        // As `encode`: the words were cut with their file's δ and descriptor, so the features
        // of the new data are made the same way.
        const io::ModelFile source = io::read_model_file(request.alphabet_path);
        config.features = model_config(source, request.alphabet_path).features;
        known = std::make_unique<Alphabet>(source.alphabet);
        spdlog::info("alphabet {}: {} words, delta {} m", request.alphabet_path,
                     known->words.size(), known->delta_m);
    }
    RunResult model;
    const bool use_words = known != nullptr || config.codec.words == codec::WordMode::kLearn;
    if (use_words) {
        RunOptions options;
        options.input_path = request.input_path;
        options.show_progress = request.show_progress;
        options.fixed_alphabet = known.get();
        model =
            request.serial ? run_serial(data, config, options) : run_graph(data, config, options);
    }
    out.learn_s = seconds_since(t0);

    const auto t1 = std::chrono::steady_clock::now();
    const std::vector<double> sigmas = compute_sigmas(data, config.likelihood);
    std::vector<double> alpha;
    for (const Scan& s : data.scans) alpha.push_back(sigma_alpha_rad(s, config.likelihood));
    std::vector<std::uint32_t> instance_scan;
    for (const Instance& inst : model.file.model.instances) {
        const auto it = std::upper_bound(model.feature_scan_begin.begin(),
                                         model.feature_scan_begin.end(), inst.feature);
        instance_scan.push_back(
            static_cast<std::uint32_t>(it - model.feature_scan_begin.begin() - 1));
    }
    CompactInput in;
    in.data = &data;
    in.sigmas = sigmas;
    in.sigma_alpha = alpha;
    in.lambda = config.likelihood.lambda;
    in.alphabet = use_words ? &model.file.alphabet : nullptr;
    in.model = use_words ? &model.file.model : nullptr;
    in.instance_scan = instance_scan;
    in.epsilon_m = model.file.epsilon_m;
    in.writer = std::string("recur3d ") + RECUR3D_VERSION_STRING;
    in.config_yaml = compact_config_text(config);
    out.compact = compress_model(in, config.codec);
    out.instances = model.file.model.instances.size();
    out.codec_s = seconds_since(t1);
    std::size_t inliers = 0;
    for (const auto& s : out.compact.scans) inliers += s.residual.inliers;
    out.inliers_estimate = data.total_points() > 0 ? static_cast<double>(inliers) /
                                                         static_cast<double>(data.total_points())
                                                   : 0.0;
    for (const auto& s : out.compact.scans)
        spdlog::info(
            "scan {}: {} points, {} instances ({} B), {} explained by instances, {} by earlier "
            "scans, "
            "{} coded directly ({} B, steps {}·α, {}·tan(α/2)){}",
            s.name, s.points, s.instances, s.instance_bytes, s.covered_by_instances,
            s.covered_by_earlier, s.residual.coded_points, s.residual_bytes,
            s.residual.angle_factor, s.residual.range_factor,
            s.residual.target_met ? "" : " — inlier target NOT met");
    return out;
}

}  // namespace recur3d::pipeline
