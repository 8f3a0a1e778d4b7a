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
/// throws std::runtime_error naming the path if it is a folder or its folder is not writable.
void check_output_path(const std::string& path);

/// Checks before any work that the output folder `dir` can be written: creates it if missing,
/// throws std::runtime_error naming it if it is a file or not writable.
void check_output_folder(const std::filesystem::path& dir);

/// An exclusive claim on an output file for the lifetime of the object: PATH.lock, held with
/// flock(2), so a second process writing the same output is refused at once (naming the path and
/// the holder's pid) instead of racing the first. The kernel drops the lock when its holder
/// dies, so a lock file left by a killed run does not block the next one. Nested claims on the
/// same path within one process are allowed (the outer one owns the lock).
class OutputLock {
public:
    explicit OutputLock(const std::string& path);
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;

private:
    std::string lock_path_;
    int fd_ = -1;  ///< -1: nested claim, the lock belongs to an outer OutputLock
};

/// Runs argv[0] with the arguments (no shell); returns its exit status (-1 if it did not run).
int run_program(const std::vector<std::string>& argv);

}  // namespace recur3d::pipeline
