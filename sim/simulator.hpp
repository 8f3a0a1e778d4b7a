// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/sim_scene.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Sensor settings shared by every preset (the YAML section `simulator`).
struct SimulatorConfig {
    double noise_sigma_m = 0.01;  ///< std. dev. of the Gaussian range noise, metres; [0, 1]
    double min_range_m = 0.1;     ///< returns closer than this are dropped, metres; >= 0
    double max_range_m = 50.0;    ///< no return from surfaces at or beyond this, metres; > min
    double alpha_h_deg = 0.5;     ///< step between rays along azimuth, degrees; (0, 10]
    double alpha_v_deg = 0.5;     ///< step between rays along elevation (tilt), degrees; (0, 10]
    double fov_h_deg = 0.0;  ///< horizontal field of view, degrees; 0 = preset's, else (0, 360]
    double fov_v_deg = 0.0;  ///< vertical field of view, degrees; 0 = preset's, else (0, 180]

    template <class V>
    void visit(V& v) {
        v("noise_sigma_m", noise_sigma_m);
        v("min_range_m", min_range_m);
        v("max_range_m", max_range_m);
        v("alpha_h_deg", alpha_h_deg);
        v("alpha_v_deg", alpha_v_deg);
        v("fov_h_deg", fov_h_deg);
        v("fov_v_deg", fov_v_deg);
    }
    /// Throws std::invalid_argument naming the first key out of range.
    void validate() const;
};

/// How the rays of one scan are laid out and ordered.
enum class SensorKind : std::uint8_t {
    /// 2D laser with a horizontal fan on a tilt unit: one tilt line (fixed elevation) after the
    /// other, bottom to top, each swept along azimuth (right to left). A line is a cone of
    /// constant elevation rather than the tilted plane of a real nodding laser, whose lines
    /// converge at the fan's ends; so α_v holds over the whole scan, as α estimation expects.
    kTilting2d = 0,
    /// 360° rotating scanner: a vertical fan per azimuth step, bottom to top, columns ordered
    /// by azimuth from −180° (like a rotating 2D laser or a Velodyne's firing order).
    kRotating360 = 1,
};

/// One sensor: rays on an azimuth × elevation grid in the sensor frame (x forward, y left,
/// z up). Every ray has the same angular steps, so alpha_h_rad/alpha_v_rad are exact.
struct SensorModel {
    SensorKind kind = SensorKind::kTilting2d;
    double azimuth_min_rad = 0.0;    ///< first azimuth; azimuth 0 = sensor x axis
    double azimuth_max_rad = 0.0;    ///< last azimuth (inclusive unless the fan closes a circle)
    double elevation_min_rad = 0.0;  ///< lowest elevation, > −π/2
    double elevation_max_rad = 0.0;  ///< highest elevation, < π/2
    double alpha_h_rad = 0.0;        ///< azimuth step, > 0
    double alpha_v_rad = 0.0;        ///< elevation step, > 0
    double min_range_m = 0.1;        ///< see SimulatorConfig
    double max_range_m = 50.0;       ///< see SimulatorConfig
    double noise_sigma_m = 0.01;     ///< see SimulatorConfig

    /// Number of azimuth steps (a full circle is not closed twice).
    std::size_t azimuth_count() const;
    /// Number of elevation steps.
    std::size_t elevation_count() const;
    /// Rays per scan.
    std::size_t ray_count() const { return azimuth_count() * elevation_count(); }
    /// Unit direction of ray `index` (in the kind's ray order) in the sensor frame.
    Eigen::Vector3d direction(std::size_t index) const;
};

/// A sensor of the given kind with the config's noise, ranges and α, and the field of view
/// `fov_h_deg` × [elev_min_deg, elev_max_deg] unless the config sets fov_h_deg / fov_v_deg
/// (a configured vertical FOV keeps the window's centre).
SensorModel make_sensor(SensorKind kind,
                        const SimulatorConfig& config,
                        double fov_h_deg,
                        double elev_min_deg,
                        double elev_max_deg);

/// A standard normal draw that depends only on (seed, scan, ray): splitmix64 → two uniforms →
/// Box–Muller. Counter-based, so rays can be simulated in any order on any thread.
double gaussian_noise(std::uint64_t seed, std::uint64_t scan, std::uint64_t ray);

/// Simulates one scan from pose T_world_sensor: casts every ray, adds range noise along the
/// ray, drops rays without a return in [min_range, max_range). Points are in the world frame in
/// ray order. Parallel over rays; bit-identical for any thread count.
Scan simulate_scan(const RayCaster& caster,
                   const SensorModel& sensor,
                   const Eigen::Isometry3d& T_world_sensor,
                   std::uint64_t seed,
                   std::uint32_t scan_index);

/// Simulates one scan per pose; scans are named "scan000", "scan001", ...
Dataset simulate_dataset(const Scene& scene,
                         const SensorModel& sensor,
                         const std::vector<Eigen::Isometry3d>& poses,
                         std::uint64_t seed,
                         const std::string& name);

/// Names of the built-in presets: corridor_person, corridor_person_2, corridor_31, campus_360,
/// building_100 (100 scans, about 10 M points), tiny, tiny_multi.
std::vector<std::string> simulator_presets();

/// Simulates a preset; throws std::invalid_argument listing the valid names if `name` is none.
Dataset simulate_preset(const std::string& name, std::uint64_t seed, const SimulatorConfig& config);

/// The scene of the corridor presets: a 60 m corridor of one building, with chairs and a person
/// standing at person_xy facing person_yaw_rad.
Scene make_building_corridor_scene(const Eigen::Vector2d& person_xy, double person_yaw_rad);

/// The scene of campus_360: ground, buildings with windows, trees, cars, lamp posts.
Scene make_campus_scene();

}  // namespace recur3d
