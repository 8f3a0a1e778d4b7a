// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <stdexcept>
#include <string>

#include "codec/instance_coder.hpp"
#include "codec/residual_coder.hpp"

namespace recur3d::codec {

/// The `codec:` section of the config: how the compact file (.r3d) is made.
struct CodecConfig {
    ResidualConfig residual;            ///< rate control of the directly coded points
    InstanceQuantization quantization;  ///< steps of instance poses and word points
    /// A scan's points already explained by earlier scans' decoded points are not coded again.
    bool cross_scan = true;
    /// "learn": learn words (or use --alphabet) and code their instances; "none": every point
    /// is coded directly, no alphabet.
    std::string words = "learn";

    template <class V>
    void visit(V& v) {
        v("target_inliers", residual.target_inliers);
        v("band_cells", residual.band_cells);
        v("position_factor", quantization.position_factor);
        v("rotation_factor", quantization.rotation_factor);
        v("word_step_m", quantization.word_step_m);
        v("cross_scan", cross_scan);
        v("words", words);
    }
    void validate() const {
        residual.validate();
        quantization.validate();
        if (words != "learn" && words != "none")
            throw std::invalid_argument("words must be \"learn\" or \"none\"");
    }
};

}  // namespace recur3d::codec
