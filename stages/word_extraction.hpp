// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include "stages/data_cloud.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// How a word's points are taken from the data (Eq. 1).
struct WordConfig {
    bool thin_to_epsilon = false;  ///< thin each word to one point per ε-voxel of its own frame

    template <class V>
    void visit(V& v) {
        v("thin_to_epsilon", thin_to_epsilon);
    }
    void validate() const {}
};

/// The word of feature `feature` (Eq. 1): the data's points within δ of the feature point (all
/// scans, world frame, strict <), expressed in the feature's frame, in ascending data-index
/// order; with thin_epsilon_m > 0 only the lowest-index point per ε-voxel of the word frame is
/// kept. Descriptor and source are the feature's.
Word extract_word(const DataCloud& cloud,
                  const std::vector<Feature>& features,
                  std::uint32_t feature,
                  double delta_m,
                  double thin_epsilon_m = 0.0);

}  // namespace recur3d
