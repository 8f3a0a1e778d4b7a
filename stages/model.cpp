// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/model.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <string>

namespace recur3d {

double descriptor_squared_distance(std::span<const float> a, std::span<const float> b) {
    if (a.size() != b.size())
        throw std::invalid_argument("descriptor lengths differ: " + std::to_string(a.size()) +
                                    " and " + std::to_string(b.size()));
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
        s += d * d;
    }
    return s;
}

Assignment assign_words(const Alphabet& alphabet,
                        const std::vector<Feature>& features,
                        const ModelConfig& config) {
    Assignment a;
    a.word.assign(features.size(), kNoWord);
    a.squared_distance.assign(features.size(), std::numeric_limits<double>::infinity());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, features.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t f = r.begin(); f != r.end(); ++f) {
                              for (std::size_t w = 0; w < alphabet.words.size(); ++w) {
                                  const double d = descriptor_squared_distance(
                                      features[f].descriptor, alphabet.words[w].descriptor);
                                  // strict <: ties keep the lower word index
                                  if (d < a.squared_distance[f] && within_max_distance(d, config)) {
                                      a.squared_distance[f] = d;
                                      a.word[f] = static_cast<std::uint32_t>(w);
                                  }
                              }
                          }
                      });
    return a;
}

Model build_model(const Alphabet& alphabet,
                  const std::vector<Feature>& features,
                  const ModelConfig& config) {
    const Assignment a = assign_words(alphabet, features, config);
    Model m;
    for (std::size_t f = 0; f < features.size(); ++f) {
        if (a.word[f] == kNoWord) continue;
        m.instances.push_back(
            {a.word[f], features[f].T_world_feature, static_cast<std::uint32_t>(f)});
    }
    return m;
}

}  // namespace recur3d
