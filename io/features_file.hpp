// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "stages/feature_extraction.hpp"

namespace recur3d::io {

/// What a features file holds besides the features.
struct FeaturesFileInfo {
    std::string dataset_name;             ///< name of the data set the features came from
    std::vector<std::string> scan_names;  ///< one per scan
    double delta_m = 0.0;                 ///< δ the features were extracted with, metres
    int patch_size = 0;                   ///< descriptor side P
    std::string config_yaml;              ///< the full config of the run
};

/// Writes features as HDF5 ("recur3d.features" v1, schema in docs/formats.md) via PATH.tmp and
/// a rename. `scan_names` may be empty (then "scan" + index) or hold one name per scan.
void write_features_h5(const std::string& path,
                       const DatasetFeatures& features,
                       const FeaturesFileInfo& info);

/// Reads a features file; checks the format name and version first, then every shape.
DatasetFeatures read_features_h5(const std::string& path, FeaturesFileInfo* info = nullptr);

}  // namespace recur3d::io
