// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "sim/simulator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace recur3d {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// splitmix64's finaliser: a bijective mix of a 64-bit counter.
std::uint64_t mix64(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

// Number of grid steps over a closed interval of the given span.
std::size_t steps_over(double span_rad, double alpha_rad) {
    return static_cast<std::size_t>(std::floor(span_rad / alpha_rad + 1e-9)) + 1;
}

Eigen::Isometry3d sensor_pose(double x, double y, double z, double yaw_rad) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
}

// The same tilting laser for every corridor preset: 180° fan, tilt from −40° to +34°, which
// covers a standing person's feet to head at 2–3 m from a sensor 0.95 m above the floor.
constexpr double kCorridorFovH = 180.0;
constexpr double kCorridorElevMin = -40.0;
constexpr double kCorridorElevMax = 34.0;
constexpr double kCorridorSensorZ = 0.95;

Dataset preset_tiny(std::uint64_t seed, const SimulatorConfig& config) {
    Scene scene;
    scene.add(make_quad({-0.5, -2.0, 0.0}, {4.0, 0.0, 0.0}, {0.0, 4.0, 0.0}));  // floor
    scene.add(make_quad({3.0, -2.0, 0.0}, {0.0, 4.0, 0.0}, {0.0, 0.0, 2.5}));   // back wall
    scene.add(make_quad({-0.5, 1.2, 0.0}, {3.5, 0.0, 0.0}, {0.0, 0.0, 2.5}));   // side wall
    scene.add(make_box(Eigen::Vector3d(1.8, 0.2, 0.0), Eigen::Vector3d(2.3, 0.7, 0.5)));
    scene.add(make_cylinder({2.0, -0.6, 0.0}, {2.0, -0.6, 0.9}, 0.12));
    const SensorModel sensor = make_sensor(SensorKind::kTilting2d, config, 40.0, -25.0, 5.0);
    return simulate_dataset(scene, sensor, {sensor_pose(0.0, 0.0, 1.0, 0.0)}, seed, "tiny");
}

// Five scans of different sizes in a small closed room, for tests that need several scans in
// flight: more scans than the flow graph lets in at once (kScansInFlight = 4), each with its own
// pose and field of view, largest first (on several threads the first scan tends to finish
// last, so the sequencer has later ones to hold back). A configured FOV overrides all alike.
Dataset preset_tiny_multi(std::uint64_t seed, const SimulatorConfig& config) {
    Scene scene;
    scene.add(make_quad({-1.0, -2.0, 0.0}, {5.5, 0.0, 0.0}, {0.0, 4.0, 0.0}));  // floor
    scene.add(make_quad({4.5, -2.0, 0.0}, {0.0, 4.0, 0.0}, {0.0, 0.0, 2.5}));   // walls
    scene.add(make_quad({-1.0, -2.0, 0.0}, {0.0, 4.0, 0.0}, {0.0, 0.0, 2.5}));
    scene.add(make_quad({-1.0, 2.0, 0.0}, {5.5, 0.0, 0.0}, {0.0, 0.0, 2.5}));
    scene.add(make_quad({-1.0, -2.0, 0.0}, {5.5, 0.0, 0.0}, {0.0, 0.0, 2.5}));
    scene.add(make_box(Eigen::Vector3d(1.8, 0.2, 0.0), Eigen::Vector3d(2.3, 0.7, 0.5)));
    scene.add(make_box(Eigen::Vector3d(3.3, -1.0, 0.2), Eigen::Vector3d(0.6, 0.4, 0.4), 0.4));
    scene.add(make_cylinder({2.0, -0.6, 0.0}, {2.0, -0.6, 0.9}, 0.12));
    add_chair(scene, {3.4, 1.3, 0.0}, -2.0);
    struct View {
        Eigen::Isometry3d pose;
        double fov_h_deg, elev_min_deg, elev_max_deg;
    };
    const std::vector<View> views = {{sensor_pose(0.0, 0.0, 1.0, 0.0), 45.0, -25.0, 0.0},
                                     {sensor_pose(0.6, -1.2, 1.0, 0.5), 35.0, -25.0, 0.0},
                                     {sensor_pose(4.0, 1.4, 1.0, -2.6), 30.0, -20.0, 0.0},
                                     {sensor_pose(3.9, -1.5, 1.2, 2.4), 25.0, -30.0, -15.0},
                                     {sensor_pose(-0.5, 1.5, 0.8, -0.6), 20.0, -20.0, -5.0}};
    const RayCaster caster(scene);
    Dataset data;
    data.name = "tiny_multi";
    for (std::size_t k = 0; k < views.size(); ++k) {
        const View& v = views[k];
        const SensorModel sensor = make_sensor(SensorKind::kTilting2d, config, v.fov_h_deg,
                                               v.elev_min_deg, v.elev_max_deg);
        data.scans.push_back(
            simulate_scan(caster, sensor, v.pose, seed, static_cast<std::uint32_t>(k)));
    }
    return data;
}

Dataset preset_corridor_person(std::uint64_t seed, const SimulatorConfig& config) {
    const Scene scene = make_building_corridor_scene({12.6, 0.15}, std::numbers::pi);
    const SensorModel sensor = make_sensor(SensorKind::kTilting2d, config, kCorridorFovH,
                                           kCorridorElevMin, kCorridorElevMax);
    return simulate_dataset(scene, sensor, {sensor_pose(10.0, 0.0, kCorridorSensorZ, 0.0)}, seed,
                            "corridor_person");
}

Dataset preset_corridor_person_2(std::uint64_t seed, const SimulatorConfig& config) {
    // Same building, looking the other way from farther down; the person stands off-centre,
    // turned partly away.
    const Scene scene = make_building_corridor_scene({32.6, 0.45}, 0.5);
    const SensorModel sensor = make_sensor(SensorKind::kTilting2d, config, kCorridorFovH,
                                           kCorridorElevMin, kCorridorElevMax);
    return simulate_dataset(scene, sensor,
                            {sensor_pose(36.0, -0.2, kCorridorSensorZ, std::numbers::pi - 0.05)},
                            seed, "corridor_person_2");
}

Dataset preset_corridor_31(std::uint64_t seed, const SimulatorConfig& config) {
    const Scene scene = make_building_corridor_scene({25.0, 0.75}, -std::numbers::pi / 2.0);
    const SensorModel sensor = make_sensor(SensorKind::kTilting2d, config, kCorridorFovH,
                                           kCorridorElevMin, kCorridorElevMax);
    std::vector<Eigen::Isometry3d> poses;
    for (int k = 0; k < 31; ++k) {
        // 1.5 m per scan down the corridor, weaving a little, heading within ±3°.
        const double x = 2.0 + 1.5 * k;
        const double y = -0.1 + 0.2 * std::sin(0.3 * k);
        const double yaw = 0.05 * std::sin(0.5 * k);
        poses.push_back(sensor_pose(x, y, kCorridorSensorZ, yaw));
    }
    return simulate_dataset(scene, sensor, poses, seed, "corridor_31");
}

Dataset preset_campus_360(std::uint64_t seed, const SimulatorConfig& config) {
    const Scene scene = make_campus_scene();
    const SensorModel sensor = make_sensor(SensorKind::kRotating360, config, 360.0, -80.0, 65.0);
    std::vector<Eigen::Isometry3d> poses;
    const std::vector<Eigen::Vector3d> stops = {{-13.0, -4.0, 0.3}, {-7.0, -2.5, 0.1},
                                                {-1.0, -1.0, -0.2}, {5.0, 0.5, 0.4},
                                                {10.5, 2.0, 1.2},   {14.0, 8.0, 1.6}};
    for (const auto& s : stops) poses.push_back(sensor_pose(s.x(), s.y(), 1.1, s.z()));
    return simulate_dataset(scene, sensor, poses, seed, "campus_360");
}

// A four-storey office building: per floor a 60 m corridor (doors, frames, pillars, lamps;
// chairs placed differently on each floor) and two offices behind its north wall (desks,
// chairs, shelves). Per floor 19 scans down the corridor and 3 in each office, floor after
// floor, with a 360° scanner: 100 scans of about 0.1 M points.
Dataset preset_building_100(std::uint64_t seed, const SimulatorConfig& config) {
    constexpr int kFloors = 4;
    constexpr double kStorey = 3.5;
    const double half_pi = std::numbers::pi / 2.0;
    CorridorSpec spec;
    spec.length_m = 60.0;
    const double wall_y = 0.5 * spec.width_m - 0.3;
    Scene scene;
    for (int f = 0; f < kFloors; ++f) {
        Scene floor = make_corridor(spec);
        for (int c = 0; c < 5; ++c) {
            const double x = 5.0 + 11.0 * c + 2.3 * f;
            add_chair(floor, {x, (c + f) % 2 == 0 ? wall_y : -wall_y, 0.0},
                      (c + f) % 2 == 0 ? -half_pi : half_pi);
        }
        if (f == 0) add_person(floor, {25.0, 0.2, 0.0}, 0.7);
        const double y0 = 0.5 * spec.width_m + 0.3;
        add_office(floor, 4.0, y0, 12.0, y0 + 6.0, 0.0, spec.height_m);
        add_office(floor, 30.0 + 4.0 * f, y0, 37.0 + 4.0 * f, y0 + 6.5, 0.0, spec.height_m);
        scene.append(translated(floor, {0.0, 0.0, kStorey * f}));
    }
    const SensorModel sensor = make_sensor(SensorKind::kRotating360, config, 360.0, -40.0, 34.0);
    std::vector<Eigen::Isometry3d> poses;
    for (int f = 0; f < kFloors; ++f) {
        const double z = kStorey * f + 1.1;
        for (int k = 0; k < 19; ++k)
            poses.push_back(sensor_pose(2.0 + 3.0 * k, -0.15 + 0.25 * std::sin(0.7 * k + f), z,
                                        0.1 * std::sin(0.4 * k + f)));
        const double y0 = 0.5 * spec.width_m + 0.3;
        for (const double ox : {4.0, 30.0 + 4.0 * f})
            for (int k = 0; k < 3; ++k)
                poses.push_back(
                    sensor_pose(ox + 1.5 + 2.5 * k, y0 + 1.2 + 1.6 * (k % 2), z, 0.3 * k - 0.3));
    }
    return simulate_dataset(scene, sensor, poses, seed, "building_100");
}

}  // namespace

void SimulatorConfig::validate() const {
    if (!(noise_sigma_m >= 0.0 && noise_sigma_m <= 1.0))
        throw std::invalid_argument("noise_sigma_m must be in [0, 1]");
    if (!(min_range_m >= 0.0)) throw std::invalid_argument("min_range_m must be >= 0");
    if (!(max_range_m > min_range_m))
        throw std::invalid_argument("max_range_m must exceed min_range_m");
    if (!(alpha_h_deg > 0.0 && alpha_h_deg <= 10.0))
        throw std::invalid_argument("alpha_h_deg must be in (0, 10]");
    if (!(alpha_v_deg > 0.0 && alpha_v_deg <= 10.0))
        throw std::invalid_argument("alpha_v_deg must be in (0, 10]");
    if (!(fov_h_deg >= 0.0 && fov_h_deg <= 360.0))
        throw std::invalid_argument("fov_h_deg must be 0 (preset's) or in (0, 360]");
    if (!(fov_v_deg >= 0.0 && fov_v_deg <= 180.0))
        throw std::invalid_argument("fov_v_deg must be 0 (preset's) or in (0, 180]");
}

std::size_t SensorModel::azimuth_count() const {
    const double span = azimuth_max_rad - azimuth_min_rad;
    // A full circle: the last step would repeat the first ray.
    if (span >= kTwoPi - 1e-9)
        return static_cast<std::size_t>(std::floor(kTwoPi / alpha_h_rad + 1e-9));
    return steps_over(span, alpha_h_rad);
}

std::size_t SensorModel::elevation_count() const {
    return steps_over(elevation_max_rad - elevation_min_rad, alpha_v_rad);
}

Eigen::Vector3d SensorModel::direction(std::size_t index) const {
    const std::size_t n_az = azimuth_count();
    const std::size_t n_el = elevation_count();
    std::size_t i_az = 0;
    std::size_t i_el = 0;
    if (kind == SensorKind::kTilting2d) {
        i_el = index / n_az;
        i_az = index % n_az;
    } else {
        i_az = index / n_el;
        i_el = index % n_el;
    }
    const double az = azimuth_min_rad + static_cast<double>(i_az) * alpha_h_rad;
    const double el = elevation_min_rad + static_cast<double>(i_el) * alpha_v_rad;
    return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

SensorModel make_sensor(SensorKind kind,
                        const SimulatorConfig& config,
                        double fov_h_deg,
                        double elev_min_deg,
                        double elev_max_deg) {
    SensorModel s;
    s.kind = kind;
    s.alpha_h_rad = config.alpha_h_deg * kDeg;
    s.alpha_v_rad = config.alpha_v_deg * kDeg;
    s.min_range_m = config.min_range_m;
    s.max_range_m = config.max_range_m;
    s.noise_sigma_m = config.noise_sigma_m;
    const double fov_h = (config.fov_h_deg > 0.0 ? config.fov_h_deg : fov_h_deg) * kDeg;
    if (fov_h >= kTwoPi - 1e-9) {
        s.azimuth_min_rad = -std::numbers::pi;
        s.azimuth_max_rad = std::numbers::pi;
    } else {
        s.azimuth_min_rad = -0.5 * fov_h;
        s.azimuth_max_rad = 0.5 * fov_h;
    }
    if (config.fov_v_deg > 0.0) {
        const double centre = 0.5 * (elev_min_deg + elev_max_deg);
        elev_min_deg = std::max(-90.0, centre - 0.5 * config.fov_v_deg);
        elev_max_deg = std::min(90.0, centre + 0.5 * config.fov_v_deg);
    }
    s.elevation_min_rad = elev_min_deg * kDeg;
    s.elevation_max_rad = elev_max_deg * kDeg;
    return s;
}

double gaussian_noise(std::uint64_t seed, std::uint64_t scan, std::uint64_t ray) {
    const std::uint64_t key = mix64(mix64(mix64(seed) ^ scan) ^ ray);
    const std::uint64_t a = mix64(key);
    const std::uint64_t b = mix64(key ^ 0xD1B54A32D192ED03ULL);
    // u1 in (0, 1] keeps the logarithm finite; 53 bits are all a double holds.
    const double u1 = static_cast<double>((a >> 11) + 1) * 0x1p-53;
    const double u2 = static_cast<double>(b >> 11) * 0x1p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);  // Box–Muller
}

Scan simulate_scan(const RayCaster& caster,
                   const SensorModel& sensor,
                   const Eigen::Isometry3d& T_world_sensor,
                   std::uint64_t seed,
                   std::uint32_t scan_index) {
    const std::size_t n = sensor.ray_count();
    PointCloud slots(n);
    std::vector<std::uint8_t> has_return(n, 0);
    const Eigen::Matrix3d R = T_world_sensor.linear();
    const Eigen::Vector3d origin = T_world_sensor.translation();
    // Each ray writes only its own slot and its noise depends only on (seed, scan, ray), so the
    // result does not depend on how the range is split across threads.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              const Ray ray{origin, R * sensor.direction(i)};
                              const RayHit hit = caster.cast(ray, sensor.max_range_m);
                              if (!hit.hit()) continue;
                              double r = hit.t;
                              if (sensor.noise_sigma_m > 0.0) {
                                  r += sensor.noise_sigma_m * gaussian_noise(seed, scan_index, i);
                              }
                              if (r < sensor.min_range_m || r <= 0.0) continue;
                              slots[i] = (ray.origin + r * ray.direction).cast<float>();
                              has_return[i] = 1;
                          }
                      });
    Scan scan;
    char name[32];
    std::snprintf(name, sizeof(name), "scan%03u", scan_index);
    scan.name = name;
    scan.T_world_sensor = T_world_sensor;
    scan.alpha_h_rad = sensor.alpha_h_rad;
    scan.alpha_v_rad = sensor.alpha_v_rad;
    scan.points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (has_return[i]) scan.points.push_back(slots[i]);
    }
    scan.raw_points = scan.points.size();
    return scan;
}

Dataset simulate_dataset(const Scene& scene,
                         const SensorModel& sensor,
                         const std::vector<Eigen::Isometry3d>& poses,
                         std::uint64_t seed,
                         const std::string& name) {
    const RayCaster caster(scene);
    Dataset data;
    data.name = name;
    data.scans.reserve(poses.size());
    for (std::size_t k = 0; k < poses.size(); ++k) {
        data.scans.push_back(
            simulate_scan(caster, sensor, poses[k], seed, static_cast<std::uint32_t>(k)));
    }
    return data;
}

std::vector<std::string> simulator_presets() {
    return {"corridor_person", "corridor_person_2", "corridor_31",
            "campus_360",      "building_100",      "tiny",
            "tiny_multi"};
}

Dataset simulate_preset(const std::string& name,
                        std::uint64_t seed,
                        const SimulatorConfig& config) {
    config.validate();
    if (name == "corridor_person") return preset_corridor_person(seed, config);
    if (name == "corridor_person_2") return preset_corridor_person_2(seed, config);
    if (name == "corridor_31") return preset_corridor_31(seed, config);
    if (name == "campus_360") return preset_campus_360(seed, config);
    if (name == "building_100") return preset_building_100(seed, config);
    if (name == "tiny") return preset_tiny(seed, config);
    if (name == "tiny_multi") return preset_tiny_multi(seed, config);
    std::string valid;
    for (const auto& p : simulator_presets()) valid += (valid.empty() ? "" : ", ") + p;
    throw std::invalid_argument("unknown simulator preset '" + name + "'; valid presets: " + valid);
}

Scene make_building_corridor_scene(const Eigen::Vector2d& person_xy, double person_yaw_rad) {
    CorridorSpec spec;
    spec.length_m = 60.0;
    Scene scene = make_corridor(spec);
    // Chairs against the walls between doors, facing into the corridor.
    const double half_pi = std::numbers::pi / 2.0;
    const double wall_y = 0.5 * spec.width_m - 0.3;
    for (const double x : {12.4, 13.0, 36.2, 46.5}) add_chair(scene, {x, wall_y, 0.0}, -half_pi);
    for (const double x : {16.0, 32.5, 33.1}) add_chair(scene, {x, -wall_y, 0.0}, half_pi);
    add_person(scene, {person_xy.x(), person_xy.y(), 0.0}, person_yaw_rad);
    return scene;
}

Scene make_campus_scene() {
    Scene scene;
    scene.add(Plane{Eigen::Vector3d::UnitZ(), 0.0});  // ground
    add_building(scene, -45.0, -25.0, -18.0, 25.0, 4, 3.0);
    add_building(scene, 18.0, -30.0, 40.0, 5.0, 4, 3.0);
    add_building(scene, -12.0, 22.0, 30.0, 36.0, 3, 3.0);
    add_building(scene, -10.0, -42.0, 8.0, -30.0, 4, 3.0);
    add_building(scene, -40.0, 30.0, -16.0, 44.0, 5, 3.0);
    add_building(scene, 42.0, 9.0, 58.0, 32.0, 3, 3.0);
    // A row of trees along a path, a few loose ones.
    for (double x = -9.0; x <= 14.0; x += 5.0) add_tree(scene, {x, 12.0, 0.0}, 0.2, 3.0, 2.0);
    add_tree(scene, {-15.0, -14.0, 0.0}, 0.25, 3.5, 2.5);
    add_tree(scene, {12.0, -16.0, 0.0}, 0.18, 2.8, 1.8);
    for (double y = -12.0; y <= 18.0; y += 6.0) add_tree(scene, {-15.5, y, 0.0}, 0.2, 3.2, 2.0);
    // A parking row: cars side by side, noses toward the path.
    for (double x = -8.0; x <= 10.0; x += 2.8) {
        add_car(scene, {x, -22.0, 0.0}, std::numbers::pi / 2.0 + 0.03 * x);
    }
    for (double x = -12.0; x <= 12.0; x += 12.0) add_lamp_post(scene, {x, -8.0, 0.0}, 1.5);
    for (double x = -6.0; x <= 6.0; x += 12.0) add_lamp_post(scene, {x, 7.0, 0.0}, -1.5);
    return scene;
}

}  // namespace recur3d
