// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `recur3d reproduce`: the paper's Table I, its scene rebuilding and its figures from a plan
// file (configs/reproduce.yaml) that lists the experiments, one config YAML each.
//
// Plan file:
//   real_data: ../../shared/data/real   # folder of the real scans, relative to the plan file
//   quick:                              # --quick: applied to every experiment
//     set: ["learning.max_candidates=100"]
//   experiments:
//     - name: corridor_person           # output stem
//       section: "IV-A scene compression"
//       input: preset:corridor_person   # preset:NAME, real:RELATIVE (under real_data), or a path
//       config: paper_single_scene.yaml # relative to the plan file
//       set: ["features.delta_m=0.10"]  # optional overrides after the config
//       paper: single_scene             # Table I row: single_scene, corridor, outdoor; or rebuild
//       alphabet_from: NAME             # encode with that earlier experiment's alphabet
//       max_scans: 0                    # 0 = all
//       z_range: [-1.0, 2.2]            # pictures: only z in the range (default: a ceiling
//                                       # found in perspective views is cut, render/ceiling.hpp)
//       quick: {set: [...], max_scans: 3}  # extra --quick settings for this experiment
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/experiment.hpp"

namespace recur3d::pipeline {

/// Reduced budgets for --quick.
struct QuickSettings {
    std::vector<std::string> overrides;  ///< --set style assignments
    std::size_t max_scans = 0;           ///< 0 = keep the experiment's own
};

/// One experiment of the plan, as written in the file.
struct PlanEntry {
    std::string name;
    std::string section;
    std::string input;
    std::string config;  ///< resolved to an absolute path ("" = defaults)
    std::vector<std::string> overrides;
    std::string paper;
    std::string alphabet_from;
    std::size_t max_scans = 0;
    std::vector<double> z_range;
    QuickSettings quick;
};

struct Plan {
    std::filesystem::path path;
    std::filesystem::path real_data;  ///< resolved against the plan's folder
    QuickSettings quick;
    std::vector<PlanEntry> entries;
};

/// Reads and checks a plan; std::runtime_error naming the file and the entry on any problem
/// (unknown keys, duplicate names, alphabet_from naming no earlier experiment, bad paper key).
Plan load_plan(const std::filesystem::path& path);

struct ReproduceOptions {
    std::filesystem::path out;
    bool quick = false;
    bool show_progress = true;
    bool plots = true;                ///< run scripts/plot_model.py for each model
    bool pages = true;                ///< write NAME_view.html for each model (recur3d view)
    std::filesystem::path real_data;  ///< overrides the plan's real_data if not empty
};

/// One experiment's outcome in the tables.
struct ReproduceRow {
    PlanEntry entry;
    bool skipped = false;
    std::string note;           ///< why it was skipped
    ExperimentResult result;    ///< valid unless skipped
    std::size_t max_scans = 0;  ///< scans used if cut (quick runs), 0 = all
};

/// Runs every experiment of the plan into options.out and writes table1.md, table1.csv,
/// rebuild.md and plots/. Returns the rows in plan order.
std::vector<ReproduceRow> reproduce(const Plan& plan, const ReproduceOptions& options);

}  // namespace recur3d::pipeline
