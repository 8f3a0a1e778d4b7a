// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>

#include "stages/types.hpp"

namespace recur3d::io {

/// Writes a data set as HDF5 (schema in docs/formats.md) via PATH.tmp and a rename.
/// config_yaml is stored as the root attribute "config" (may be empty).
void write_dataset_h5(const std::string& path, const Dataset& data, const std::string& config_yaml);

/// Reads an HDF5 data set written by write_dataset_h5; checks format name and version first.
Dataset read_dataset_h5(const std::string& path);

/// An HDF5 data set opened for reading scan by scan (a data set larger than memory streams
/// through it): the file is opened and its format checked once, each scan read on demand.
/// Not thread-safe (HDF5 is not): one reader per thread.
class H5DatasetReader {
public:
    explicit H5DatasetReader(const std::string& path);
    ~H5DatasetReader();
    H5DatasetReader(H5DatasetReader&&) noexcept;
    H5DatasetReader& operator=(H5DatasetReader&&) noexcept;
    /// The data set's name.
    const std::string& name() const;
    /// Number of scans.
    std::size_t size() const;
    /// Scan i (0-based, in group-name order), as read_dataset_h5 reads it.
    Scan read(std::size_t i) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// True if the file starts with the HDF5 signature.
bool is_hdf5_file(const std::string& path);

}  // namespace recur3d::io
