// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/scan3d.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "stages/geometry.hpp"

namespace recur3d::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCentimetre = 0.01;

std::vector<double> numbers_of(const std::string& path, std::string_view text) {
    std::vector<double> out;
    LineReader lines(text);
    std::string_view line;
    while (lines.next(line)) {
        for (const auto tok : split_tokens(line)) {
            const auto v = parse_double(tok);
            if (!v || !std::isfinite(*v))
                throw std::runtime_error(path + ": line " + std::to_string(lines.line_number()) +
                                         ": expected a number, found '" + std::string(tok) + "'");
            out.push_back(*v);
        }
    }
    return out;
}

std::string sibling(const std::string& path, const char* extension) {
    return std::filesystem::path(path).replace_extension(extension).string();
}

}  // namespace

Eigen::Matrix3d scan3d_to_world_axes() {
    Eigen::Matrix3d c;
    c << 0, 0, 1,  //
        -1, 0, 0,  //
        0, 1, 0;
    return c;
}

Eigen::Isometry3d scan3d_pose_to_world(const Eigen::Isometry3d& T_lh) {
    const Eigen::Matrix3d c = scan3d_to_world_axes();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = c * T_lh.linear() * c.transpose();
    t.translation() = c * T_lh.translation();
    return t;
}

Eigen::Isometry3d read_scan3d_pose(const std::string& path) {
    const auto v = numbers_of(path, read_file_bytes(path));
    if (v.size() != 6)
        throw std::runtime_error(path +
                                 ": expected 6 numbers (tx ty tz, then rx ry rz in degrees), "
                                 "found " +
                                 std::to_string(v.size()));
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rotation_xyz(v[3] * kPi / 180.0, v[4] * kPi / 180.0, v[5] * kPi / 180.0);
    t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return t;
}

Eigen::Isometry3d read_scan3d_frames(const std::string& path) {
    const std::string text = read_file_bytes(path);
    LineReader lines(text);
    std::string_view line, last;
    std::size_t last_no = 0;
    while (lines.next(line)) {
        if (!split_tokens(line).empty()) {
            last = line;
            last_no = lines.line_number();
        }
    }
    if (last_no == 0) throw std::runtime_error(path + ": empty file, expected lines of 16 numbers");
    const auto v = numbers_of(path, last);
    const std::string where = path + ": line " + std::to_string(last_no) + ": ";
    if (v.size() < 16)
        throw std::runtime_error(where + "expected 16 numbers (a column-major 4x4 matrix), found " +
                                 std::to_string(v.size()));
    Eigen::Matrix4d m;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m(r, c) = v[static_cast<std::size_t>(c * 4 + r)];
    if (std::abs(m(3, 0)) + std::abs(m(3, 1)) + std::abs(m(3, 2)) + std::abs(m(3, 3) - 1.0) > 1e-6)
        throw std::runtime_error(where + "expected a rigid transform with last row 0 0 0 1");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3)
        throw std::runtime_error(where +
                                 "expected an orthonormal rotation, found one off by more "
                                 "than 1e-3");
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    // .frames prints 6 digits; re-orthonormalise so that the pose is an exact rotation.
    t.linear() = nearest_rotation(r);
    t.translation() = m.topRightCorner<3, 1>();
    return t;
}

RawScan read_scan3d_raw(const std::string& path, const InputConfig& config) {
    const std::string bytes = read_file_bytes(path);
    if (bytes.empty()) throw std::runtime_error(path + ": empty file, expected lines of 'x y z'");
    const double scale = unit_scale(config, kCentimetre);
    const Eigen::Matrix3d c = scan3d_to_world_axes();

    RawScan raw;
    raw.name = file_stem(path);
    raw.source = path;
    raw.points.reserve(bytes.size() / 24);
    LineReader lines(bytes);
    std::string_view line;
    bool first = true;
    while (lines.next(line)) {
        const auto tok = split_tokens(line);
        if (tok.empty()) continue;
        // Files before 2019 start with an old "W x H" header line.
        if (first && tok.size() == 3 && (tok[1] == "x" || tok[1] == "X") && parse_size(tok[0]) &&
            parse_size(tok[2])) {
            first = false;
            continue;
        }
        first = false;
        const std::string where = path + ": line " + std::to_string(lines.line_number()) + ": ";
        if (tok.size() < 3)
            throw std::runtime_error(where + "expected at least 3 numbers (x y z), found " +
                                     std::to_string(tok.size()));
        Eigen::Vector3d p;
        for (int a = 0; a < 3; ++a) {
            const auto v = parse_double(tok[static_cast<std::size_t>(a)]);
            if (!v)
                throw std::runtime_error(where + "column " + std::to_string(a + 1) +
                                         ": expected a number, found '" +
                                         std::string(tok[static_cast<std::size_t>(a)]) + "'");
            p[a] = *v;
        }
        raw.points.push_back(c * p * scale);
    }
    if (raw.points.empty())
        throw std::runtime_error(path + ": expected lines of 'x y z', found no points");

    const bool frames = config.pose == PoseSource::kFrames;
    const std::string pose_path = sibling(path, frames ? ".frames" : ".pose");
    Eigen::Isometry3d T_lh = Eigen::Isometry3d::Identity();
    if (std::filesystem::exists(pose_path)) {
        T_lh = frames ? read_scan3d_frames(pose_path) : read_scan3d_pose(pose_path);
    } else {
        spdlog::warn("{}: no {} found, using the identity pose", path, pose_path);
    }
    raw.T_world_file = scan3d_pose_to_world(T_lh);
    raw.T_world_file.translation() *= scale;
    return raw;
}

Scan read_scan3d(const std::string& path, const InputConfig& config) {
    return finish_scan(read_scan3d_raw(path, config), config);
}

void write_scan3d(const std::string& path, const Scan& scan) {
    if (scan.points.empty())
        throw std::runtime_error(path + ": refusing to write an empty 3DTK scan (no points)");
    const Eigen::Matrix3d c = scan3d_to_world_axes();
    // Left-handed pose: T_lh = C⁻¹·T_rh·C, in centimetres.
    const Eigen::Matrix3d r = c.transpose() * scan.T_world_sensor.linear() * c;
    const Eigen::Vector3d t = c.transpose() * scan.T_world_sensor.translation() / kCentimetre;
    // R = Rx(a)·Ry(b)·Rz(g): r(0,2) = sin b, r(1,2) = −sin a cos b, r(0,1) = −cos b sin g.
    const double b = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
    const double a = std::atan2(-r(1, 2), r(2, 2));
    const double g = std::atan2(-r(0, 1), r(0, 0));
    std::string pose;
    for (const double v : {t.x(), t.y(), t.z()}) {
        append_number(pose, v);
        pose += ' ';
    }
    pose.back() = '\n';
    for (const double v : {a, b, g}) {
        append_number(pose, v * 180.0 / kPi);
        pose += ' ';
    }
    pose.back() = '\n';

    const Eigen::Isometry3d T_sensor_world = scan.T_world_sensor.inverse();
    std::string out;
    out.reserve(scan.points.size() * 40);
    for (const auto& p : scan.points) {
        const Eigen::Vector3d local =
            c.transpose() * (T_sensor_world * p.cast<double>()) / kCentimetre;
        for (int k = 0; k < 3; ++k) {
            append_number(out, local[k]);
            out += k < 2 ? ' ' : '\n';
        }
    }
    write_file_atomic(path, out);
    write_file_atomic(sibling(path, ".pose"), pose);
}

}  // namespace recur3d::io
