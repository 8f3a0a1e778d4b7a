// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/reconstruction.hpp"

#include <algorithm>

namespace recur3d {
double sigma_quantile(std::span<const double> sigmas, double q) {
    if (sigmas.empty()) return 0.0;
    std::vector<double> s(sigmas.begin(), sigmas.end());
    const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(s.size() - 1)));
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    return s[k];
}

double default_epsilon(double delta_m, std::span<const double> sigmas) {
    const double s5 = sigma_quantile(sigmas, 0.05);
    return s5 > 0.0 ? std::min(delta_m / 10.0, s5) : delta_m / 10.0;
}

double resolve_epsilon(const ReconstructionConfig& config,
                       double delta_m,
                       std::span<const double> sigmas) {
    return config.epsilon_m > 0.0 ? config.epsilon_m : default_epsilon(delta_m, sigmas);
}

Reconstruction reconstruct(const Alphabet& alphabet, const Model& model, double epsilon_m) {
    struct Entry {
        std::uint64_t voxel;
        std::uint64_t key;
        std::uint32_t instance;
        std::uint32_t point;
    };
    std::vector<Entry> entries;
    for (std::size_t j = 0; j < model.instances.size(); ++j) {
        const Instance& inst = model.instances[j];
        const Word& w = alphabet.words.at(inst.word);
        for (std::size_t p = 0; p < w.points.size(); ++p) {
            const auto pi = static_cast<std::uint32_t>(p);
            entries.push_back({voxel_key(place(inst.T_world_word, w.points[p]), epsilon_m),
                               contributor_key(inst.feature, pi), static_cast<std::uint32_t>(j),
                               pi});
        }
    }
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        if (a.voxel != b.voxel) return a.voxel < b.voxel;
        if (a.key != b.key) return a.key < b.key;
        return a.instance < b.instance;
    });
    Reconstruction r;
    r.epsilon_m = epsilon_m;
    for (std::size_t e = 0; e < entries.size(); ++e) {
        if (e > 0 && entries[e].voxel == entries[e - 1].voxel) continue;
        const Instance& inst = model.instances[entries[e].instance];
        r.points.push_back(
            place(inst.T_world_word, alphabet.words[inst.word].points[entries[e].point]));
        r.word.push_back(inst.word);
    }
    return r;
}

PointCloud sparsify(const PointCloud& cloud, double epsilon_m) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
        keys[i] = {voxel_key(cloud[i], epsilon_m), static_cast<std::uint32_t>(i)};
    std::sort(keys.begin(), keys.end());
    PointCloud out;
    for (std::size_t e = 0; e < keys.size(); ++e)
        if (e == 0 || keys[e].first != keys[e - 1].first) out.push_back(cloud[keys[e].second]);
    return out;
}

}  // namespace recur3d
