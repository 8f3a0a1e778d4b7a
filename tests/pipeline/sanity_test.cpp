// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The warnings for settings that cannot make sense, on scans whose range and α are known by
// construction.
#include "pipeline/sanity.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace recur3d::pipeline {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// A patch of a sphere of radius `range_m` around the sensor, one point every `step_deg` in
/// azimuth and elevation (a 40° × 20° window), α set to `alpha_deg` from "config".
Scan sphere_scan(double range_m, double step_deg, double alpha_deg) {
    Scan s;
    s.name = "sphere";
    for (double el = -10.0; el < 10.0; el += step_deg)
        for (double az = -20.0; az < 20.0; az += step_deg)
            s.points.emplace_back(
                static_cast<float>(range_m * std::cos(el * kDeg) * std::cos(az * kDeg)),
                static_cast<float>(range_m * std::cos(el * kDeg) * std::sin(az * kDeg)),
                static_cast<float>(range_m * std::sin(el * kDeg)));
    s.alpha_h_rad = s.alpha_v_rad = alpha_deg * kDeg;
    s.alpha_source = "config";
    return s;
}

Dataset one(Scan s) {
    Dataset d;
    d.scans.push_back(std::move(s));
    return d;
}

PipelineConfig with_delta(double delta_m) {
    PipelineConfig c;
    c.features.delta_m = delta_m;
    return c;
}

std::size_t count_with(const std::vector<std::string>& w, const std::string& part) {
    std::size_t n = 0;
    for (const auto& s : w) n += s.find(part) != std::string::npos ? 1 : 0;
    return n;
}

TEST(Sanity, ScaleIsRangeTimesTanAlpha) {
    const DataScale s = data_scale(one(sphere_scan(10.0, 0.5, 0.5)));
    EXPECT_NEAR(s.median_range_m, 10.0, 1e-5);
    EXPECT_NEAR(s.alpha_rad, 0.5 * kDeg, 1e-15);
    EXPECT_NEAR(s.point_spacing_m, 10.0 * std::tan(0.5 * kDeg), 1e-6);  // 0.0873 m
}

TEST(Sanity, DeltaTooSmallOrTooLargeWarnsWithTheNumbers) {
    const Dataset d = one(sphere_scan(10.0, 0.5, 0.5));
    // 1.5 spacings = 0.131 m.
    auto w = settings_warnings(d, with_delta(0.05));
    ASSERT_EQ(w.size(), 1u) << (w.empty() ? "" : w[0]);
    EXPECT_EQ(count_with(w,
                         "features.delta_m = 0.05 m is below 1.5 point spacings (0.087 m at "
                         "the median range 10.00 m, alpha 0.500 deg)"),
              1u)
        << w[0];
    EXPECT_TRUE(settings_warnings(d, with_delta(0.14)).empty());
    EXPECT_TRUE(settings_warnings(d, with_delta(4.9)).empty());
    w = settings_warnings(d, with_delta(6.0));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(count_with(w, "features.delta_m = 6 m is more than half the median range (10.00 m)"),
              1u)
        << w[0];
}

TEST(Sanity, UnknownAlphaSkipsTheSpacingCheck) {
    Scan s = sphere_scan(10.0, 0.5, 0.0);
    s.alpha_source = "";
    EXPECT_TRUE(settings_warnings(one(s), with_delta(0.01)).empty());
}

TEST(Sanity, ScansAllAtTheIdentityWarn) {
    Dataset d = one(sphere_scan(10.0, 0.5, 0.5));
    d.scans.push_back(d.scans[0]);
    auto w = settings_warnings(d, with_delta(0.2));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(count_with(w, "all 2 scans are at the identity pose"), 1u) << w[0];
    d.scans[1].T_world_sensor.translation() = Eigen::Vector3d(0.5, 0, 0);
    EXPECT_TRUE(settings_warnings(d, with_delta(0.2)).empty());
    EXPECT_TRUE(settings_warnings(one(d.scans[0]), with_delta(0.2)).empty()) << "one scan is fine";
}

TEST(Sanity, GivenAlphaFarFromTheEstimateWarns) {
    // Points every 0.5°, but the config claims 2°.
    auto w = settings_warnings(one(sphere_scan(10.0, 0.5, 2.0)), with_delta(0.6));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(count_with(w,
                         "scan 'sphere': alpha from the config (h 2.0000 deg, v 2.0000 deg) "
                         "differs from the estimate"),
              1u)
        << w[0];
    // Within 50 %: no warning; estimated α is never compared with itself.
    EXPECT_TRUE(settings_warnings(one(sphere_scan(10.0, 0.5, 0.6)), with_delta(0.2)).empty());
    Scan estimated = sphere_scan(10.0, 0.5, 2.0);
    estimated.alpha_source = "estimated";
    EXPECT_TRUE(settings_warnings(one(estimated), with_delta(0.6)).empty());
}

}  // namespace
}  // namespace recur3d::pipeline
