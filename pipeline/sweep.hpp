// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `recur3d sweep`: a grid over config keys on one data set, each point a full experiment
// (learn + reduce + evaluate), then one table and plots. Sweeps are meant to run unattended:
// every point's model file is its "done" marker, a point in progress resumes from its
// checkpoint, and `--shard I/N` + `--merge` split a sweep over machines or an array job.
//
// Sweep file:
//   input: preset:corridor_person     # preset:NAME or a data path (relative to this file)
//   base: paper_single_scene.yaml     # config the grid starts from (relative; optional)
//   set: ["learning.patience=50"]     # fixed overrides (optional)
//   max_scans: 0                      # 0 = every scan
//   pictures: false                   # PLY and PNGs per point (off by default: sweeps are many)
//   grid:                             # key → values; the first key varies slowest
//     features.delta_m: [0.05, 0.10, 0.15, 0.20]
//     likelihood.lambda: [0.5, 1, 2, 4]
//
// Output folder: points/pNNN_model.h5 (NNN = the point's index in grid order), data/ (the
// simulated scene), sweep.csv, sweep.md, plots/, sweep.log.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/config.hpp"
#include "pipeline/experiment.hpp"

namespace recur3d::pipeline {

/// One grid point: its name, its values per grid key, its config.
struct SweepPoint {
    std::size_t index = 0;
    std::string name;                                         ///< "p007"
    std::vector<std::pair<std::string, std::string>> values;  ///< (key, value) in grid order
    PipelineConfig config;
};

struct Sweep {
    std::filesystem::path path;
    ExperimentInput input;
    bool pictures = false;
    std::vector<std::string> keys;   ///< grid keys in order
    std::vector<SweepPoint> points;  ///< the full grid, first key slowest
};

/// Reads and checks a sweep file: unknown keys, bad grid keys or values (each point's config is
/// built and validated here) give std::runtime_error naming the file.
Sweep load_sweep(const std::filesystem::path& path);

/// Which points a shard runs: every N-th point starting at I (0 <= I < N).
struct Shard {
    std::size_t index = 0;
    std::size_t count = 1;
};
/// Parses "I/N"; std::invalid_argument otherwise.
Shard parse_shard(const std::string& text);

struct SweepOptions {
    std::filesystem::path out;
    Shard shard;
    bool show_progress = true;
    bool plots = true;
};

/// Runs the shard's points (skipping finished ones, resuming one in progress). Without sharding
/// it then writes the report (write_sweep_report). Returns the number of points run now.
std::size_t run_sweep(const Sweep& sweep, const SweepOptions& options);

/// Collects the model files of every point from `out` (and the extra folders, e.g. other
/// shards' outputs) into sweep.csv, sweep.md and plots/. A model file made with a config other
/// than its point's is an error. Returns the number of points without a model file (rows
/// marked "missing").
std::size_t write_sweep_report(const Sweep& sweep,
                               const std::filesystem::path& out,
                               const std::vector<std::filesystem::path>& extra_dirs,
                               bool plots);

}  // namespace recur3d::pipeline
