// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/input_config.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// Reads one data set from a scan file (PCD, PLY, XYZ, KITTI .bin, 3DTK scanNNN.3d), a folder of
/// scans (read in name order), a YAML manifest, or an HDF5 data set. Drops non-finite, zero-range
/// and (optionally) duplicate points and counts them in Scan::dropped; fills α from the config,
/// the file, or an estimate from the data (logged). Throws std::runtime_error naming the file.
Dataset read_dataset(const std::string& path, const InputConfig& config = InputConfig{});

/// A data set opened for reading scan by scan, so that one larger than memory can stream: the
/// folder is listed, the manifest parsed or the HDF5 file opened up front, each scan read (and
/// filtered as read_dataset does) when asked for. Not thread-safe: read from one thread.
class ScanSource {
public:
    /// Throws std::runtime_error naming the path if it cannot be listed or opened.
    ScanSource(const std::string& path, const InputConfig& config = InputConfig{});
    ~ScanSource();
    /// The data set's name (file stem, folder name, manifest or HDF5 name).
    const std::string& name() const;
    /// Number of scans.
    std::size_t size() const;
    /// Scan i, read now.
    Scan read(std::size_t i) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The formats read_dataset accepts, for help texts.
std::vector<std::string> supported_formats();

}  // namespace recur3d::io
