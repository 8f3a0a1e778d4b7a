// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// One experiment = learn (or encode with a known alphabet) + refinement + instance reduction +
// metrics, then the model file and its pictures. It is the one run path: `learn`, `encode`,
// `demo`, and the experiments that `reproduce` and `sweep` repeat all call run_experiment and
// differ only in the Experiment they fill in.
//
// Outputs of experiment NAME in folder DIR (experiment_files), each written to a temporary
// name and renamed:
//   DIR/NAME_model.h5      the model file, written last: its presence means "finished"
//   DIR/NAME_recon.ply     R̂ coloured as in the paper, uncovered data points (2σ) in black
//   DIR/NAME_recon.png     a rendered view of that PLY
//   DIR/NAME_original.png  the same view of the data, coloured by height
//   DIR/NAME_words.png     a gallery of the most used words
// While learning, DIR/NAME_model.h5.ckpt holds the checkpoint (ResumePolicy says what a later
// run does with it).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/render_command.hpp"
#include "pipeline/run.hpp"
#include "stages/types.hpp"

namespace recur3d::pipeline {

/// Where an experiment's data comes from: a file or folder that io::read_dataset reads, or a
/// simulator preset ("preset:NAME", simulated with the config's seed and simulator section).
struct ExperimentInput {
    std::string source;         ///< path, or "preset:NAME"
    std::size_t max_scans = 0;  ///< 0 = every scan; else only the first max_scans scans
};

/// Loads (or simulates) the data. Simulated presets are cached as HDF5 data sets in
/// `cache_dir` under a name made of the preset, the seed and a hash of the config's
/// result_yaml with only seed and simulator set, so a sweep or a rerun simulates each scene
/// once; an empty `cache_dir` simulates without caching. `data_path` receives the path that was
/// read (the cache file for presets). Throws std::runtime_error naming the input.
Dataset load_experiment_input(const ExperimentInput& input,
                              const PipelineConfig& config,
                              const std::filesystem::path& cache_dir,
                              std::string* data_path);

/// The input as ExperimentInput::source, for plan and sweep files: presets as they are,
/// "real:REL" under `real_data` (if `real_data` is not empty), absolute paths as they are and
/// other paths relative to `base_dir` (the file's folder).
std::string resolve_input_source(const std::string& input,
                                 const std::filesystem::path& base_dir,
                                 const std::filesystem::path& real_data = {});

/// What a run does with the checkpoint of an earlier, interrupted run of the same outputs.
///
/// Resume behaviour is unified here. Before, `learn` refused an existing checkpoint unless given
/// --resume, the experiments of reproduce and sweep resumed from one silently, and `demo` wrote
/// none; each had its own code for it. Now every command goes through run_experiment, which
/// checks, reads and matches checkpoints in one place (a checkpoint of other settings or input
/// is always refused and kept), and the commands differ only in this policy: `learn` keeps its
/// explicit --resume (kRefuse / kRequire), reproduce, sweep and demo resume by themselves
/// (kAuto).
enum class ResumePolicy {
    kRefuse,   ///< an existing checkpoint is a usage error: it would be lost (`learn`)
    kRequire,  ///< continue from the checkpoint, which must exist (`learn --resume`)
    kAuto,     ///< continue from a checkpoint if there is one (reproduce, sweep, demo)
};

/// File names of a run's outputs; an empty path is not written (the model file is required).
struct ExperimentFiles {
    std::filesystem::path model;         ///< the model file, written last
    std::filesystem::path checkpoint;    ///< while learning; "" = MODEL.ckpt
    std::filesystem::path ply;           ///< R̂ coloured as in the paper
    std::filesystem::path recon_png;     ///< a rendered view of the PLY's points
    std::filesystem::path original_png;  ///< the same view of the data, coloured by height
    std::filesystem::path words_png;     ///< the gallery of the most used words
};

/// The outputs of experiment `name` in `dir` (every file; see the top of this header). Throws
/// std::runtime_error unless the name is [A-Za-z0-9_.-]+.
ExperimentFiles experiment_files(const std::filesystem::path& dir, const std::string& name);

/// One run.
struct Experiment {
    std::string name;  ///< in the logs (and the stem of the files of experiment_files)
    ExperimentInput input;
    PipelineConfig config;
    std::string alphabet_model;  ///< "" = learn; else the model file whose alphabet encodes
    ExperimentFiles files;
    bool ply_uncovered = true;  ///< the PLY and its picture also hold, in black, the data points
                                ///< no R̂ point explains within one beam spacing (2σ_i)
    PictureOptions picture;     ///< view of the pictures (render settings: config.render)
    std::size_t gallery_words = 16;
    ResumePolicy resume = ResumePolicy::kAuto;
    /// A model file already at files.model, made from the same settings and input, is the
    /// result: nothing runs. One made otherwise is an error (never overwritten silently).
    /// Without it the model file is overwritten.
    bool reuse_finished = false;
    bool serial = false;  ///< run_serial instead of the flow graph (same output)
    bool metrics = true;  ///< compute the model's metrics (compress measures its file instead)
    bool show_progress = true;
    bool warn_settings = true;  ///< log settings_warnings for the data (pipeline/sanity.hpp)
    /// For tests: raise SIGINT right after this learning round, so an interruption happens at a
    /// known point (0 = never). Only for runs that checkpoint (learning, not encoding).
    std::size_t interrupt_after_round = 0;
    /// How a learning round's candidates are evaluated (empty: in this process); an MPI job
    /// shares them over its ranks (pipeline/distributed.hpp).
    RoundEvaluator evaluate_round;
    /// false: the run writes nothing (no model file, checkpoint or pictures) and claims no
    /// output; the ranks of an MPI job other than 0, which compute the same model (a checkpoint
    /// to resume from is still read).
    bool write_outputs = true;
};

/// What a run left behind.
struct ExperimentResult {
    io::ModelFile file;             ///< the model file's contents (read back if it was reused)
    Reconstruction reconstruction;  ///< R̂ (empty if reused)
    FeatureCounts features;         ///< feature totals (zero if reused)
    /// Features of scan s are [feature_scan_begin[s], feature_scan_begin[s + 1]) (empty if reused).
    std::vector<std::size_t> feature_scan_begin;
    std::string data_path;  ///< the data set that was modelled (cache file for presets)
    bool reused = false;    ///< the model file was there already and matched: nothing was rerun
};

/// Loads the input (load_experiment_input; presets cached in `cache_dir`) and runs it.
ExperimentResult run_experiment(const Experiment& e, const std::filesystem::path& cache_dir);

/// Runs the experiment on data already loaded from `data_path` (e.input is not read).
/// Interrupted (SIGINT/SIGTERM) propagates after the checkpoint is written.
ExperimentResult run_experiment(const Experiment& e,
                                const Dataset& data,
                                const std::string& data_path);

/// Whether a config stored as YAML (a model file's) gives the same numbers as `config`:
/// compared after parsing, on result_yaml, so keys added to the config since the file was
/// written (which take their defaults) and the run and render sections do not count.
bool same_config(const std::string& stored_yaml, const PipelineConfig& config);

}  // namespace recur3d::pipeline
