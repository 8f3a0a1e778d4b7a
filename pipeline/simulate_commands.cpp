// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `simulate` and `demo`.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "io/hdf5_dataset.hpp"
#include "io/ply.hpp"
#include "io/r3d_file.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/compress.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/experiment.hpp"
#include "pipeline/inspect.hpp"
#include "pipeline/paper.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/render_command.hpp"
#include "sim/simulator.hpp"
#include "stages/data_cloud.hpp"
#include "stages/likelihood.hpp"
#include "stages/metrics.hpp"

namespace recur3d::pipeline {
namespace {

struct SimulateOptions {
    std::string preset;
    std::string out;
    std::uint64_t seed = 0;
    double noise_m = 0.0;
    ConfigOptions config;
};

struct DemoOptions {
    std::string out_dir = "results/demo";
    ConfigOptions config;
};

// Simulates a preset with the config's simulator section and seed, writes it, logs the size.
Dataset simulate_and_write(const std::string& preset,
                           const PipelineConfig& config,
                           const std::string& out) {
    const auto start = std::chrono::steady_clock::now();
    const Dataset data = simulate_preset(preset, config.seed, config.simulator);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    spdlog::info("simulated {}: {} scans, {} points in {:.2f} s (seed {}, noise {} m)", preset,
                 data.scans.size(), data.total_points(), seconds, config.seed,
                 config.simulator.noise_sigma_m);
    const std::filesystem::path parent = std::filesystem::path(out).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    // The sections that can change the data (not run or render): the text of earlier versions.
    io::write_dataset_h5(out, data, result_yaml(config));
    spdlog::info("wrote {}", out);
    return data;
}

std::string preset_list() {
    std::string names;
    for (const auto& p : simulator_presets()) names += (names.empty() ? "" : ", ") + p;
    return names;
}

// The main job on the scene: compress it, decode the file, and measure the decoded points;
// the size beside the raw float32 points and their gzip.
void demo_compress(const Dataset& data,
                   const PipelineConfig& config,
                   const std::filesystem::path& dir,
                   const std::string& data_path,
                   const GlobalOptions& global) {
    const auto t0 = std::chrono::steady_clock::now();
    CompressRequest request;
    request.input_path = data_path;
    request.model_path = (dir / "corridor_person.model.h5").string();
    request.resume = ResumePolicy::kAuto;
    request.show_progress = !global.quiet;
    const CompressOutcome c = compress_dataset(data, config, request);
    const std::string r3d = (dir / "corridor_person.r3d").string();
    const std::uint64_t bytes = io::write_r3d(r3d, c.compact.file);
    const double encode_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto t1 = std::chrono::steady_clock::now();
    const Dataset decoded = decompress(io::read_r3d(r3d));
    const double decode_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    PointCloud points;
    for (const Scan& s : decoded.scans)
        points.insert(points.end(), s.points.begin(), s.points.end());
    io::write_ply((dir / "corridor_person_decoded.ply").string(), points, nullptr,
                  io::PlyEncoding::kBinaryLittleEndian);
    const DataCloud cloud(data);
    const auto sigmas = compute_sigmas(data, config.likelihood);
    const CoverageAt at1 = coverage(cloud.points(), sigmas, points, 1.0);
    const CoverageAt at2 = coverage(cloud.points(), sigmas, points, 2.0);
    const auto raw = static_cast<double>(12 * cloud.size());
    const auto gz = static_cast<double>(zlib_size(cloud_binary(cloud.points()), 6));
    std::cout << fmt::format(
        "\nCompressed {} ({} points):\n"
        "  raw float32 xyz   {:>9} bytes  100.0 %\n"
        "  gzip -6 of that   {:>9.0f} bytes  {:5.1f} %\n"
        "  recur3d .r3d      {:>9} bytes  {:5.1f} %  ({:.2f} bits a point; {})\n"
        "  decoded: {} points; inliers {:.1f} % / outliers {:.1f} % at sigma, {:.1f} % / {:.1f} % "
        "at 2 sigma (target {:.0f} % at sigma)\n"
        "  encode {:.2f} s, decode {:.3f} s\n",
        r3d, cloud.size(), 12 * cloud.size(), gz, 100.0 * gz / raw, bytes,
        100.0 * static_cast<double>(bytes) / raw,
        8.0 * static_cast<double>(bytes) / static_cast<double>(cloud.size()),
        c.instances > 0 ? fmt::format("{} instances", c.instances)
                        : std::string("every point coded directly"),
        points.size(), 100.0 * at1.inlier_rate, 100.0 * at1.outlier_rate, 100.0 * at2.inlier_rate,
        100.0 * at2.outlier_rate, 100.0 * config.codec.residual.target_inliers, encode_s, decode_s);
}

// simulate → inspect → compress → decompress → measure; then the paper's procedure: learn
// (flow graph) → reduce → evaluate → PLY + PNG → Table I comparison.
int run_demo(const DemoOptions& o, const GlobalOptions& global) {
    const PipelineConfig config = o.config.resolve();
    const std::filesystem::path dir(o.out_dir);
    check_output_folder(dir);
    const std::string data_path = (dir / "corridor_person.h5").string();
    const OutputLock lock(data_path);
    simulate_and_write("corridor_person", config, data_path);
    // Inspect what the file holds, not the in-memory copy: this also checks the file.
    const Dataset data = io::read_dataset_h5(data_path);
    std::cout << inspect_report(data, data_path) << std::flush;
    demo_compress(data, config, dir, data_path, global);
    std::cout
        << "\nThe paper's procedure on the same scene (learn an alphabet, reduce, evaluate):\n"
        << std::flush;

    Experiment run;
    run.name = "corridor_person";
    run.input.source = data_path;
    run.config = config;
    run.files.model = dir / "corridor_person_model.h5";
    run.files.ply = dir / "corridor_person_recon.ply";
    run.files.recon_png = dir / "corridor_person_recon.png";
    // Cut the ceiling (at 2.7 m in this building) so the picture shows the corridor's inside.
    run.picture.min_z_m = -1.0;
    run.picture.max_z_m = 2.2;
    run.resume = ResumePolicy::kAuto;
    run.show_progress = !global.quiet;
    const ExperimentResult result = run_experiment(run, data, data_path);

    Evaluation e;
    e.metrics = result.file.metrics;
    e.bic = BicTerms{};
    e.bic.bic = result.file.bic;
    e.bic.log_likelihood = result.file.log_likelihood;
    e.bic.k = parameter_count(result.file.metrics.word_points, result.file.metrics.instances,
                              config.likelihood);
    std::cout << "\n"
              << metrics_text(result.file, e) << "\n"
              << paper_comparison_table(result.file, kPaperSingleScene)
              << "\nInliers/outliers at sigma cannot reach the paper's once the reconstruction is "
                 "denser than the data (DESIGN.md, Metrics); compare the 2 sigma columns.\n"
              << "Outputs in " << dir.string() << "/\n";
    return 0;
}

}  // namespace

void register_simulate_commands(CLI::App& app, const GlobalOptions& global, Action& action) {
    auto sim_opts = std::make_shared<SimulateOptions>();
    CLI::App* sim = app.add_subcommand(
        "simulate", "ray-cast a built-in scene (tilting or 360° laser) into an HDF5 data set");
    sim->add_option("--preset,-p", sim_opts->preset, "scene and sensor: " + preset_list())
        ->required()
        ->check(CLI::IsMember(simulator_presets()));
    sim->add_option("--out,-o", sim_opts->out, "output HDF5 data set")->required();
    CLI::Option* seed =
        sim->add_option("--seed", sim_opts->seed, "noise seed (default: the config's seed)");
    CLI::Option* noise =
        sim->add_option("--noise", sim_opts->noise_m,
                        "range noise σ in metres (default: simulator.noise_sigma_m, 0.01)")
            ->check(CLI::Range(0.0, 1.0));
    sim_opts->config.add_to(*sim);
    sim->callback([&action, sim_opts, seed, noise] {
        const bool seed_given = seed->count() > 0;
        const bool noise_given = noise->count() > 0;
        action = [sim_opts, seed_given, noise_given] {
            PipelineConfig config = sim_opts->config.resolve();
            if (seed_given) config.seed = sim_opts->seed;
            if (noise_given) config.simulator.noise_sigma_m = sim_opts->noise_m;
            check_output_path(sim_opts->out);
            const OutputLock lock(sim_opts->out);
            simulate_and_write(sim_opts->preset, config, sim_opts->out);
            return 0;
        };
    });

    auto demo_opts = std::make_shared<DemoOptions>();
    CLI::App* demo = app.add_subcommand(
        "demo",
        "the main job on a built-in default: simulate corridor_person, learn, reduce, evaluate, "
        "write the coloured reconstruction and compare with the paper's Table I row");
    demo->add_option("--out,-o", demo_opts->out_dir, "output folder")->capture_default_str();
    demo_opts->config.add_to(*demo);
    demo->callback([&action, &global, demo_opts] {
        action = [demo_opts, &global] { return run_demo(*demo_opts, global); };
    });
}

}  // namespace recur3d::pipeline
