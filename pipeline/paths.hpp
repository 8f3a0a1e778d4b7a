// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Where the source tree is (for scripts/ and configs/) and what the run was made from, for the
// headers of the reports that reproduce and sweep write.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace recur3d::pipeline {

/// The source tree: $RECUR3D_SOURCE_DIR if set, else the folder above the executable if it
/// holds scripts/ (build/recur3d in a checkout), else the tree the binary was built from.
std::filesystem::path source_tree();

/// "COMMIT" or "COMMIT-dirty" of the source tree's git checkout, "unknown" without git.
std::string source_commit();

/// One line about the machine: CPU model, cores, memory.
std::string machine_description();

/// Checks before any work that `path` can be written: creates a missing parent folder, and
/// throws std::runtime_error naming the path if the folder is not writable.
void check_output_path(const std::string& path);

/// Runs argv[0] with the arguments (no shell); returns its exit status (-1 if it did not run).
int run_program(const std::vector<std::string>& argv);

}  // namespace recur3d::pipeline
