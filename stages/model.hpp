// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "stages/types.hpp"

namespace recur3d {

/// Model construction M(A, D) by best descriptor match (sec. III-C).
struct ModelConfig {
    /// A feature whose best word is farther than this (descriptor distance) gets no instance;
    /// 0 = off (every feature gets its best word, as in the paper); >= 0.
    double max_descriptor_distance = 0.0;

    template <class V>
    void visit(V& v) {
        v("max_descriptor_distance", max_descriptor_distance);
    }
    void validate() const {
        if (!(max_descriptor_distance >= 0.0 && std::isfinite(max_descriptor_distance)))
            throw std::invalid_argument("max_descriptor_distance must be >= 0 (0 = off)");
    }
};

/// Word id meaning "no word".
inline constexpr std::uint32_t kNoWord = std::numeric_limits<std::uint32_t>::max();

/// Squared Euclidean distance of two descriptors, summed in double in index order; throws
/// std::invalid_argument if the lengths differ.
double descriptor_squared_distance(std::span<const float> a, std::span<const float> b);

/// True if a feature at this squared descriptor distance may take a word under `config`.
inline bool within_max_distance(double squared_distance, const ModelConfig& config) {
    return config.max_descriptor_distance <= 0.0 ||
           squared_distance <= config.max_descriptor_distance * config.max_descriptor_distance;
}

/// Per feature: the best word (kNoWord if none) and its squared descriptor distance (+∞ if none).
struct Assignment {
    std::vector<std::uint32_t> word;
    std::vector<double> squared_distance;
};

/// Every feature's word of smallest descriptor distance, ties to the lower word index
/// (parallel over features, deterministic).
Assignment assign_words(const Alphabet& alphabet,
                        const std::vector<Feature>& features,
                        const ModelConfig& config);

/// The model: one Instance{word, T_world_word = T_world_feature, feature} per assigned
/// feature, in feature order.
Model build_model(const Alphabet& alphabet,
                  const std::vector<Feature>& features,
                  const ModelConfig& config);

}  // namespace recur3d
