// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/inspect.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace recur3d::pipeline {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

/// x, or +0 if it would print as "-0.0…" with that many decimals (a report, not data).
double shown(double x, int decimals) {
    return std::abs(x) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : x;
}

std::string dropped_text(const DropCounts& d) {
    return fmt::format(
        "{} (non-finite {}, zero range {}, below min_range_m {}, beyond max_range_m {}, "
        "duplicates {})",
        d.total(), d.non_finite, d.zero_range, d.too_near, d.out_of_range, d.duplicates);
}

std::string alpha_text(const Scan& scan) {
    if (scan.alpha_h_rad <= 0.0 && scan.alpha_v_rad <= 0.0) return "unknown";
    const std::string source = scan.alpha_source.empty() ? "source unknown" : scan.alpha_source;
    return fmt::format("h {:.4f} deg, v {:.4f} deg ({})", scan.alpha_h_rad * kDegPerRad,
                       scan.alpha_v_rad * kDegPerRad, source);
}

}  // namespace

Eigen::Vector3d roll_pitch_yaw(const Eigen::Matrix3d& r) {
    // R = Rz(y)·Ry(p)·Rx(r) gives R(2,0) = −sin p, R(2,1) = cos p sin r, R(1,0) = cos p sin y.
    const double sin_pitch = std::clamp(-r(2, 0), -1.0, 1.0);
    if (std::abs(sin_pitch) > 1.0 - 1e-12) {
        // Gimbal lock: only yaw ∓ roll is defined; report it all as yaw.
        return {0.0, std::copysign(M_PI / 2, sin_pitch), std::atan2(-r(0, 1), r(1, 1))};
    }
    return {std::atan2(r(2, 1), r(2, 2)), std::asin(sin_pitch), std::atan2(r(1, 0), r(0, 0))};
}

std::string inspect_report(const Dataset& data, const std::string& path) {
    std::string out = fmt::format("{}: data set '{}', {} scan{}\n", path, data.name,
                                  data.scans.size(), data.scans.size() == 1 ? "" : "s");
    DropCounts total_dropped;
    std::size_t total_raw = 0;
    for (std::size_t i = 0; i < data.scans.size(); ++i) {
        const Scan& scan = data.scans[i];
        out += fmt::format("scan {} '{}'{}\n", i, scan.name,
                           scan.source.empty() ? "" : " from " + scan.source);
        out += fmt::format("  points   {} of {} read; dropped {}\n", scan.points.size(),
                           scan.raw_points, dropped_text(scan.dropped));
        if (scan.points.empty()) {
            out += "  bbox     (no points)\n";
        } else {
            Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
            Eigen::Vector3f hi = -lo;
            for (const auto& p : scan.points) {
                lo = lo.cwiseMin(p);
                hi = hi.cwiseMax(p);
            }
            const auto xyz = [](const Eigen::Vector3f& v) {
                return fmt::format("({:.3f}, {:.3f}, {:.3f})", shown(v.x(), 3), shown(v.y(), 3),
                                   shown(v.z(), 3));
            };
            const Eigen::Vector3f size = hi - lo;
            out += fmt::format("  bbox     min {} m, max {} m, size {:.3f} × {:.3f} × {:.3f} m\n",
                               xyz(lo), xyz(hi), size.x(), size.y(), size.z());
        }
        const Eigen::Vector3d t = scan.T_world_sensor.translation();
        const Eigen::Vector3d rpy = roll_pitch_yaw(scan.T_world_sensor.linear()) * kDegPerRad;
        out += fmt::format(
            "  sensor   at ({:.3f}, {:.3f}, {:.3f}) m, roll {:.2f} pitch {:.2f} yaw {:.2f} deg\n",
            shown(t.x(), 3), shown(t.y(), 3), shown(t.z(), 3), shown(rpy.x(), 2), shown(rpy.y(), 2),
            shown(rpy.z(), 2));
        out += fmt::format("  alpha    {}\n", alpha_text(scan));
        total_raw += scan.raw_points;
        total_dropped.non_finite += scan.dropped.non_finite;
        total_dropped.zero_range += scan.dropped.zero_range;
        total_dropped.too_near += scan.dropped.too_near;
        total_dropped.out_of_range += scan.dropped.out_of_range;
        total_dropped.duplicates += scan.dropped.duplicates;
    }
    out += fmt::format("total: {} scan{}, {} points of {} read; dropped {}\n", data.scans.size(),
                       data.scans.size() == 1 ? "" : "s", data.total_points(), total_raw,
                       dropped_text(total_dropped));
    return out;
}

std::string r3d_report(const io::R3dFile& f,
                       const std::vector<io::R3dSection>& sections,
                       std::uint64_t file_bytes,
                       const std::string& path) {
    std::uint64_t points = 0;
    for (const auto& s : f.scans) points += s.points;
    std::string out = fmt::format("{}: recur3d compact file, format version {}, written by {}\n",
                                  path, io::kR3dVersion, f.writer);
    out += fmt::format(
        "  {} scans, {} points of the original, {} bytes: {:.3f} bits a point, {:.2f} % of 12 B a "
        "point\n",
        f.scans.size(), points, file_bytes,
        points > 0 ? 8.0 * static_cast<double>(file_bytes) / static_cast<double>(points) : 0.0,
        points > 0 ? 100.0 * static_cast<double>(file_bytes) / (12.0 * static_cast<double>(points))
                   : 0.0);
    out += fmt::format("  alphabet: {} words{}\n", f.alphabet.words,
                       f.alphabet.link.empty() ? ""
                                               : fmt::format(" in {} (linked, hash {:016x})",
                                                             f.alphabet.link, f.alphabet.hash));
    out += fmt::format("  instance steps: position {}·α, rotation {}·σ/δ\n",
                       f.quantization.position_factor, f.quantization.rotation_factor);
    for (std::size_t i = 0; i < f.scans.size(); ++i) {
        const auto& s = f.scans[i];
        const Eigen::Vector3d t = s.T_world_sensor.translation();
        const Eigen::Vector3d rpy = roll_pitch_yaw(s.T_world_sensor.linear()) * kDegPerRad;
        const auto& r = f.residual[i];
        out += fmt::format(
            "  scan {} '{}': {} points, sensor at ({:.3f}, {:.3f}, {:.3f}) m, rpy ({:.2f}, {:.2f}, "
            "{:.2f}) deg, alpha {:.4f} deg\n",
            i, s.name, s.points, t.x(), t.y(), t.z(), shown(rpy.x(), 2), shown(rpy.y(), 2),
            shown(rpy.z(), 2), s.alpha_rad * kDegPerRad);
        out += fmt::format(
            "    {} instances ({} bytes); {} cells coded directly in {} bands ({} bytes), steps "
            "{:.4f} deg, log range {:.5f}\n",
            f.instances[i].count, f.instances[i].bytes.size(), r.cells(), r.bands.size(), r.bytes(),
            r.grid.azimuth_step_rad * kDegPerRad, r.grid.log_range_step);
    }
    out += "  sections (bytes incl. the 16-byte section header):\n";
    for (const auto& sec : sections)
        out += fmt::format("    {} {:>10}  {:5.1f} %\n", sec.tag, sec.bytes,
                           file_bytes > 0 ? 100.0 * static_cast<double>(sec.bytes) /
                                                static_cast<double>(file_bytes)
                                          : 0.0);
    out += "    header 12\n  config (keys that differ from the writer's defaults):\n";
    if (f.config_yaml.empty()) out += "    (none)\n";
    std::size_t at = 0;
    while (at < f.config_yaml.size()) {
        const std::size_t end = f.config_yaml.find('\n', at);
        out += "    " +
               f.config_yaml.substr(at, end == std::string::npos ? std::string::npos : end - at) +
               "\n";
        if (end == std::string::npos) break;
        at = end + 1;
    }
    return out;
}

}  // namespace recur3d::pipeline
