// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
//
// Tiny ray caster for the feature tests: oriented boxes seen from a spherical scanner, so the
// tests do not depend on the simulator. Exact geometry, optional seeded Gaussian range noise.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "stages/types.hpp"

namespace recur3d::test {

/// A box with half extents, placed by T_world_box.
struct Box {
    Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
    Eigen::Vector3d half = Eigen::Vector3d::Ones();
};

inline Box make_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double yaw = 0.0) {
    Box b;
    b.T_world_box = Eigen::Translation3d(centre) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    b.half = half;
    return b;
}

/// Nearest t > 0 of a ray (origin o, unit direction d, world frame) with the box surface.
inline double intersect(const Box& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    const Eigen::Isometry3d inv = box.T_world_box.inverse();
    const Eigen::Vector3d lo = inv * o;
    const Eigen::Vector3d ld = inv.linear() * d;
    double t0 = -std::numeric_limits<double>::infinity();
    double t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (std::abs(ld(a)) < 1e-15) {
            if (std::abs(lo(a)) > box.half(a)) return std::numeric_limits<double>::infinity();
            continue;
        }
        double ta = (-box.half(a) - lo(a)) / ld(a);
        double tb = (box.half(a) - lo(a)) / ld(a);
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t0 > t1) return std::numeric_limits<double>::infinity();
    if (t0 > 1e-9) return t0;
    if (t1 > 1e-9) return t1;  // origin inside: the exit face (rooms seen from inside)
    return std::numeric_limits<double>::infinity();
}

/// Scanner: rays over azimuth × elevation windows (radians, sensor frame) at step alpha.
struct ScanSpec {
    Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
    double alpha_rad = 0.5 * std::numbers::pi / 180.0;
    double az_min = -std::numbers::pi, az_max = std::numbers::pi;
    double el_min = -1.2, el_max = 1.2;
    double max_range = 30.0;
    double noise_m = 0.0;
    unsigned seed = 7;
};

inline Scan cast_scan(const std::vector<Box>& boxes, const ScanSpec& spec) {
    Scan scan;
    scan.name = "synthetic";
    scan.T_world_sensor = spec.T_world_sensor;
    scan.alpha_h_rad = spec.alpha_rad;
    scan.alpha_v_rad = spec.alpha_rad;
    std::mt19937 rng(spec.seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    const Eigen::Vector3d o = spec.T_world_sensor.translation();
    // Half-pixel offsets keep rays off the pixel borders of the range image.
    for (double el = spec.el_min + 0.5 * spec.alpha_rad; el < spec.el_max; el += spec.alpha_rad) {
        for (double az = spec.az_min + 0.5 * spec.alpha_rad; az < spec.az_max;
             az += spec.alpha_rad) {
            const Eigen::Vector3d ds(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                     std::sin(el));
            const Eigen::Vector3d d = spec.T_world_sensor.linear() * ds;
            double t = std::numeric_limits<double>::infinity();
            for (const Box& b : boxes) t = std::min(t, intersect(b, o, d));
            if (!(t < spec.max_range)) continue;
            if (spec.noise_m > 0.0) t += spec.noise_m * noise(rng);
            scan.points.push_back((o + t * d).cast<float>());
        }
    }
    scan.raw_points = scan.points.size();
    return scan;
}

/// A closed room 8 × 6 × 3 m (floor at z = 0) as six slabs seen from inside.
inline std::vector<Box> room() {
    const double t = 0.05;
    return {make_box({0, 0, -t}, {4 + t, 3 + t, t}),       // floor
            make_box({0, 0, 3 + t}, {4 + t, 3 + t, t}),    // ceiling
            make_box({4 + t, 0, 1.5}, {t, 3 + t, 1.5}),    // +x wall
            make_box({-4 - t, 0, 1.5}, {t, 3 + t, 1.5}),   // −x wall
            make_box({0, 3 + t, 1.5}, {4 + t, t, 1.5}),    // +y wall
            make_box({0, -3 - t, 1.5}, {4 + t, t, 1.5})};  // −y wall
}

/// An object made of boxes in its own frame (a small table-like stand with a step).
inline std::vector<Box> object_parts() {
    return {make_box({0, 0, 0.35}, {0.25, 0.15, 0.35}),         // body
            make_box({0.1, 0.0, 0.80}, {0.12, 0.12, 0.10}),     // top block, off centre
            make_box({-0.35, 0.1, 0.15}, {0.08, 0.08, 0.15})};  // side block
}

/// The object placed by T_world_object (boxes composed with the pose).
inline std::vector<Box> place(const std::vector<Box>& parts,
                              const Eigen::Isometry3d& T_world_object) {
    std::vector<Box> out = parts;
    for (Box& b : out) b.T_world_box = T_world_object * b.T_world_box;
    return out;
}

}  // namespace recur3d::test
