// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <stdexcept>

#include "codec/instance_coder.hpp"
#include "codec/residual_coder.hpp"
#include "stages/enum_names.hpp"

namespace recur3d::codec {

/// What the compact file codes besides the points it codes directly.
enum class WordMode { kLearn, kNone };
inline constexpr EnumName<WordMode> kWordModeNames[] = {{WordMode::kLearn, "learn"},
                                                        {WordMode::kNone, "none"}};
constexpr std::span<const EnumName<WordMode>> enum_names(WordMode) { return kWordModeNames; }

/// The `codec:` section of the config: how the compact file (.r3d) is made.
struct CodecConfig {
    ResidualConfig residual;            ///< rate control of the directly coded points
    InstanceQuantization quantization;  ///< steps of instance poses and word points
    /// A scan's points already explained by earlier scans' decoded points are not coded again.
    bool cross_scan = true;
    /// "learn": learn words (or use --alphabet) and code their instances; "none": every point
    /// is coded directly, no alphabet.
    WordMode words = WordMode::kLearn;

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
    }
};

}  // namespace recur3d::codec
