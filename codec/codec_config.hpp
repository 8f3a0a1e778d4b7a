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

/// How compress --alphabet chooses the instances of the given words.
enum class KnownAlphabet { kPlace, kLearner };
inline constexpr EnumName<KnownAlphabet> kKnownAlphabetNames[] = {
    {KnownAlphabet::kPlace, "place"}, {KnownAlphabet::kLearner, "learner"}};
constexpr std::span<const EnumName<KnownAlphabet>> enum_names(KnownAlphabet) {
    return kKnownAlphabetNames;
}

/// The `codec:` section of the config: how the compact file (.r3d) is made.
struct CodecConfig {
    ResidualConfig residual;            ///< rate control of the directly coded points
    InstanceQuantization quantization;  ///< steps of instance poses and word points
    /// A scan's points already explained by earlier scans' decoded points are not coded again.
    /// Off by default: the holes it leaves in a scan's angular grid cost the residual coder's
    /// prediction more than the skipped points save. Measured (docs/performance.md): off is 0.6 to
    /// 9 % smaller on corridor_31, campus_360, building_100 and the posed real multi-scan sets
    /// (3DTK, PCL room), 3.7 % larger on the six unposed KITTI frames; off also keeps memory
    /// flat in the number of scans and lets scans be coded in parallel.
    bool cross_scan = false;
    /// "none": every point is coded directly, no alphabet (the default: on the real scans no
    /// learned model paid for itself, results/codecs); "learn": learn words with the bytes
    /// criterion and code their instances where that makes the file smaller. --alphabet always
    /// uses the given words.
    WordMode words = WordMode::kNone;
    /// compress learns with the bytes criterion (likelihood.criterion = bytes, window =
    /// coverage_sigmas, bits_per_point measured by coding every point directly first); false =
    /// the likelihood section as configured (e.g. the paper's BIC).
    bool bytes_criterion = true;
    /// With the bytes criterion: an instance explains a data point within this many σ_i (below 1,
    /// so the quantised instances still explain them at σ); 0.5..1.
    double coverage_sigmas = 0.9;
    /// With words = learn: the alphabet is learned on whole scans drawn from the seed until they
    /// hold at least this many points, then every scan is encoded with it on its own (memory
    /// bounded by the sample and one scan); 0 = learn on the whole data set at once.
    std::size_t learn_sample_points = 300000;
    /// compress --alphabet: "place" keeps a feature's best word where its points fit the data
    /// and the points it newly explains pay for it (stages/word_placement.hpp; no learner, a few
    /// lookups a word point); "learner": the paper's scene rebuilding, the learner with the
    /// alphabet fixed (R̂, ln L and instance reduction over every data point).
    KnownAlphabet known_alphabet = KnownAlphabet::kPlace;
    /// With place: candidate features on a cover of this radius (in δ; the learner's is
    /// features.cover.radius_factor), the share of an instance's word points that must lie
    /// within 2σ of the data, and the price of an instance in bits (its coded pose and id;
    /// measured: 43.6 bits on 3DTK scan000) against the bits a point the scan costs coded
    /// directly.
    double place_cover_factor = 1.0;
    double place_min_fit = 0.9;
    double place_instance_bits = 44.0;

    template <class V>
    void visit(V& v) {
        v("target_inliers", residual.target_inliers);
        v("band_cells", residual.band_cells);
        v("position_factor", quantization.position_factor);
        v("rotation_factor", quantization.rotation_factor);
        v("word_step_m", quantization.word_step_m);
        v("cross_scan", cross_scan);
        v("words", words);
        v("bytes_criterion", bytes_criterion);
        v("coverage_sigmas", coverage_sigmas);
        v("learn_sample_points", learn_sample_points);
        v("known_alphabet", known_alphabet);
        v("place_cover_factor", place_cover_factor);
        v("place_min_fit", place_min_fit);
        v("place_instance_bits", place_instance_bits);
    }
    void validate() const {
        residual.validate();
        quantization.validate();
        if (!(coverage_sigmas >= 0.5 && coverage_sigmas <= 1.0))
            throw std::invalid_argument("coverage_sigmas must be in [0.5, 1]");
        if (!(place_cover_factor > 0.0 && place_cover_factor <= 10.0))
            throw std::invalid_argument("place_cover_factor must be in (0, 10]");
        if (!(place_min_fit >= 0.0 && place_min_fit <= 1.0))
            throw std::invalid_argument("place_min_fit must be in [0, 1]");
        if (!(place_instance_bits > 0.0 && place_instance_bits < 1e6))
            throw std::invalid_argument("place_instance_bits must be in (0, 1e6)");
    }
};

}  // namespace recur3d::codec
