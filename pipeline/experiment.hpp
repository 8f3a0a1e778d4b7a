// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// One experiment = learn (or encode with a known alphabet) + instance reduction + metrics, with
// every output of the run in one folder: the unit that `reproduce` and `sweep` repeat.
//
// Outputs of experiment NAME in folder DIR, each written to a temporary name and renamed:
//   DIR/NAME_model.h5      the model file, written last: its presence means "finished"
//   DIR/NAME_recon.ply     R̂ coloured as in the paper, uncovered data points (2σ) in black
//   DIR/NAME_recon.png     a rendered view of that PLY
//   DIR/NAME_original.png  the same view of the data, coloured by height
//   DIR/NAME_words.png     a gallery of the most used words
// While learning, DIR/NAME_model.h5.ckpt holds the checkpoint; a run started again resumes from
// it, and a finished experiment (model file present and made from the same config and input) is
// not run again.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/render_command.hpp"
#include "stages/types.hpp"

namespace recur3d::pipeline {

/// Where an experiment's data comes from: a file or folder that io::read_dataset reads, or a
/// simulator preset ("preset:NAME", simulated with the config's seed and simulator section).
struct ExperimentInput {
    std::string source;         ///< path, or "preset:NAME"
    std::size_t max_scans = 0;  ///< 0 = every scan; else only the first max_scans scans
};

/// Loads (or simulates) the data. Simulated presets are cached as HDF5 data sets in
/// `cache_dir` under a name made of the preset, the seed and a hash of the simulator section,
/// so a sweep or a rerun simulates each scene once. Throws std::runtime_error naming the input.
Dataset load_experiment_input(const ExperimentInput& input,
                              const PipelineConfig& config,
                              const std::filesystem::path& cache_dir,
                              std::string* data_path);

/// One run.
struct Experiment {
    std::string name;  ///< stem of every output file; [A-Za-z0-9_.-]+
    ExperimentInput input;
    PipelineConfig config;
    std::string alphabet_model;  ///< "" = learn; else the model file whose alphabet encodes
    PictureOptions picture;      ///< view of the rendered pictures (e.g. a z slab to cut a ceiling)
    bool pictures = true;        ///< write the PLY, the pictures and the gallery
    std::size_t gallery_words = 16;
    std::size_t checkpoint_every = 25;  ///< rounds between checkpoints (0 = only on a signal)
};

/// File names of an experiment's outputs in its folder.
struct ExperimentFiles {
    std::filesystem::path model, ply, recon_png, original_png, words_png;
};
ExperimentFiles experiment_files(const std::filesystem::path& dir, const std::string& name);

/// What a run left behind.
struct ExperimentResult {
    io::ModelFile file;  ///< the model file's contents (read back if it was reused)
    ExperimentFiles files;
    std::string data_path;  ///< the data set that was modelled (cache file for presets)
    bool reused = false;    ///< the model file was there already and matched: nothing was rerun
};

/// Runs the experiment into `dir` (created), or reuses a finished one. A model file that exists
/// but was made with another config or input is an error (never overwritten silently), as is a
/// checkpoint that does not match. Interrupted (SIGINT/SIGTERM) propagates after the checkpoint
/// is written.
ExperimentResult run_experiment(const Experiment& e,
                                const std::filesystem::path& dir,
                                const std::filesystem::path& cache_dir,
                                bool show_progress);

/// Whether a config stored as YAML (a model file's) has the same effective settings as `config`:
/// compared after parsing, so keys added to the config since the file was written (which take
/// their defaults) do not count as a difference.
bool same_config(const std::string& stored_yaml, const PipelineConfig& config);

/// The run time of a model file: its "total" timing in seconds (0 if absent).
double model_runtime_s(const io::ModelFile& model);

}  // namespace recur3d::pipeline
