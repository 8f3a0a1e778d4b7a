// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Quantisation and coding of the alphabet's word points and of the model's instances.
//   Word points: on a grid of `word_step_m` in the word's own frame, each word sorted, deltas
//   coded with adaptive models.
//   Instances of one scan: the position on a fine spherical grid of the scan (steps
//   position_factor·α in angle and position_factor·tan(α/2) in log range, so the step follows σ
//   at the instance's range), instances in (row, column, range) order, each coded as the delta
//   to the previous one; the word id through an adaptive binary tree; the rotation vector on a
//   step of rotation_factor·σ(r)/δ radians (a rotation error θ moves a word point by at most
//   δ·θ), predicted from the previous instance's.
// Decoding uses det_math and fixed-order arithmetic only: the same bits on every machine.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/types.hpp"

namespace recur3d::codec {

/// Steps of the instance and word quantisation.
struct InstanceQuantization {
    double position_factor = 0.15;  ///< position steps as multiples of α and tan(α/2); > 0
    double rotation_factor = 0.15;  ///< rotation step = this · σ(range)/δ radians; > 0
    double word_step_m = 0.0;       ///< word point grid, metres; 0 = ε/2 of the run

    template <class V>
    void visit(V& v) {
        v("position_factor", position_factor);
        v("rotation_factor", rotation_factor);
        v("word_step_m", word_step_m);
    }
    void validate() const {
        if (!(position_factor > 0.0 && position_factor <= 1.0))
            throw std::invalid_argument("position_factor must be in (0, 1]");
        if (!(rotation_factor > 0.0 && rotation_factor <= 1.0))
            throw std::invalid_argument("rotation_factor must be in (0, 1]");
        if (!(word_step_m >= 0.0 && word_step_m < 1.0))
            throw std::invalid_argument("word_step_m must be in [0, 1) (0 = automatic)");
    }
};

/// The alphabet as the decoder sees it: word points only (descriptors are not needed to decode).
struct CodedAlphabet {
    std::vector<std::uint8_t> bytes;  ///< the stream
    std::uint32_t words = 0;          ///< |A|
};

/// Word points on the grid of `step_m` and coded; δ and ε go into the stream.
CodedAlphabet encode_alphabet(const Alphabet& alphabet, double step_m, double epsilon_m);

/// What decode_alphabet gives: the quantised word points, δ and ε of R̂.
struct DecodedAlphabet {
    std::vector<PointCloud> words;  ///< word points in the word frame, metres
    double delta_m = 0.0;
    double epsilon_m = 0.0;
};
/// Throws std::runtime_error if the stream is inconsistent.
DecodedAlphabet decode_alphabet(std::span<const std::uint8_t> bytes, std::uint32_t words);

/// What the instance coder needs of a scan.
struct ScanFrame {
    Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
    double alpha_rad = 0.0;     ///< the α σ uses
    double sigma_factor = 0.0;  ///< σ = sigma_factor · range
};

/// A decoded instance: word id and pose (world frame).
struct DecodedInstance {
    std::uint32_t word = 0;
    Eigen::Isometry3d T_world_word = Eigen::Isometry3d::Identity();
};

/// Codes the instances of one scan (any order; the stream sorts them). Throws
/// std::invalid_argument for a word id ≥ words.
std::vector<std::uint8_t> encode_instances(std::span<const Instance> instances,
                                           std::uint32_t words,
                                           double delta_m,
                                           const ScanFrame& scan,
                                           const InstanceQuantization& q);

/// Decodes `count` instances (in the stream's order). Throws std::runtime_error if the stream is
/// inconsistent.
std::vector<DecodedInstance> decode_instances(std::span<const std::uint8_t> bytes,
                                              std::uint32_t count,
                                              std::uint32_t words,
                                              double delta_m,
                                              const ScanFrame& scan,
                                              const InstanceQuantization& q);

/// Decoded R̂ of instances: every word point placed (fixed-order arithmetic), then one point per
/// ε-voxel, the one of the lowest (scan, instance, point) (Eq. 3); `scan_of` gives each point's
/// scan. `instances[s]` are scan s's instances.
PointCloud place_instances(const DecodedAlphabet& alphabet,
                           std::span<const std::vector<DecodedInstance>> instances,
                           std::vector<std::uint32_t>* scan_of);

}  // namespace recur3d::codec
