// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/experiment.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>

#include "io/dataset_reader.hpp"
#include "io/hdf5_dataset.hpp"
#include "io/ply.hpp"
#include "io/png.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/learning_session.hpp"
#include "pipeline/run.hpp"
#include "sim/simulator.hpp"
#include "stages/data_cloud.hpp"

namespace recur3d::pipeline {
namespace {

constexpr std::string_view kPresetPrefix = "preset:";

// FNV-1a over the text: a stable short tag for cache file names (not for security).
std::uint64_t text_hash(std::string_view text) {
    std::uint64_t h = 1469598103934665603ULL;
    for (const char c : text) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ULL;
    }
    return h;
}

void write_picture(const std::filesystem::path& path, const Image& image) {
    io::write_png(path.string(), static_cast<std::size_t>(image.width),
                  static_cast<std::size_t>(image.height), image.rgb);
}

// PLY, reconstruction and original pictures, word gallery. Written before the model file, so
// that a model file on disk always comes with its pictures.
void write_views(const Experiment& e,
                 const ExperimentFiles& files,
                 const io::ModelFile& file,
                 const Reconstruction& r,
                 const Dataset& data,
                 const PipelineConfig& config) {
    const DataCloud cloud(data);
    const auto sigmas = compute_sigmas(data, config.likelihood);
    // Black = data points that no R̂ point explains within one beam spacing (2σ_i).
    const PointCloud uncovered = uncovered_points(cloud.points(), sigmas, r.points, 2.0);
    const ColouredCloud coloured = colour_reconstruction(
        r, most_frequent_word(file.model, file.alphabet.words.size()), &uncovered);
    io::write_ply(files.ply.string(), coloured.points, &coloured.rgb,
                  io::PlyEncoding::kBinaryLittleEndian);
    write_picture(files.recon_png, render_cloud(coloured.points, coloured.rgb, e.picture));
    write_picture(files.original_png, render_cloud(cloud.points(), {}, e.picture));
    const std::size_t tile = 200;
    write_picture(files.words_png, render_word_gallery(file, e.gallery_words, tile));
    spdlog::info("{}: wrote {}, {}, {}, {}", e.name, files.ply.filename().string(),
                 files.recon_png.filename().string(), files.original_png.filename().string(),
                 files.words_png.filename().string());
}

// The config the run actually uses: encoding takes the feature section from the alphabet's own
// model file, since words and new features must be cut alike.
PipelineConfig effective_config(const Experiment& e, std::unique_ptr<Alphabet>& alphabet) {
    PipelineConfig config = e.config;
    if (e.alphabet_model.empty()) return config;
    const io::ModelFile source = io::read_model_file(e.alphabet_model);
    config.features = model_config(source, e.alphabet_model).features;
    alphabet = std::make_unique<Alphabet>(source.alphabet);
    return config;
}

}  // namespace

Dataset load_experiment_input(const ExperimentInput& input,
                              const PipelineConfig& config,
                              const std::filesystem::path& cache_dir,
                              std::string* data_path) {
    Dataset data;
    std::string path = input.source;
    if (input.source.starts_with(kPresetPrefix)) {
        const std::string preset = input.source.substr(kPresetPrefix.size());
        const auto presets = simulator_presets();
        if (std::find(presets.begin(), presets.end(), preset) == presets.end())
            throw std::runtime_error("input " + input.source + ": no such simulator preset");
        // The simulated scene depends only on the preset, the seed and the simulator section.
        PipelineConfig sim_only;
        sim_only.seed = config.seed;
        sim_only.simulator = config.simulator;
        const std::string tag = fmt::format("{}_seed{}_{:08x}.h5", preset, config.seed,
                                            text_hash(to_yaml(sim_only)) & 0xffffffffULL);
        path = (cache_dir / tag).string();
        if (std::filesystem::exists(path)) {
            data = io::read_dataset_h5(path);
        } else {
            std::filesystem::create_directories(cache_dir);
            const auto t0 = std::chrono::steady_clock::now();
            data = simulate_preset(preset, config.seed, config.simulator);
            spdlog::info(
                "simulated {}: {} scans, {} points in {:.1f} s", preset, data.scans.size(),
                data.total_points(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            io::write_dataset_h5(path, data, to_yaml(sim_only));
        }
    } else {
        data = io::read_dataset(input.source, config.input);
    }
    if (input.max_scans > 0 && data.scans.size() > input.max_scans) {
        data.scans.resize(input.max_scans);
        spdlog::info("{}: using the first {} scans", input.source, input.max_scans);
    }
    if (data.scans.empty()) throw std::runtime_error("input " + input.source + ": no scans");
    if (data_path != nullptr) *data_path = path;
    return data;
}

ExperimentFiles experiment_files(const std::filesystem::path& dir, const std::string& name) {
    ExperimentFiles f;
    f.model = dir / (name + "_model.h5");
    f.ply = dir / (name + "_recon.ply");
    f.recon_png = dir / (name + "_recon.png");
    f.original_png = dir / (name + "_original.png");
    f.words_png = dir / (name + "_words.png");
    return f;
}

bool same_config(const std::string& stored_yaml, const PipelineConfig& config) {
    try {
        return to_yaml(parse_config(stored_yaml, "stored config")) == to_yaml(config);
    } catch (const std::runtime_error&) {
        return false;  // a key that no longer exists: not the same settings
    }
}

double model_runtime_s(const io::ModelFile& model) {
    for (const auto& [stage, s] : model.timings_s)
        if (stage == "total") return s;
    return 0.0;
}

ExperimentResult run_experiment(const Experiment& e,
                                const std::filesystem::path& dir,
                                const std::filesystem::path& cache_dir,
                                bool show_progress) {
    if (e.name.empty() || e.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrs"
                                                   "tuvwxyz0123456789_.-") != std::string::npos)
        throw std::runtime_error("experiment name '" + e.name +
                                 "': use letters, digits, '_', '.' and '-' only");
    std::filesystem::create_directories(dir);
    ExperimentResult result;
    result.files = experiment_files(dir, e.name);
    std::unique_ptr<Alphabet> alphabet;
    const PipelineConfig config = effective_config(e, alphabet);
    const Dataset data = load_experiment_input(e.input, config, cache_dir, &result.data_path);

    if (std::filesystem::exists(result.files.model)) {
        io::ModelFile done = io::read_model_file(result.files.model.string());
        if (!same_config(done.config_yaml, config) || done.input_hash != io::dataset_hash(data))
            throw std::runtime_error(
                result.files.model.string() +
                " exists but was made with another config or input; remove it or choose another "
                "output folder");
        spdlog::info("{}: finished earlier ({}), not run again", e.name,
                     result.files.model.string());
        result.file = std::move(done);
        result.reused = true;
        return result;
    }

    RunOptions options;
    options.input_path = result.data_path;
    options.show_progress = show_progress;
    options.fixed_alphabet = alphabet.get();
    std::unique_ptr<io::Checkpoint> resume;
    if (!alphabet) {
        options.checkpoints.path = result.files.model.string() + ".ckpt";
        options.checkpoints.every_rounds = e.checkpoint_every;
        if (std::filesystem::exists(options.checkpoints.path)) {
            resume =
                std::make_unique<io::Checkpoint>(io::read_checkpoint(options.checkpoints.path));
            check_checkpoint_matches(*resume, options.checkpoints.path, config, data);
            options.checkpoints.resume = resume.get();
            spdlog::info("{}: resuming from {}", e.name, options.checkpoints.path);
        }
        install_interrupt_handlers();
    }
    spdlog::info("{}: {} {} ({} scans, {} points), delta {} m, lambda {}{}", e.name,
                 alphabet ? "encoding" : "learning", e.input.source, data.scans.size(),
                 data.total_points(), config.features.delta_m, config.likelihood.lambda,
                 alphabet ? fmt::format(", alphabet of {} words", alphabet->words.size())
                          : fmt::format(", {} candidates", config.learning.max_candidates));
    RunResult run = run_graph(data, config, options);
    if (e.pictures) write_views(e, result.files, run.file, run.reconstruction, data, config);
    io::write_model_file(result.files.model.string(), run.file);
    if (!options.checkpoints.path.empty()) std::filesystem::remove(options.checkpoints.path);
    const Metrics& m = run.file.metrics;
    spdlog::info(
        "{}: |A| {}, |M| {}, compression {:.1f} %, inliers/outliers {:.1f}/{:.1f} % at "
        "2 sigma, {:.1f} s",
        e.name, m.alphabet_size, m.instances, 100.0 * m.compression_rate,
        100.0 * m.at_2sigma.inlier_rate, 100.0 * m.at_2sigma.outlier_rate,
        model_runtime_s(run.file));
    result.file = std::move(run.file);
    return result;
}

}  // namespace recur3d::pipeline
