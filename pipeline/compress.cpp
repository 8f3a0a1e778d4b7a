// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/compress.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "stages/likelihood.hpp"

namespace recur3d::pipeline {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::size_t section_bytes(const CompactResult& r, const std::string& tag) {
    for (const auto& s : r.sections)
        if (s.tag == tag) return s.bytes;
    return 0;
}

}  // namespace

std::string compact_config_text(const PipelineConfig& config) {
    const auto defaults = flatten(PipelineConfig{});
    std::string text;
    for (const auto& [key, value] : flatten(config)) {
        const auto it = std::find_if(defaults.begin(), defaults.end(),
                                     [&key = key](const auto& d) { return d.first == key; });
        if (it == defaults.end() || it->second != value) text += key + ": " + value + "\n";
    }
    return text;
}

CompressOutcome compress_dataset(const Dataset& data,
                                 const PipelineConfig& config,
                                 const CompressRequest& request) {
    CompressOutcome out;
    const std::vector<double> sigmas = compute_sigmas(data, config.likelihood);
    std::vector<double> alpha;
    for (const Scan& s : data.scans) alpha.push_back(sigma_alpha_rad(s, config.likelihood));
    CompactInput in;
    in.data = &data;
    in.sigmas = sigmas;
    in.sigma_alpha = alpha;
    in.lambda = config.likelihood.lambda;
    in.writer = std::string("recur3d ") + RECUR3D_VERSION_STRING;
    in.config_yaml = compact_config_text(config);

    // Every point coded directly: the price of a point for the bytes criterion, and the file
    // any model must beat.
    auto t0 = std::chrono::steady_clock::now();
    CompactResult direct = compress_model(in, config.codec);
    out.codec_s = seconds_since(t0);
    out.direct_bytes = direct.bytes.size();
    const std::size_t n = data.total_points();
    out.bits_per_point_direct =
        n > 0 ? 8.0 * static_cast<double>(section_bytes(direct, "RESI")) / static_cast<double>(n)
              : 0.0;
    const bool use_words =
        !request.alphabet_path.empty() || config.codec.words == codec::WordMode::kLearn;
    if (!use_words) {
        out.compact = std::move(direct);
    } else {
        Experiment e;
        e.name = "compress";
        e.config = config;
        if (config.codec.bytes_criterion) {
            e.config.likelihood.criterion = Criterion::kBytes;
            e.config.likelihood.window_sigmas = config.codec.coverage_sigmas;
            e.config.likelihood.bits_per_point = std::max(out.bits_per_point_direct, 0.01);
        }
        e.input.source = request.input_path;
        e.alphabet_model = request.alphabet_path;
        e.files.model = request.model_path;
        e.resume = request.resume;
        e.serial = request.serial;
        e.show_progress = request.show_progress;
        e.metrics = false;  // the compact file is measured, not the model
        t0 = std::chrono::steady_clock::now();
        const ExperimentResult model = run_experiment(e, data, request.input_path);
        out.learn_s = seconds_since(t0);
        std::vector<std::uint32_t> instance_scan;
        for (const Instance& inst : model.file.model.instances) {
            const auto it = std::upper_bound(model.feature_scan_begin.begin(),
                                             model.feature_scan_begin.end(), inst.feature);
            instance_scan.push_back(
                static_cast<std::uint32_t>(it - model.feature_scan_begin.begin() - 1));
        }
        in.alphabet = &model.file.alphabet;
        in.model = &model.file.model;
        in.instance_scan = instance_scan;
        in.epsilon_m = model.file.epsilon_m;
        t0 = std::chrono::steady_clock::now();
        CompactResult with_words = compress_model(in, config.codec);
        out.codec_s += seconds_since(t0);
        spdlog::info(
            "compress: {} words, {} instances: {} bytes; every point coded directly: {} bytes",
            model.file.alphabet.words.size(), model.file.model.instances.size(),
            with_words.bytes.size(), direct.bytes.size());
        // The least rate found: a learned model that does not pay for itself is not used; a given
        // alphabet (--alphabet) is, as asked.
        if (!request.alphabet_path.empty() || with_words.bytes.size() < direct.bytes.size()) {
            out.compact = std::move(with_words);
            out.instances = model.file.model.instances.size();
        } else {
            out.words_dropped = !model.file.model.instances.empty();
            out.compact = std::move(direct);
        }
    }
    std::size_t inliers = 0;
    for (const auto& s : out.compact.scans) inliers += s.residual.inliers;
    out.inliers_estimate = n > 0 ? static_cast<double>(inliers) / static_cast<double>(n) : 0.0;
    for (const auto& s : out.compact.scans)
        spdlog::info(
            "scan {}: {} points, {} instances ({} B), {} explained by instances, {} by earlier "
            "scans, {} coded directly ({} B, steps {}·α, {}·tan(α/2)){}",
            s.name, s.points, s.instances, s.instance_bytes, s.covered_by_instances,
            s.covered_by_earlier, s.residual.coded_points, s.residual_bytes,
            s.residual.angle_factor, s.residual.range_factor,
            s.residual.target_met ? "" : " — inlier target NOT met");
    return out;
}

}  // namespace recur3d::pipeline
