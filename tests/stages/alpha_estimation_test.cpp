// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/alpha_estimation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace recur3d {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Range from the origin along unit direction d to the inside of the box [-5,5]x[-4,4]x[-1.5,2.5].
double box_range(const Eigen::Vector3d& d) {
    const Eigen::Vector3d lo(-5, -4, -1.5), hi(5, 4, 2.5);
    double t = 1e9;
    for (int a = 0; a < 3; ++a) {
        if (d[a] > 1e-12) t = std::min(t, hi[a] / d[a]);
        if (d[a] < -1e-12) t = std::min(t, lo[a] / d[a]);
    }
    return t;
}

Scan make_scan(const std::vector<Eigen::Vector3d>& dirs, const Eigen::Isometry3d& T) {
    Scan s;
    s.T_world_sensor = T;
    for (const auto& d : dirs) s.points.push_back((T * (box_range(d) * d)).cast<float>());
    return s;
}

// A rotating scanner: azimuth steps α_h, elevation steps α_v (spherical grid about z).
std::vector<Eigen::Vector3d> rotating(double ah_deg, double av_deg, int repeats = 1) {
    std::vector<Eigen::Vector3d> dirs;
    for (double az = 0.0; az < 360.0 - 1e-9; az += ah_deg)
        for (int r = 0; r < repeats; ++r)
            for (double el = -40.0; el <= 40.0; el += av_deg)
                dirs.emplace_back(std::cos(el * kDeg) * std::cos(az * kDeg),
                                  std::cos(el * kDeg) * std::sin(az * kDeg), std::sin(el * kDeg));
    return dirs;
}

// A pitching 2D laser: a 180° fan (in-plane steps α_h) tilted about y in steps of α_v.
std::vector<Eigen::Vector3d> pitching(double ah_deg, double av_deg) {
    std::vector<Eigen::Vector3d> dirs;
    for (double pitch = -45.0; pitch <= 60.0; pitch += av_deg)
        for (double beta = 0.0; beta < 180.0 - 1e-9; beta += ah_deg) {
            const Eigen::Vector3d d0(std::sin(beta * kDeg), -std::cos(beta * kDeg), 0.0);
            dirs.push_back(Eigen::AngleAxisd(-pitch * kDeg, Eigen::Vector3d::UnitY()) * d0);
        }
    return dirs;
}

void expect_within(double got_rad, double want_deg, double rel) {
    EXPECT_NEAR(got_rad / kDeg, want_deg, rel * want_deg)
        << "estimated " << got_rad / kDeg << " deg";
}

TEST(AlphaEstimation, RotatingGridWithinTenPercent) {
    const Scan s = make_scan(rotating(0.4, 0.8), Eigen::Isometry3d::Identity());
    const AlphaEstimate e = estimate_alpha(s);
    ASSERT_TRUE(e.valid);
    expect_within(e.alpha_h_rad, 0.4, 0.10);
    expect_within(e.alpha_v_rad, 0.8, 0.10);
    EXPECT_GT(e.samples, 10000u);
}

TEST(AlphaEstimation, PitchingLaserWithinTenPercent) {
    const AlphaEstimate e =
        estimate_alpha(make_scan(pitching(0.5, 0.6), Eigen::Isometry3d::Identity()));
    ASSERT_TRUE(e.valid);
    expect_within(e.alpha_h_rad, 0.5, 0.10);
    expect_within(e.alpha_v_rad, 0.6, 0.10);
}

TEST(AlphaEstimation, PosedSensorAndRepeatedAzimuths) {
    // Every azimuth swept twice (the PCL room scanner): the zero steps must not count.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(10.0, -3.0, 1.2);
    const AlphaEstimate e = estimate_alpha(make_scan(rotating(1.2, 0.97, 2), T));
    ASSERT_TRUE(e.valid);
    expect_within(e.alpha_h_rad, 1.2, 0.10);
    expect_within(e.alpha_v_rad, 0.97, 0.10);
}

// A dense band of a rotating scanner and a few hundred stray directions far from it (a sky of
// noise): the strays' neighbours lie many cells away, where the direction grid falls back to
// looking at every point, and the band's steps still decide.
TEST(AlphaEstimation, DenseBandWithStrayDirections) {
    std::vector<Eigen::Vector3d> dirs;
    for (double az = 0.0; az < 90.0 - 1e-9; az += 0.2)
        for (double el = -3.0; el <= 3.0; el += 0.25)
            dirs.emplace_back(std::cos(el * kDeg) * std::cos(az * kDeg),
                              std::cos(el * kDeg) * std::sin(az * kDeg), std::sin(el * kDeg));
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g;
    for (int i = 0; i < 400; ++i) {
        Eigen::Vector3d d(g(rng), g(rng), std::abs(g(rng)) + 0.5);  // above the band
        dirs.push_back(d.normalized());
    }
    const AlphaEstimate e = estimate_alpha(make_scan(dirs, Eigen::Isometry3d::Identity()), 2000);
    ASSERT_TRUE(e.valid);
    expect_within(e.alpha_h_rad, 0.2, 0.10);
    expect_within(e.alpha_v_rad, 0.25, 0.10);
}

TEST(AlphaEstimation, SubsampledIsDeterministicAndTooFewIsInvalid) {
    const Scan s = make_scan(rotating(0.5, 1.0), Eigen::Isometry3d::Identity());
    const AlphaEstimate a = estimate_alpha(s, 3000), b = estimate_alpha(s, 3000);
    EXPECT_EQ(a.alpha_h_rad, b.alpha_h_rad);
    EXPECT_EQ(a.alpha_v_rad, b.alpha_v_rad);
    expect_within(a.alpha_h_rad, 0.5, 0.10);
    Scan tiny;
    tiny.points = {{1, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(estimate_alpha(tiny).valid);
    EXPECT_FALSE(estimate_alpha(Scan{}).valid);
}

}  // namespace
}  // namespace recur3d
