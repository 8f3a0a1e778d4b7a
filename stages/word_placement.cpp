// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/word_placement.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <numbers>
#include <queue>
#include <string>

namespace recur3d {
namespace {

constexpr double kMaxCells = 4.0e6;  // the grid is coarsened (both axes alike) beyond this

}  // namespace

SphericalBuckets::SphericalBuckets(const Scan& scan, std::span<const double> sigmas)
    : T_sensor_world_(scan.T_world_sensor.inverse()),
      alpha_h_(scan.alpha_h_rad),
      alpha_v_(scan.alpha_v_rad) {
    if (!(alpha_h_ > 0.0 && std::isfinite(alpha_h_)) ||
        !(alpha_v_ > 0.0 && std::isfinite(alpha_v_)))
        throw std::invalid_argument(
            "scan '" + scan.name + "': placing words needs finite alpha_h_rad and alpha_v_rad > 0");
    if (sigmas.size() != scan.points.size())
        throw std::invalid_argument("SphericalBuckets: one σ per point expected");
    const std::size_t n = scan.points.size();
    std::vector<double> az(n), el(n), range(n);
    std::vector<std::uint8_t> seen(n, 0);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const Eigen::Vector3d s = T_sensor_world_ * scan.points[i].cast<double>();
                range[i] = s.norm();
                if (!(range[i] > 0.0) || !std::isfinite(range[i])) continue;
                seen[i] = 1;
                az[i] = std::atan2(s.y(), s.x());
                el[i] = std::atan2(s.z(), std::hypot(s.x(), s.y()));
            }
        });
    double el_min = std::numbers::pi, el_max = -std::numbers::pi;
    for (std::size_t i = 0; i < n; ++i) {
        if (!seen[i]) continue;
        el_min = std::min(el_min, el[i]);
        el_max = std::max(el_max, el[i]);
        sigma_per_range_ = std::max(sigma_per_range_, sigmas[i] / range[i]);
    }
    if (el_min > el_max) el_min = el_max = 0.0;
    double width = 0.0, height = 0.0;
    for (;;) {
        width = std::max(1.0, std::ceil(2.0 * std::numbers::pi / alpha_h_ - 1e-9));
        elevation_min_ = std::floor(el_min / alpha_v_) * alpha_v_;
        height = std::floor((el_max - elevation_min_) / alpha_v_) + 1.0;
        if (width * height <= kMaxCells) break;
        alpha_h_ *= 2.0;
        alpha_v_ *= 2.0;
    }
    width_ = static_cast<int>(width);
    height_ = static_cast<int>(height);
    const std::size_t cells = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
    std::vector<std::uint32_t> cell(n, 0);
    begin_.assign(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (!seen[i]) continue;
        const int r = std::clamp(static_cast<int>(std::floor((el[i] - elevation_min_) / alpha_v_)),
                                 0, height_ - 1);
        int c = static_cast<int>(std::floor((az[i] + std::numbers::pi) / alpha_h_)) % width_;
        if (c < 0) c += width_;
        cell[i] = static_cast<std::uint32_t>(r * width_ + c);
        ++begin_[cell[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) begin_[c + 1] += begin_[c];
    index_.resize(begin_[cells]);
    std::vector<std::uint32_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)  // in point order within a cell
        if (seen[i]) index_[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
}

bool SphericalBuckets::cell_of(const Eigen::Vector3d& s, int& row, int& col, double& elev) const {
    const double range = s.norm();
    if (!(range > 0.0) || !std::isfinite(range)) return false;
    elev = std::atan2(s.z(), std::hypot(s.x(), s.y()));
    // Rows beyond the grid stay as they are (clamped far out): the visit loops clamp to it.
    row =
        static_cast<int>(std::clamp(std::floor((elev - elevation_min_) / alpha_v_), -1.0e6, 1.0e6));
    col = static_cast<int>(std::floor((std::atan2(s.y(), s.x()) + std::numbers::pi) / alpha_h_)) %
          width_;
    if (col < 0) col += width_;
    return true;
}

std::uint32_t min_gain(const PlacementConfig& config) {
    return static_cast<std::uint32_t>(std::floor(config.bits_per_instance / config.bits_per_point) +
                                      1.0);
}

Placement place_words(const Scan& scan,
                      std::span<const double> sigmas,
                      const std::vector<Feature>& features,
                      const Alphabet& alphabet,
                      const ModelConfig& model,
                      const PlacementConfig& config) {
    config.validate();
    if (sigmas.size() != scan.points.size())
        throw std::invalid_argument("place_words: one σ per point expected");
    Placement out;
    if (alphabet.words.empty() || features.empty() || scan.points.empty()) return out;
    for (const Feature& f : features)
        if (f.point_index >= scan.points.size())
            throw std::invalid_argument("place_words: a feature's point is not in the scan");
    const Assignment a = assign_words(alphabet, features, model);
    const SphericalBuckets buckets(scan, sigmas);

    // Per feature (slot f, so the result does not depend on the thread count): whether its
    // instance fits, and the data points it explains.
    std::vector<std::vector<std::uint32_t>> explains(features.size());
    std::vector<std::uint8_t> fits(features.size(), 0);
    const double fit2 = config.fit_sigmas * config.fit_sigmas;
    const double cover2 = config.coverage_sigmas * config.coverage_sigmas;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, features.size(), 16),
        [&](const tbb::blocked_range<std::size_t>& range) {
            std::vector<std::uint32_t> hits;
            for (std::size_t f = range.begin(); f != range.end(); ++f) {
                if (a.word[f] == kNoWord) continue;
                const PointCloud& word = alphabet.words[a.word[f]].points;
                if (word.empty()) continue;
                const auto allowed_misses = static_cast<std::size_t>(
                    std::floor((1.0 - config.min_fit) * static_cast<double>(word.size())));
                const Eigen::Isometry3d& T = features[f].T_world_feature;
                std::size_t misses = 0;
                hits.clear();
                bool rejected = false;
                for (const Point3f& wp : word) {
                    const Eigen::Vector3d q = T * wp.cast<double>();
                    const Point3f qf = q.cast<float>();
                    bool fit = false;
                    buckets.for_each_near(qf, config.fit_sigmas, [&](std::uint32_t i) {
                        const double d2 = (scan.points[i].cast<double>() - q).squaredNorm();
                        const double s2 = sigmas[i] * sigmas[i];
                        if (d2 <= fit2 * s2) fit = true;
                        if (d2 <= cover2 * s2) hits.push_back(i);
                    });
                    if (!fit && ++misses > allowed_misses) {
                        rejected = true;
                        break;
                    }
                }
                if (rejected) continue;
                std::sort(hits.begin(), hits.end());
                hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
                explains[f] = hits;
                fits[f] = 1;
            }
        });
    out.candidates = static_cast<std::size_t>(
        std::count_if(a.word.begin(), a.word.end(), [](std::uint32_t w) { return w != kNoWord; }));
    out.fitting = static_cast<std::size_t>(std::count(fits.begin(), fits.end(), 1));

    // Lazy greedy: a stored gain only overstates the gain now (explained sets only grow), so an
    // entry whose recount still equals its stored gain is the largest.
    const std::uint32_t least = min_gain(config);
    using Entry = std::pair<std::uint32_t, std::uint32_t>;  // gain, feature
    auto later = [](const Entry& x, const Entry& y) {
        return x.first != y.first ? x.first < y.first : x.second > y.second;
    };
    std::priority_queue<Entry, std::vector<Entry>, decltype(later)> queue(later);
    for (std::size_t f = 0; f < features.size(); ++f)
        if (fits[f] && explains[f].size() >= least)
            queue.emplace(static_cast<std::uint32_t>(explains[f].size()),
                          static_cast<std::uint32_t>(f));
    std::vector<std::uint8_t> explained(scan.points.size(), 0);
    while (!queue.empty()) {
        const auto [stored, f] = queue.top();
        queue.pop();
        std::uint32_t now = 0;
        for (const std::uint32_t i : explains[f]) now += explained[i] == 0 ? 1 : 0;
        if (now < stored) {
            if (now >= least) queue.emplace(now, f);
            continue;
        }
        for (const std::uint32_t i : explains[f]) explained[i] = 1;
        out.instances.push_back({a.word[f], features[f].T_world_feature, f});
        out.gain.push_back(now);
        out.explained += now;
    }
    return out;
}

}  // namespace recur3d
