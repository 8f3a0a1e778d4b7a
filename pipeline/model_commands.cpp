// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `learn`, `encode`, `reconstruct` and `evaluate`.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "io/dataset_reader.hpp"
#include "io/model_file.hpp"
#include "io/ply.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/experiment.hpp"
#include "pipeline/export.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/render_command.hpp"
#include "stages/data_cloud.hpp"

namespace recur3d::pipeline {
namespace {

struct ModelCommandOptions {
    ConfigOptions config;
    std::string input;
    std::string out;
    std::string alphabet;
    std::string model;
    std::string ply;
    std::uint64_t seed = 0;
    bool seed_given = false;
    bool serial = false;
    bool json = false;
    bool plain = false;           // reconstruct: no colours
    std::string colour = "word";  // reconstruct: render/palette.hpp's ColourScheme
    std::string checkpoint;       // "" = OUT.ckpt
    std::size_t checkpoint_every = RunConfig{}.checkpoint_every;
    bool checkpoint_every_given = false;
    bool resume = false;
    std::size_t interrupt_after_round = 0;
};

Dataset load_input(const std::string& path, const PipelineConfig& config) {
    Dataset data = io::read_dataset(path, config.input);
    spdlog::info("read {}: {} scans, {} points", path, data.scans.size(), data.total_points());
    // Refused here, naming the input, rather than deep in the learner (issue 14).
    if (data.scans.empty()) throw std::runtime_error(path + ": no scans");
    if (data.total_points() == 0)
        throw std::runtime_error(
            path +
            ": no points (every scan is empty, or the input section's gates dropped them all)");
    return data;
}

// In the format the extension names; colours and what they mean (PLY only) unless plain.
void write_reconstruction(const std::string& path,
                          const io::ModelFile& model,
                          const Reconstruction& r,
                          const PointCloud* uncovered,
                          ColourScheme scheme) {
    const auto coloured = colour_reconstruction(model, r, uncovered, scheme);
    const bool plain = scheme == ColourScheme::kPlain;
    const std::vector<std::string> comments = legend_comments(coloured.legend);
    export_cloud(path, coloured.points, plain ? nullptr : &coloured.rgb, model.config_yaml,
                 plain ? nullptr : &comments);
    spdlog::info("wrote {} ({} points)", path, coloured.points.size());
}

// `learn` and `encode`: the config from the command line, then run_experiment.
int run_learn_or_encode(const ModelCommandOptions& o, const GlobalOptions& global, bool encode) {
    Experiment e;
    e.config = o.config.resolve();
    if (o.seed_given) e.config.seed = o.seed;
    if (o.checkpoint_every_given) e.config.run.checkpoint_every = o.checkpoint_every;
    if (encode) {
        // The alphabet's words were cut with its own δ and descriptor; features of the new data
        // must be made the same way (run_experiment takes the feature section from the
        // alphabet's file), and without --config/--set the whole config is the alphabet's.
        if (o.config.config_paths.empty() && o.config.overrides.empty())
            e.config = model_config(io::read_model_file(o.alphabet), o.alphabet);
        e.alphabet_model = o.alphabet;
    }
    e.name = std::filesystem::path(o.out).filename().string();
    e.input.source = o.input;
    e.files.model = o.out;
    e.files.checkpoint = o.checkpoint;
    e.files.ply = o.ply;
    e.ply_uncovered = false;  // the reconstruction alone (reconstruct --input adds the rest)
    e.resume = o.resume ? ResumePolicy::kRequire : ResumePolicy::kRefuse;
    e.serial = o.serial;
    e.show_progress = !global.quiet;
    e.interrupt_after_round = o.interrupt_after_round;
    run_experiment(e, {});
    return 0;
}

int run_reconstruct(const ModelCommandOptions& o) {
    const ColourScheme scheme =
        o.plain ? ColourScheme::kPlain : parse_enum<ColourScheme>(o.colour).value();
    check_export_format(o.out);
    check_output_path(o.out);
    const OutputLock lock(o.out);
    const io::ModelFile model = io::read_model_file(o.model);
    const Reconstruction r = reconstruct(model.alphabet, model.model, model.epsilon_m);
    if (o.input.empty()) {
        write_reconstruction(o.out, model, r, nullptr, scheme);
        return 0;
    }
    const PipelineConfig config = model_config(model, o.model);
    const Dataset data = load_input(o.input, config);
    const DataCloud cloud(data);
    const auto sigmas = compute_sigmas(data, config.likelihood);
    // Black = original points no R̂ point explains within one beam spacing (2σ_i).
    const PointCloud uncovered = uncovered_points(cloud.points(), sigmas, r.points, 2.0);
    write_reconstruction(o.out, model, r, &uncovered, scheme);
    return 0;
}

int run_evaluate(const ModelCommandOptions& o) {
    const io::ModelFile model = io::read_model_file(o.model);
    PipelineConfig config = model_config(model, o.model);
    if (!o.config.config_paths.empty() || !o.config.overrides.empty()) {
        const PipelineConfig given = o.config.resolve();
        config.input = given.input;  // how to read the data may differ; σ and metrics may not
    }
    const Dataset data = load_input(o.input, config);
    if (io::dataset_hash(data) != model.input_hash)
        spdlog::warn(
            "{} is not the input the model was made from ({}); the instances were "
            "placed for that data",
            o.input, model.input_path);
    const Evaluation e = evaluate_model(model, data, config);
    std::cout << (o.json ? metrics_json(model, e) : metrics_text(model, e));
    return 0;
}

}  // namespace

void register_model_commands(CLI::App& app, const GlobalOptions& global, Action& action) {
    auto o = std::make_shared<ModelCommandOptions>();

    auto* learn = app.add_subcommand("learn", "learn an alphabet and a model from a data set");
    learn->add_option("--input,-i", o->input, "data set (any supported format)")->required();
    learn->add_option("--out,-o", o->out, "model file to write (.h5)")->required();
    learn->add_option("--seed", o->seed, "seed of the candidate draws (overrides the config)")
        ->each([o](const std::string&) { o->seed_given = true; });
    learn->add_option("--ply", o->ply, "also write the coloured reconstruction as PLY");
    learn->add_flag("--serial", o->serial, "run the serial driver instead of the flow graph");
    learn->add_option("--checkpoint", o->checkpoint, "checkpoint file (default OUT.ckpt)");
    learn
        ->add_option("--checkpoint-every", o->checkpoint_every,
                     "write the checkpoint every N rounds (0 = only on SIGINT/SIGTERM; overrides "
                     "run.checkpoint_every)")
        ->each([o](const std::string&) { o->checkpoint_every_given = true; });
    learn->add_flag("--resume", o->resume, "continue an interrupted run from its checkpoint");
    // For tests (not in --help): stop as if SIGINT arrived right after learning round N, so
    // an interrupted run can be checked without racing a timer.
    learn
        ->add_option("--interrupt-after-round", o->interrupt_after_round,
                     "raise SIGINT after learning round N")
        ->check(CLI::PositiveNumber)
        ->group("");
    o->config.add_to(*learn);
    learn->callback([o, &global, &action] {
        action = [o, &global] { return run_learn_or_encode(*o, global, false); };
    });

    auto* encode = app.add_subcommand(
        "encode", "model a data set with a known alphabet (the paper's scene rebuilding)");
    encode->add_option("--alphabet,-a", o->alphabet, "model file whose alphabet to use")
        ->required()
        ->check(CLI::ExistingFile);
    encode->add_option("--input,-i", o->input, "data set to encode")->required();
    encode->add_option("--out,-o", o->out, "model file to write (.h5)")->required();
    encode->add_option("--ply", o->ply, "also write the coloured reconstruction as PLY");
    encode->add_flag("--serial", o->serial, "run the serial driver instead of the flow graph");
    o->config.add_to(*encode);
    encode->callback([o, &global, &action] {
        action = [o, &global] { return run_learn_or_encode(*o, global, true); };
    });

    auto* recon = app.add_subcommand(
        "reconstruct", "write the reconstruction R^ (coloured PLY, or PCD, XYZ, HDF5 points)");
    recon->add_option("--model,-m", o->model, "model file")->required()->check(CLI::ExistingFile);
    recon->add_option("--out,-o", o->out, "file to write: " + export_formats())->required();
    recon
        ->add_option("--colour,--color", o->colour,
                     "PLY colours: word (the 7 words with the largest share of points in the "
                     "palette, the rest grey), paper (the most used word yellow, the rest blue), "
                     "height, or plain (no colours); the legend goes in the header comments")
        ->check(CLI::IsMember({"word", "paper", "height", "plain"}));
    recon->add_flag("--plain", o->plain, "plain points: no colours (= --colour plain)");
    recon->add_option("--input,-i", o->input,
                      "original data: points not covered within 2 sigma are added in black");
    recon->callback([o, &action] { action = [o] { return run_reconstruct(*o); }; });

    auto* eval = app.add_subcommand("evaluate", "metrics of a model against a data set");
    eval->add_option("--model,-m", o->model, "model file")->required()->check(CLI::ExistingFile);
    eval->add_option("--input,-i", o->input, "the data set")->required();
    eval->add_flag("--json", o->json, "one JSON object instead of a table");
    o->config.add_to(*eval);
    eval->callback([o, &action] { action = [o] { return run_evaluate(*o); }; });
}

}  // namespace recur3d::pipeline
