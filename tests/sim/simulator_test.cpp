// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "sim/simulator.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "stages/alpha_estimation.hpp"

namespace recur3d {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool same_bits(const Dataset& a, const Dataset& b) {
    if (a.scans.size() != b.scans.size()) return false;
    for (std::size_t s = 0; s < a.scans.size(); ++s) {
        const auto& pa = a.scans[s].points;
        const auto& pb = b.scans[s].points;
        if (pa.size() != pb.size()) return false;
        if (!pa.empty() && std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Point3f)) != 0) {
            return false;
        }
    }
    return true;
}

SimulatorConfig noise_free() {
    SimulatorConfig c;
    c.noise_sigma_m = 0.0;
    return c;
}

// A sensor inside a sphere of radius 5 centred on it: every ray returns at exactly 5 m.
Scene sphere_around(const Eigen::Vector3d& centre) {
    Scene scene;
    scene.add(Sphere{centre, 5.0});
    return scene;
}

Eigen::Isometry3d posed(double x, double y, double z, double yaw) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
}

TEST(Simulator, ConfigValidation) {
    EXPECT_NO_THROW(SimulatorConfig{}.validate());
    SimulatorConfig c;
    c.noise_sigma_m = -0.1;
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c = {};
    c.max_range_m = c.min_range_m;
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c = {};
    c.alpha_h_deg = 0.0;
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c = {};
    c.fov_v_deg = 200.0;
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c = {};
    c.fov_h_deg = -1.0;
    EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(Simulator, RayGridCountsAndOrder) {
    SimulatorConfig c = noise_free();
    c.alpha_h_deg = 1.0;
    c.alpha_v_deg = 2.0;
    // Tilting: 180° fan at 1° → 181 rays per line; −20°..+20° at 2° → 21 lines.
    const SensorModel tilt = make_sensor(SensorKind::kTilting2d, c, 180.0, -20.0, 20.0);
    EXPECT_EQ(tilt.azimuth_count(), 181u);
    EXPECT_EQ(tilt.elevation_count(), 21u);
    // Rotating: 360° at 1° → 360 columns (the circle is not closed twice).
    const SensorModel rot = make_sensor(SensorKind::kRotating360, c, 360.0, -30.0, 30.0);
    EXPECT_EQ(rot.azimuth_count(), 360u);
    EXPECT_EQ(rot.elevation_count(), 31u);

    const Eigen::Isometry3d T = posed(1.0, 2.0, 0.5, 0.3);
    const RayCaster caster(sphere_around(T.translation()));
    for (const SensorModel* s : {&tilt, &rot}) {
        const Scan scan = simulate_scan(caster, *s, T, 1, 0);
        ASSERT_EQ(scan.points.size(), s->ray_count());
        for (std::size_t i = 0; i < scan.points.size(); ++i) {
            // World frame: origin + 5 · R · d_i.
            const Eigen::Vector3d expected = T.translation() + 5.0 * (T.linear() * s->direction(i));
            ASSERT_LT((scan.points[i].cast<double>() - expected).norm(), 1e-5) << i;
        }
        // Ray order: neighbours in the fast direction are one step apart in the sensor frame.
        const Eigen::Vector3d d0 =
            T.linear().transpose() * (scan.points[0].cast<double>() - T.translation());
        const Eigen::Vector3d d1 =
            T.linear().transpose() * (scan.points[1].cast<double>() - T.translation());
        const double az0 = std::atan2(d0.y(), d0.x());
        const double az1 = std::atan2(d1.y(), d1.x());
        const double el0 = std::asin(d0.z() / 5.0);
        const double el1 = std::asin(d1.z() / 5.0);
        if (s->kind == SensorKind::kTilting2d) {
            EXPECT_NEAR(az1 - az0, 1.0 * kDeg, 1e-5);
            EXPECT_NEAR(el1 - el0, 0.0, 1e-5);
            EXPECT_NEAR(az0, -90.0 * kDeg, 1e-5);
            EXPECT_NEAR(el0, -20.0 * kDeg, 1e-5);
        } else {
            EXPECT_NEAR(el1 - el0, 2.0 * kDeg, 1e-5);
            EXPECT_NEAR(az1 - az0, 0.0, 1e-5);
            EXPECT_NEAR(std::abs(az0), 180.0 * kDeg, 1e-5);
            EXPECT_NEAR(el0, -30.0 * kDeg, 1e-5);
        }
        EXPECT_EQ(scan.alpha_h_rad, 1.0 * kDeg);
        EXPECT_EQ(scan.alpha_v_rad, 2.0 * kDeg);
        EXPECT_TRUE(scan.T_world_sensor.isApprox(T, 0.0));
    }
}

TEST(Simulator, MaxAndMinRangeDropRays) {
    const Eigen::Isometry3d T = posed(0, 0, 0, 0);
    const RayCaster caster(sphere_around(T.translation()));
    SimulatorConfig c = noise_free();
    c.max_range_m = 5.0;  // the sphere sits exactly at max range: "at or beyond" gives nothing
    EXPECT_TRUE(simulate_scan(caster, make_sensor(SensorKind::kTilting2d, c, 90, -10, 10), T, 1, 0)
                    .points.empty());
    c = noise_free();
    c.min_range_m = 5.01;
    EXPECT_TRUE(simulate_scan(caster, make_sensor(SensorKind::kTilting2d, c, 90, -10, 10), T, 1, 0)
                    .points.empty());
    c = noise_free();
    c.max_range_m = 5.01;
    EXPECT_EQ(simulate_scan(caster, make_sensor(SensorKind::kTilting2d, c, 90, -10, 10), T, 1, 0)
                  .points.size(),
              181u * 41u);
}

TEST(Simulator, NoiseFreePlaneScanLiesOnThePlane) {
    Scene scene;
    scene.add(Plane{Eigen::Vector3d(0.0, 0.0, 1.0), 0.0});
    SimulatorConfig c = noise_free();
    const SensorModel s = make_sensor(SensorKind::kRotating360, c, 360.0, -80.0, -5.0);
    const Scan scan = simulate_scan(RayCaster(scene), s, posed(3.0, -2.0, 1.5, 0.4), 1, 0);
    // Every ray below the horizon meets the ground within 50 m (1.5 / tan 5° ≈ 17 m).
    ASSERT_EQ(scan.points.size(), s.ray_count());
    for (const auto& p : scan.points) ASSERT_LT(std::abs(p.z()), 1e-5f);
}

TEST(Simulator, NoiseIsGaussianWithTheConfiguredSigma) {
    // Range residuals of a noisy scan against the noise-free one, ray by ray.
    const Eigen::Isometry3d T = posed(0, 0, 0, 0);
    const RayCaster caster(sphere_around(T.translation()));
    SimulatorConfig c;
    c.noise_sigma_m = 0.02;
    const SensorModel s = make_sensor(SensorKind::kTilting2d, c, 180.0, -40.0, 40.0);
    const Scan scan = simulate_scan(caster, s, T, 9, 3);
    ASSERT_EQ(scan.points.size(), s.ray_count());
    double sum = 0.0;
    double sum2 = 0.0;
    for (const auto& p : scan.points) {
        const double e = p.cast<double>().norm() - 5.0;
        sum += e;
        sum2 += e * e;
    }
    const auto n = static_cast<double>(scan.points.size());
    const double mean = sum / n;
    const double sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_LT(std::abs(mean), 4.0 * 0.02 / std::sqrt(n));
    EXPECT_NEAR(sd, 0.02, 0.02 * 0.03);  // n ≈ 58k: the sd's own error is ≈ 0.3 %

    // The generator: standard normal moments and independent streams per scan.
    double m1 = 0.0;
    double m2 = 0.0;
    double cross = 0.0;
    const int draws = 200000;
    for (int i = 0; i < draws; ++i) {
        const double a = gaussian_noise(1, 0, static_cast<std::uint64_t>(i));
        const double b = gaussian_noise(1, 1, static_cast<std::uint64_t>(i));
        m1 += a;
        m2 += a * a;
        cross += a * b;
    }
    EXPECT_NEAR(m1 / draws, 0.0, 0.01);
    EXPECT_NEAR(m2 / draws, 1.0, 0.015);
    EXPECT_NEAR(cross / draws, 0.0, 0.01);
}

TEST(Simulator, SameSeedSameBitsAnyThreadCount) {
    const SimulatorConfig c;
    // Allow four threads even on a two-core machine, so that the split really differs.
    const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 4);
    Dataset one;
    Dataset four;
    tbb::task_arena(1).execute([&] { one = simulate_preset("corridor_person", 42, c); });
    tbb::task_arena(4).execute([&] { four = simulate_preset("corridor_person", 42, c); });
    EXPECT_TRUE(same_bits(one, four));
    EXPECT_TRUE(same_bits(simulate_preset("tiny", 42, c), simulate_preset("tiny", 42, c)));
}

TEST(Simulator, DifferentSeedDifferentNoise) {
    const SimulatorConfig c;
    const Dataset a = simulate_preset("tiny", 1, c);
    const Dataset b = simulate_preset("tiny", 2, c);
    ASSERT_EQ(a.scans[0].points.size(), b.scans[0].points.size());  // tiny: every ray returns
    std::size_t differ = 0;
    double sum2 = 0.0;
    for (std::size_t i = 0; i < a.scans[0].points.size(); ++i) {
        const double d = (a.scans[0].points[i] - b.scans[0].points[i]).cast<double>().norm();
        differ += d > 0.0 ? 1 : 0;
        sum2 += d * d;
    }
    EXPECT_EQ(differ, a.scans[0].points.size());
    // Both are independent N(0, σ²) along the same ray: the difference has sd σ·√2.
    const double rms = std::sqrt(sum2 / static_cast<double>(a.scans[0].points.size()));
    EXPECT_NEAR(rms, 0.01 * std::sqrt(2.0), 0.01 * std::sqrt(2.0) * 0.05);
}

TEST(Simulator, UnknownPresetListsValidNames) {
    try {
        simulate_preset("nope", 1, SimulatorConfig{});
        FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
        EXPECT_STREQ(e.what(),
                     "unknown simulator preset 'nope'; valid presets: corridor_person, "
                     "corridor_person_2, corridor_31, campus_360, building_100, tiny, tiny_multi");
    }
}

void expect_scans_well_formed(const Dataset& d, const std::string& name, std::size_t scans) {
    EXPECT_EQ(d.name, name);
    ASSERT_EQ(d.scans.size(), scans);
    for (std::size_t k = 0; k < scans; ++k) {
        char expected[32];
        std::snprintf(expected, sizeof(expected), "scan%03zu", k);
        EXPECT_EQ(d.scans[k].name, expected);
        EXPECT_EQ(d.scans[k].alpha_h_rad, 0.5 * kDeg);
        EXPECT_EQ(d.scans[k].alpha_v_rad, 0.5 * kDeg);
        EXPECT_EQ(d.scans[k].raw_points, d.scans[k].points.size());
        for (const auto& p : d.scans[k].points) ASSERT_TRUE(p.allFinite());
    }
}

TEST(SimulatorPresets, Tiny) {
    const Dataset d = simulate_preset("tiny", 1, SimulatorConfig{});
    expect_scans_well_formed(d, "tiny", 1);
    EXPECT_GE(d.total_points(), 2000u);
    EXPECT_LE(d.total_points(), 6000u);
}

TEST(SimulatorPresets, TinyMulti) {
    const Dataset d = simulate_preset("tiny_multi", 1, SimulatorConfig{});
    expect_scans_well_formed(d, "tiny_multi", 5);
    // The room is closed, so every ray returns: azimuths × elevations of each scan's field of
    // view at 0.5°. Largest first (it tends to finish last in the flow graph); more scans than
    // the graph lets in at once (4).
    const std::size_t expected[] = {91 * 51, 71 * 51, 61 * 41, 51 * 31, 41 * 31};
    for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(d.scans[k].points.size(), expected[k]) << k;
    // Five different poses, each inside the room.
    for (std::size_t k = 0; k < 5; ++k) {
        const Eigen::Vector3d o = sensor_origin(d.scans[k]);
        EXPECT_TRUE(o.x() > -1.0 && o.x() < 4.5 && o.y() > -2.0 && o.y() < 2.0) << k;
        for (std::size_t j = 0; j < k; ++j)
            EXPECT_GT((o - sensor_origin(d.scans[j])).norm(), 1.0) << k << " vs " << j;
    }
    // Same seed, same bits; another seed changes the noise of every scan.
    EXPECT_TRUE(same_bits(d, simulate_preset("tiny_multi", 1, SimulatorConfig{})));
    const Dataset other = simulate_preset("tiny_multi", 2, SimulatorConfig{});
    for (std::size_t k = 0; k < 5; ++k)
        EXPECT_NE(std::memcmp(d.scans[k].points.data(), other.scans[k].points.data(),
                              d.scans[k].points.size() * sizeof(Point3f)),
                  0)
            << k;
}

TEST(SimulatorPresets, CorridorPerson) {
    const Dataset d = simulate_preset("corridor_person", 1, SimulatorConfig{});
    expect_scans_well_formed(d, "corridor_person", 1);
    EXPECT_GE(d.total_points(), 50000u);
    EXPECT_LE(d.total_points(), 56000u);
    // The person stands 2.6 m in front of the sensor: their front (torso, legs, arms, head)
    // must be in the scan.
    const Scan& s = d.scans[0];
    std::size_t near_person = 0;
    for (const auto& p : s.points) {
        if (std::abs(p.x() - 12.45) < 0.25 && std::abs(p.y() - 0.15) < 0.35 && p.z() > 0.1 &&
            p.z() < 1.8) {
            ++near_person;
        }
    }
    EXPECT_GT(near_person, 500u);
}

TEST(SimulatorPresets, CorridorPerson2) {
    const Dataset d = simulate_preset("corridor_person_2", 1, SimulatorConfig{});
    expect_scans_well_formed(d, "corridor_person_2", 1);
    EXPECT_GE(d.total_points(), 50000u);
    EXPECT_LE(d.total_points(), 56000u);
}

TEST(SimulatorPresets, Corridor31) {
    const Dataset d = simulate_preset("corridor_31", 1, SimulatorConfig{});
    expect_scans_well_formed(d, "corridor_31", 31);
    EXPECT_GE(d.total_points(), 1500000u);
    EXPECT_LE(d.total_points(), 2000000u);
    // The sensor moves 1.5 m per scan.
    EXPECT_NEAR((sensor_origin(d.scans[1]) - sensor_origin(d.scans[0])).head<1>().norm(), 1.5,
                1e-12);
}

TEST(SimulatorPresets, Campus360) {
    const Dataset d = simulate_preset("campus_360", 1, SimulatorConfig{});
    expect_scans_well_formed(d, "campus_360", 6);
    EXPECT_GE(d.total_points(), 850000u);
    EXPECT_LE(d.total_points(), 1150000u);
}

TEST(SimulatorPresets, ConfigChangesTheSensor) {
    SimulatorConfig c;
    c.alpha_h_deg = 1.0;
    c.fov_v_deg = 37.0;
    const Dataset d = simulate_preset("corridor_person", 1, c);
    // 181 azimuths × 75 elevations; the corridor is closed, so only the few rays along its
    // axis that reach the end wall 50 m away (= max range) give no return.
    EXPECT_LE(d.total_points(), 181u * 75u);
    EXPECT_GE(d.total_points(), 181u * 75u - 60u);
    EXPECT_EQ(d.scans[0].alpha_h_rad, 1.0 * kDeg);
}

TEST(SimulatorPresets, AlphaEstimationRecoversTheSimulatorsAlpha) {
    const Dataset d = simulate_preset("corridor_person", 1, SimulatorConfig{});
    const AlphaEstimate est = estimate_alpha(d.scans[0]);
    ASSERT_TRUE(est.valid);
    EXPECT_NEAR(est.alpha_h_rad, d.scans[0].alpha_h_rad, 0.1 * d.scans[0].alpha_h_rad);
    EXPECT_NEAR(est.alpha_v_rad, d.scans[0].alpha_v_rad, 0.1 * d.scans[0].alpha_v_rad);
}

}  // namespace
}  // namespace recur3d
