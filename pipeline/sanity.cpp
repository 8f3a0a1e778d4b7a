// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/sanity.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "stages/alpha_estimation.hpp"

namespace recur3d::pipeline {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr std::size_t kMaxRangeSamples = 20000;
// The α check: this many scans, this many points each (see settings_warnings).
constexpr std::size_t kAlphaCheckScans = 8;
constexpr std::size_t kAlphaCheckSamples = 500;
// δ below this many point spacings warns. The shipped real-scan configs (δ = 0.1 m) sit at
// 2.0 (KITTI) to 2.6 (PCL room) spacings and learn useful words; δ = 0.005 m on the room scan
// (0.13 spacings) gives one instance per point.
constexpr double kMinSpacings = 1.5;

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

}  // namespace

DataScale data_scale(const Dataset& data) {
    const std::size_t total = data.total_points();
    // A fixed stride over all points (deterministic, no random draw).
    const std::size_t stride = std::max<std::size_t>(1, total / kMaxRangeSamples);
    std::vector<double> ranges;
    std::vector<double> alphas;
    std::size_t index = 0;
    for (const Scan& s : data.scans) {
        const Eigen::Vector3d origin = s.T_world_sensor.translation();
        for (const Point3f& p : s.points)
            if (index++ % stride == 0) ranges.push_back((p.cast<double>() - origin).norm());
        if (s.alpha_h_rad > 0.0 && s.alpha_v_rad > 0.0)
            alphas.push_back(0.5 * (s.alpha_h_rad + s.alpha_v_rad));
    }
    DataScale scale;
    scale.median_range_m = median(std::move(ranges));
    scale.alpha_rad = median(std::move(alphas));
    scale.point_spacing_m = scale.median_range_m * std::tan(scale.alpha_rad);
    return scale;
}

std::vector<std::string> settings_warnings(const Dataset& data, const PipelineConfig& config) {
    std::vector<std::string> out;
    const DataScale scale = data_scale(data);
    const double delta = config.features.delta_m;
    if (scale.point_spacing_m > 0.0 && delta < kMinSpacings * scale.point_spacing_m)
        out.push_back(fmt::format(
            "features.delta_m = {} m is below {} point spacings ({:.3f} m at the median range "
            "{:.2f} m, alpha {:.3f} deg): a word can hardly hold more than a point, so expect "
            "about one instance per point and no compression; try delta_m >= {:.3f}",
            delta, kMinSpacings, scale.point_spacing_m, scale.median_range_m,
            scale.alpha_rad * kRadToDeg, 3.0 * scale.point_spacing_m));
    if (scale.median_range_m > 0.0 && delta > 0.5 * scale.median_range_m)
        out.push_back(fmt::format(
            "features.delta_m = {} m is more than half the median range ({:.2f} m): each word "
            "covers much of what the sensor sees, so little repeats and words fit poorly "
            "(expect few inliers); try delta_m <= {:.2f}",
            delta, scale.median_range_m, 0.5 * scale.median_range_m));
    if (data.scans.size() > 1 &&
        std::all_of(data.scans.begin(), data.scans.end(), [](const Scan& s) {
            return s.T_world_sensor.matrix() == Eigen::Isometry3d::Identity().matrix();
        }))
        out.push_back(fmt::format(
            "all {} scans are at the identity pose (a folder without poses?): they are merged as "
            "if taken from one place; give each scan's pose in a manifest (docs/formats.md) "
            "unless they really were",
            data.scans.size()));
    // A given α is checked against the points on a few scans spread over the data set, each
    // from an evenly strided sample: a warning at 50 % off needs no precise median, and the
    // check must not cost what encoding costs (with estimate_alpha's default 20,000 samples on
    // every scan it took 40 % of `compress --alphabet` on room_scan1).
    const std::size_t scans = data.scans.size();
    const std::size_t checked = std::min(scans, kAlphaCheckScans);
    for (std::size_t c = 0; c < checked; ++c) {
        const Scan& s = data.scans[c * scans / checked];
        if (s.alpha_source != "file" && s.alpha_source != "config") continue;
        const AlphaEstimate est = estimate_alpha(s, kAlphaCheckSamples);
        if (!est.valid) continue;
        const auto off = [](double given, double estimated) {
            return given > 0.0 && (estimated > 1.5 * given || estimated < given / 1.5);
        };
        if (off(s.alpha_h_rad, est.alpha_h_rad) || off(s.alpha_v_rad, est.alpha_v_rad))
            out.push_back(fmt::format(
                "scan '{}': alpha from the {} (h {:.4f} deg, v {:.4f} deg) differs from the "
                "estimate from its points (h {:.4f} deg, v {:.4f} deg) by more than 50 %; sigma "
                "and the inlier counts scale with alpha (input.alpha_h_deg, input.alpha_v_deg)",
                s.name, s.alpha_source, s.alpha_h_rad * kRadToDeg, s.alpha_v_rad * kRadToDeg,
                est.alpha_h_rad * kRadToDeg, est.alpha_v_rad * kRadToDeg));
    }
    return out;
}

void warn_about_settings(const Dataset& data, const PipelineConfig& config) {
    for (const std::string& w : settings_warnings(data, config)) spdlog::warn("{}", w);
}

}  // namespace recur3d::pipeline
