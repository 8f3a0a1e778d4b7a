// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `features`: feature extraction of a data set into an HDF5 features file (and a PLY to view).
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "io/dataset_reader.hpp"
#include "io/features_file.hpp"
#include "io/ply.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/progress.hpp"
#include "stages/feature_extraction.hpp"

namespace recur3d::pipeline {
namespace {

struct FeaturesOptions {
    std::string input;
    std::string out;
    std::string ply;
    ConfigOptions config;
};

void make_parent(const std::string& path) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
}

// Feature points coloured by kind: interest red, uniform green.
void write_features_ply(const std::string& path, const DatasetFeatures& features) {
    PointCloud points;
    std::vector<std::array<std::uint8_t, 3>> rgb;
    points.reserve(features.features.size());
    rgb.reserve(features.features.size());
    for (const Feature& f : features.features) {
        points.push_back(f.T_world_feature.translation().cast<float>());
        rgb.push_back(f.kind == FeatureKind::kInterest ? std::array<std::uint8_t, 3>{255, 0, 0}
                                                       : std::array<std::uint8_t, 3>{0, 200, 0});
    }
    io::write_ply(path, points, &rgb, io::PlyEncoding::kBinaryLittleEndian);
}

int run_features(const FeaturesOptions& opts) {
    const PipelineConfig config = opts.config.resolve();
    check_output_path(opts.out);
    if (!opts.ply.empty()) check_output_path(opts.ply);
    const OutputLock lock(opts.out);
    spdlog::info("config:\n{}", to_yaml(config));
    auto start = std::chrono::steady_clock::now();
    const Dataset data = io::read_dataset(opts.input, config.input);
    spdlog::info("read {}: {} scans, {} points in {:.2f} s", opts.input, data.scans.size(),
                 data.total_points(), seconds_since(start));

    start = std::chrono::steady_clock::now();
    const DatasetFeatures features = extract_features(data, config.features);
    const double seconds = seconds_since(start);
    for (std::size_t s = 0; s < data.scans.size(); ++s) {
        const FeatureCounts& c = features.scans[s];
        spdlog::info(
            "scan {} ({}): {} points, {} interest, {} uniform, normals from δ {} / view {}, "
            "{} rejected for support",
            s, data.scans[s].name, c.points, c.interest, c.uniform, c.normal_delta, c.normal_view,
            c.rejected_support);
    }
    const FeatureCounts t = features.total();
    const double rate = seconds > 0.0 ? static_cast<double>(t.points) / seconds : 0.0;
    spdlog::info(
        "features: {} ({} interest, {} uniform) from {} points in {:.3f} s ({:.0f} points/s)",
        t.features(), t.interest, t.uniform, t.points, seconds, rate);

    io::FeaturesFileInfo info;
    info.dataset_name = data.name;
    for (const Scan& s : data.scans) info.scan_names.push_back(s.name);
    info.delta_m = config.features.delta_m;
    info.patch_size = config.features.descriptor.patch_size;
    info.config_yaml = result_yaml(config);  // run and render cannot change features
    make_parent(opts.out);
    io::write_features_h5(opts.out, features, info);
    spdlog::info("wrote {}", opts.out);
    if (!opts.ply.empty()) {
        make_parent(opts.ply);
        write_features_ply(opts.ply, features);
        spdlog::info("wrote {} (interest red, uniform green)", opts.ply);
    }
    return 0;
}

}  // namespace

void register_features_commands(CLI::App& app, const GlobalOptions& /*global*/, Action& action) {
    auto opts = std::make_shared<FeaturesOptions>();
    CLI::App* cmd = app.add_subcommand(
        "features", "extract interest and uniform features with descriptors into an HDF5 file");
    cmd->add_option("--input,-i", opts->input, "data set: a scan file, folder, manifest or .h5")
        ->required();
    cmd->add_option("--out,-o", opts->out, "output features file (.h5)")->required();
    cmd->add_option("--ply", opts->ply, "also write the feature points as PLY (interest red)");
    opts->config.add_to(*cmd);
    cmd->callback([&action, opts] { action = [opts] { return run_features(*opts); }; });
}

}  // namespace recur3d::pipeline
