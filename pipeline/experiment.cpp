// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/experiment.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <memory>
#include <stdexcept>

#include "io/dataset_reader.hpp"
#include "io/hdf5_dataset.hpp"
#include "io/ply.hpp"
#include "io/png.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/estimate.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/learning_session.hpp"
#include "pipeline/metric_columns.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/sanity.hpp"
#include "sim/simulator.hpp"
#include "stages/data_cloud.hpp"

namespace recur3d::pipeline {
namespace {

constexpr std::string_view kPresetPrefix = "preset:";
constexpr std::string_view kRealPrefix = "real:";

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

// PLY, reconstruction and original pictures, word gallery: the ones e.files names. Written
// before the model file, so that a model file on disk always comes with its pictures.
void write_views(const Experiment& e,
                 const io::ModelFile& file,
                 const Reconstruction& r,
                 const Dataset& data,
                 const PipelineConfig& config) {
    const ExperimentFiles& files = e.files;
    if (files.ply.empty() && files.recon_png.empty() && files.original_png.empty() &&
        files.words_png.empty())
        return;
    PictureOptions picture = e.picture;
    picture.render = config.render;
    picture.sensor_z_m = mean_sensor_z(data);
    std::vector<std::string> written;
    if (!files.ply.empty() || !files.recon_png.empty() || !files.original_png.empty()) {
        const DataCloud cloud(data);
        picture.ceiling_reference = &cloud.points();  // both pictures cut at the same height
        PointCloud uncovered;
        if (e.ply_uncovered) {
            const auto sigmas = compute_sigmas(data, config.likelihood);
            // Black = data points that no R̂ point explains within one beam spacing (2σ_i).
            uncovered = uncovered_points(cloud.points(), sigmas, r.points, 2.0);
        }
        const ColouredCloud coloured = colour_reconstruction(
            file, r, e.ply_uncovered ? &uncovered : nullptr, config.render.colour);
        if (!files.ply.empty()) {
            const std::vector<std::string> comments = legend_comments(coloured.legend);
            io::write_ply(files.ply.string(), coloured.points, &coloured.rgb,
                          io::PlyEncoding::kBinaryLittleEndian, &comments);
            written.push_back(fmt::format("{} ({} points)", files.ply.filename().string(),
                                          coloured.points.size()));
        }
        if (!files.recon_png.empty()) {
            write_picture(files.recon_png,
                          render_cloud(coloured.points, coloured.rgb, picture, &coloured.legend));
            written.push_back(files.recon_png.filename().string());
        }
        if (!files.original_png.empty()) {
            write_picture(files.original_png, render_cloud(cloud.points(), {}, picture));
            written.push_back(files.original_png.filename().string());
        }
    }
    if (!files.words_png.empty()) {
        const int tile = 200;
        write_picture(files.words_png,
                      render_word_gallery(file, e.gallery_words, tile, config.render.colour));
        written.push_back(files.words_png.filename().string());
    }
    spdlog::info("{}: wrote {}", e.name, fmt::join(written, ", "));
}

// The config the run actually uses: encoding takes the feature section from the alphabet's own
// model file, since words and new features must be cut alike.
PipelineConfig effective_config(const Experiment& e, std::unique_ptr<Alphabet>& alphabet) {
    PipelineConfig config = e.config;
    if (e.alphabet_model.empty()) return config;
    const io::ModelFile source = io::read_model_alphabet(e.alphabet_model);
    config.features = model_config(source, e.alphabet_model).features;
    alphabet = std::make_unique<Alphabet>(source.alphabet);
    spdlog::info("alphabet {}: {} words, delta {} m", e.alphabet_model, alphabet->words.size(),
                 alphabet->delta_m);
    return config;
}

// The checkpoint of this run by e.resume: its path and, if the run continues from one, the
// state read from it (checked against the config and the data).
std::unique_ptr<io::Checkpoint> checkpoint_to_resume(const Experiment& e,
                                                     const std::string& path,
                                                     const PipelineConfig& config,
                                                     const Dataset& data) {
    const bool exists = std::filesystem::exists(path);
    if (e.resume == ResumePolicy::kRefuse && exists)
        throw UsageError(path +
                         " exists: an earlier run was interrupted. Continue it with --resume, "
                         "or remove the file to start afresh");
    if (e.resume == ResumePolicy::kRequire && !exists)
        throw std::runtime_error("--resume: no checkpoint at " + path);
    if (!exists) return nullptr;
    auto c = std::make_unique<io::Checkpoint>(io::read_checkpoint(path));
    check_checkpoint_matches(*c, path, config, data);
    spdlog::info("{}: resuming from {}", e.name, path);
    return c;
}

// Every file the run will write is checked (folder created, writable) and the model file claimed
// against a second process, before the input is read or anything is learned.
std::unique_ptr<OutputLock> claim_outputs(const Experiment& e) {
    if (e.files.model.empty()) throw std::invalid_argument("run_experiment: no model file");
    const ExperimentFiles& f = e.files;
    for (const auto* p :
         {&f.model, &f.checkpoint, &f.ply, &f.recon_png, &f.original_png, &f.words_png})
        if (!p->empty()) check_output_path(p->string());
    return std::make_unique<OutputLock>(f.model.string());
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
        const std::string sim_yaml = result_yaml(sim_only);
        if (!cache_dir.empty())
            path = (cache_dir / fmt::format("{}_seed{}_{:08x}.h5", preset, config.seed,
                                            text_hash(sim_yaml) & 0xffffffffULL))
                       .string();
        if (!cache_dir.empty() && std::filesystem::exists(path)) {
            data = io::read_dataset_h5(path);
        } else {
            const auto t0 = std::chrono::steady_clock::now();
            data = simulate_preset(preset, config.seed, config.simulator);
            spdlog::info(
                "simulated {}: {} scans, {} points in {:.1f} s", preset, data.scans.size(),
                data.total_points(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            if (!cache_dir.empty()) {
                std::filesystem::create_directories(cache_dir);
                io::write_dataset_h5(path, data, sim_yaml);
            }
        }
    } else {
        data = io::read_dataset(input.source, config.input);
    }
    if (input.max_scans > 0 && data.scans.size() > input.max_scans) {
        data.scans.resize(input.max_scans);
        spdlog::info("{}: using the first {} scans", input.source, input.max_scans);
    }
    if (data.scans.empty()) throw std::runtime_error("input " + input.source + ": no scans");
    if (data.total_points() == 0)
        throw std::runtime_error("input " + input.source +
                                 ": no points (every scan is empty, or the input section's gates "
                                 "dropped them all)");
    if (data_path != nullptr) *data_path = path;
    return data;
}

std::string resolve_input_source(const std::string& input,
                                 const std::filesystem::path& base_dir,
                                 const std::filesystem::path& real_data) {
    if (input.starts_with(kPresetPrefix)) return input;
    if (!real_data.empty() && input.starts_with(kRealPrefix))
        return (real_data / input.substr(kRealPrefix.size())).string();
    const std::filesystem::path p(input);
    return p.is_absolute() ? input : (base_dir / p).string();
}

ExperimentFiles experiment_files(const std::filesystem::path& dir, const std::string& name) {
    if (name.empty() || name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrs"
                                               "tuvwxyz0123456789_.-") != std::string::npos)
        throw std::runtime_error("experiment name '" + name +
                                 "': use letters, digits, '_', '.' and '-' only");
    ExperimentFiles f;
    f.model = dir / (name + "_model.h5");
    f.checkpoint = dir / (name + "_model.h5.ckpt");
    f.ply = dir / (name + "_recon.ply");
    f.recon_png = dir / (name + "_recon.png");
    f.original_png = dir / (name + "_original.png");
    f.words_png = dir / (name + "_words.png");
    return f;
}

bool same_config(const std::string& stored_yaml, const PipelineConfig& config) {
    try {
        return same_result_settings(parse_config(stored_yaml, "stored config"), config);
    } catch (const std::runtime_error&) {
        return false;  // a key that no longer exists: not the same settings
    }
}

ExperimentResult run_experiment(const Experiment& e, const std::filesystem::path& cache_dir) {
    const auto claim = claim_outputs(e);
    std::string data_path;
    const Dataset data = load_experiment_input(e.input, e.config, cache_dir, &data_path);
    return run_experiment(e, data, data_path);
}

ExperimentResult run_experiment(const Experiment& e,
                                const Dataset& data,
                                const std::string& data_path) {
    // Refused at once, not after minutes of learning at the first checkpoint or the end.
    const auto claim = e.write_outputs ? claim_outputs(e) : nullptr;
    check_estimate(
        estimate_learning(data.total_points(),
                          static_cast<unsigned>(tbb::this_task_arena::max_concurrency())),
        e.name, data_path.empty() ? e.input.source : data_path,
        "learn on fewer scans (--set input.max_scans=N), or compress without words "
        "(--set codec.words=none streams the data set)");
    ExperimentResult result;
    result.data_path = data_path;
    std::unique_ptr<Alphabet> alphabet;
    const PipelineConfig config = effective_config(e, alphabet);
    spdlog::debug("{}: effective config:\n{}", e.name, to_yaml(config));

    if (e.reuse_finished && std::filesystem::exists(e.files.model)) {
        io::ModelFile done = io::read_model_file(e.files.model.string());
        if (!same_config(done.config_yaml, config) || done.input_hash != io::dataset_hash(data))
            throw std::runtime_error(
                e.files.model.string() +
                " exists but was made with another config or input; remove it or choose another "
                "output folder");
        spdlog::info("{}: finished earlier ({}), not run again", e.name, e.files.model.string());
        result.file = std::move(done);
        result.reused = true;
        return result;
    }

    if (e.warn_settings) warn_about_settings(data, config);
    RunOptions options;
    options.input_path = data_path;
    options.show_progress = e.show_progress;
    options.fixed_alphabet = alphabet.get();
    options.metrics = e.metrics;
    options.evaluate_round = e.evaluate_round;
    std::unique_ptr<io::Checkpoint> resume;
    if (!alphabet) {  // encoding has no rounds, so nothing to checkpoint
        options.checkpoints.path = e.files.checkpoint.empty() ? e.files.model.string() + ".ckpt"
                                                              : e.files.checkpoint.string();
        options.checkpoints.every_rounds = config.run.checkpoint_every;
        options.checkpoints.resume_hint = e.resume == ResumePolicy::kAuto
                                              ? "run the same command again to continue"
                                              : "continue with --resume";
        resume = checkpoint_to_resume(e, options.checkpoints.path, config, data);
        options.checkpoints.resume = resume.get();
        if (!e.write_outputs) options.checkpoints.path.clear();  // rank 0 writes checkpoints
        install_interrupt_handlers();
        if (e.interrupt_after_round > 0)
            options.on_round = [k = e.interrupt_after_round](const RoundRecord& r,
                                                             const AlphabetLearner&) {
                if (r.round == k) std::raise(SIGINT);  // handled: stops after this round
            };
    }
    spdlog::info(
        "{}: {} {} ({} scans, {} points), delta {} m, lambda {}, criterion {}, seed {}{}", e.name,
        alphabet ? "encoding" : "learning", e.input.source.empty() ? data_path : e.input.source,
        data.scans.size(), data.total_points(), config.features.delta_m, config.likelihood.lambda,
        enum_name(config.likelihood.criterion), config.seed,
        alphabet ? fmt::format(", alphabet of {} words", alphabet->words.size())
                 : fmt::format(", {} candidates ({} per round)", config.learning.max_candidates,
                               config.learning.candidates_per_round));
    RunResult run = e.serial ? run_serial(data, config, options) : run_graph(data, config, options);
    if (e.write_outputs) {
        write_views(e, run.file, run.reconstruction, data, config);
        io::write_model_file(e.files.model.string(), run.file);
        // The model file is complete (written via .tmp and renamed): the checkpoint has served.
        if (!options.checkpoints.path.empty()) std::filesystem::remove(options.checkpoints.path);
    }
    const Metrics& m = run.file.metrics;
    spdlog::info("{}: wrote {}; features: {} ({} interest, {} uniform)", e.name,
                 e.files.model.string(), run.feature_count, run.features.interest,
                 run.features.uniform);
    if (run.file.has_metrics)
        spdlog::info(
            "{}: |A| {}, |M| {}, compression {:.1f} %, inliers/outliers {:.1f}/{:.1f} % at "
            "2 sigma ({:.1f}/{:.1f} % at sigma), {:.1f} s",
            e.name, m.alphabet_size, m.instances, 100.0 * m.compression_rate,
            100.0 * m.at_2sigma.inlier_rate, 100.0 * m.at_2sigma.outlier_rate,
            100.0 * m.at_sigma.inlier_rate, 100.0 * m.at_sigma.outlier_rate,
            model_runtime_s(run.file));
    else
        spdlog::info("{}: |A| {}, |M| {}, {:.1f} s", e.name, run.file.alphabet.words.size(),
                     run.file.model.instances.size(), model_runtime_s(run.file));
    result.file = std::move(run.file);
    result.reconstruction = std::move(run.reconstruction);
    result.features = run.features;
    result.feature_scan_begin = std::move(run.feature_scan_begin);
    return result;
}

}  // namespace recur3d::pipeline
