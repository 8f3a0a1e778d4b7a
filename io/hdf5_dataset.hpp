// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "stages/types.hpp"

namespace recur3d::io {

/// Writes a data set as HDF5 (schema in docs/formats.md) via PATH.tmp and a rename.
/// config_yaml is stored as the root attribute "config" (may be empty).
void write_dataset_h5(const std::string& path, const Dataset& data, const std::string& config_yaml);

/// Reads an HDF5 data set written by write_dataset_h5; checks format name and version first.
Dataset read_dataset_h5(const std::string& path);

/// True if the file starts with the HDF5 signature.
bool is_hdf5_file(const std::string& path);

}  // namespace recur3d::io
