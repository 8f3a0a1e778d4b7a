// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/word_placement.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <numbers>
#include <optional>
#include <queue>
#include <string>

namespace recur3d {
namespace {

constexpr double kMaxCells = 4.0e6;  // the grid is coarsened (both axes alike) beyond this

// How far in elevation and in azimuth (radians; −1: no bound, keep the wide window) a point p
// with |p − q| ≤ reach·r_p can be from q, seen from the sensor; q at range r and elevation e
// (cos e, |sin e|). Such a p lies at an angle θ from q's direction with r_p·sin θ ≤ |p − q|,
// so sin θ ≤ reach; `eps` bounds how far a caller's q may be from its float q (and the rounding
// of the transform), which adds eps/r_p. Then |Δe| ≤ θ ≤ tan θ and, from
// 2 sin²(θ/2) = 2 sin²(Δe/2) + 2 cos e_p cos e_q sin²(Δaz/2), sin(Δaz/2) ≤ x = (θ/2) over
// √(cos e · cos(|e| + θ)), so Δaz ≤ 2·x/√(1 − x²). Near the sensor and the poles: no bound.
// Both add the error of the buckets' angles (kBucketAngleError, for q's and for p's).
struct AngleBounds {
    double elevation = -1.0, azimuth = -1.0;
};

AngleBounds angle_bounds(double reach, const Point3f& q, double r, double cos_e, double sin_e) {
    AngleBounds b;
    const double eps = 0x1p-23 * (std::abs(q.x()) + std::abs(q.y()) + std::abs(q.z())) + 1e-9;
    if (!(r > 16.0 * eps && reach < 0.5)) return b;
    const double sin_t =
        reach * (1.0 + 1e-9) + eps * (1.0 + reach) / ((r - eps) / (1.0 + reach) - eps);
    if (!(sin_t < 0.6)) return b;
    const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
    const double theta = sin_t / cos_t * (1.0 + 1e-9) + 2.0 * kBucketAngleError;
    b.elevation = theta;
    // cos(|e| + θ) = cos e·cos θ − |sin e|·sin θ at θ's bound asin(sin_t)
    const double cos_far = (cos_e * cos_t - sin_e * sin_t) * (1.0 - 1e-9);
    if (!(cos_far > 1e-6 && cos_e > 1e-6)) return b;
    const double x = 0.5 * theta / std::sqrt(cos_e * cos_far) * (1.0 + 1e-9);
    if (!(x < 0.5)) return b;
    b.azimuth = 2.0 * x / std::sqrt(1.0 - x * x) * (1.0 + 1e-9) + 2.0 * kBucketAngleError;
    return b;
}

}  // namespace

double bucket_angle(double y, double x) {
    const double ax = std::abs(x), ay = std::abs(y);
    const double hi = std::max(ax, ay), lo = std::min(ax, ay);
    if (!(hi > 0.0)) return 0.0;
    const double t = lo / hi, t2 = t * t;
    // atan t on [0, 1] by Abramowitz & Stegun 4.4.49 (|ε| ≤ 1e-8 with exact coefficients;
    // with these and the rounding the test measures below 4e-8 over all directions)
    double a =
        t *
        (0.9999993329 +
         t2 * (-0.3332985605 +
               t2 * (0.1994653599 +
                     t2 * (-0.1390853351 +
                           t2 * (0.0964200441 + t2 * (-0.0559098861 +
                                                      t2 * (0.0218612288 - 0.0040540580 * t2)))))));
    if (ay > ax) a = 0.5 * std::numbers::pi - a;
    if (x < 0.0) a = std::numbers::pi - a;
    return y < 0.0 ? -a : a;
}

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
                az[i] = bucket_angle(s.y(), s.x());
                el[i] = bucket_angle(s.z(), std::sqrt(s.x() * s.x() + s.y() * s.y()));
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
    entries_.resize(begin_[cells]);
    std::vector<std::uint32_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)  // in point order within a cell
        if (seen[i])
            entries_[fill[cell[i]]++] = {scan.points[i], static_cast<std::uint32_t>(i), sigmas[i]};
}

bool SphericalBuckets::cell_of(const Eigen::Vector3d& s, Polar& at) const {
    at.range = s.norm();
    if (!(at.range > 0.0) || !std::isfinite(at.range)) return false;
    at.horizontal = std::sqrt(s.x() * s.x() + s.y() * s.y());
    at.elevation = bucket_angle(s.z(), at.horizontal);
    at.azimuth = bucket_angle(s.y(), s.x());
    // Rows beyond the grid stay as they are (clamped far out): the visit loops clamp to it.
    at.row = static_cast<int>(
        std::clamp(std::floor((at.elevation - elevation_min_) / alpha_v_), -1.0e6, 1.0e6));
    at.col = static_cast<int>(std::floor((at.azimuth + std::numbers::pi) / alpha_h_)) % width_;
    if (at.col < 0) at.col += width_;
    return true;
}

SphericalBuckets::Window SphericalBuckets::window(const Point3f& q, double sigmas_out) const {
    Window w;
    const Eigen::Vector3d s = T_sensor_world_ * q.cast<double>();
    Polar at;
    if (!cell_of(s, at)) return w;
    // At most: the cell q is in, plus the largest σ/range over the cell sizes at q's elevation.
    const double reach = sigmas_out * sigma_per_range_;
    const double cos_e = at.horizontal / at.range;
    const int half_rows = 1 + static_cast<int>(reach / alpha_v_);
    const double col_size = alpha_h_ * std::max(cos_e, 1e-3);
    const int half_cols = std::min(1 + static_cast<int>(reach / col_size), (width_ - 1) / 2);
    int r0 = at.row - half_rows, r1 = at.row + half_rows;
    int c0 = at.col - half_cols, c1 = at.col + half_cols;
    // Narrowed to the angles such a point can have, never below one cell either side.
    const AngleBounds b = angle_bounds(reach, q, at.range, cos_e, std::abs(s.z()) / at.range);
    if (b.elevation >= 0.0) {
        const double lo = std::floor((at.elevation - b.elevation - elevation_min_) / alpha_v_);
        const double hi = std::floor((at.elevation + b.elevation - elevation_min_) / alpha_v_);
        r0 = std::max(r0, static_cast<int>(std::min<double>(at.row - 1, lo)));
        r1 = std::min(r1, static_cast<int>(std::max<double>(at.row + 1, hi)));
    }
    const double a = (at.azimuth + std::numbers::pi) / alpha_h_;
    const double d = b.azimuth / alpha_h_;
    const double turn = 2.0 * std::numbers::pi / alpha_h_;   // columns, the last partial
    if (b.azimuth >= 0.0 && a - d >= 0.0 && a + d < turn) {  // not across the seam
        c0 = std::max(c0, static_cast<int>(std::min<double>(at.col - 1, std::floor(a - d))));
        c1 = std::min(c1, static_cast<int>(std::max<double>(at.col + 1, std::floor(a + d))));
    }
    w.row_begin = std::max(0, r0);
    w.row_end = std::min(height_ - 1, r1);
    w.col_begin = c0;
    w.col_end = c1;
    return w;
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
                      const PlacementConfig& config,
                      const SphericalBuckets* given) {
    config.validate();
    if (sigmas.size() != scan.points.size())
        throw std::invalid_argument("place_words: one σ per point expected");
    Placement out;
    if (alphabet.words.empty() || features.empty() || scan.points.empty()) return out;
    for (const Feature& f : features)
        if (f.point_index >= scan.points.size())
            throw std::invalid_argument("place_words: a feature's point is not in the scan");
    std::optional<SphericalBuckets> own;
    const SphericalBuckets& buckets = given != nullptr ? *given : own.emplace(scan, sigmas);
    const Assignment a = assign_words(alphabet, features, model);
    // Each word's points farthest from its origin first: a misplaced instance misses mostly at
    // the word's rim, so a feature that does not fit is rejected after fewer of its points (on
    // 3DTK scan000 the rejected features visit 31 % fewer). Whether an instance fits and what it
    // explains (sorted below) do not depend on the order.
    std::vector<PointCloud> rim_first(alphabet.words.size());
    for (std::size_t w = 0; w < alphabet.words.size(); ++w) {
        rim_first[w] = alphabet.words[w].points;
        std::stable_sort(
            rim_first[w].begin(), rim_first[w].end(),
            [](const Point3f& x, const Point3f& y) { return x.squaredNorm() > y.squaredNorm(); });
    }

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
                const PointCloud& word = rim_first[a.word[f]];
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
                    buckets.for_each_near(
                        qf, config.fit_sigmas, [&](const SphericalBuckets::Entry& e) {
                            const double d2 = (e.point.cast<double>() - q).squaredNorm();
                            const double s2 = e.sigma * e.sigma;
                            if (d2 <= fit2 * s2) fit = true;
                            if (d2 <= cover2 * s2) hits.push_back(e.index);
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
