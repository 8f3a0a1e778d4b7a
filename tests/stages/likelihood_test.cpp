// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/likelihood.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

double gauss(double d, double s) {
    return std::exp(-d * d / (2 * s * s)) / (std::sqrt(2 * std::numbers::pi) * s);
}

TEST(Likelihood, SigmaFollowsEq13AndAlphaChoice) {
    Dataset d;
    d.scans.push_back(
        test::make_scan({Point3f(2, 0, 0), Point3f(0, 0, 4)}, Eigen::Vector3d::Zero(), 0.01));
    d.scans[0].alpha_v_rad = 0.03;
    LikelihoodConfig c;
    auto s = compute_sigmas(d, c);
    EXPECT_NEAR(s[0], 2 * std::tan(0.015), 1e-12);
    EXPECT_NEAR(s[1], 4 * std::tan(0.015), 1e-12);
    c.sigma_alpha = SigmaAlpha::kFiner;
    EXPECT_NEAR(compute_sigmas(d, c)[0], 2 * std::tan(0.005), 1e-12);
    c.sigma_alpha = SigmaAlpha::kMean;
    c.lambda = 2.0;
    EXPECT_NEAR(compute_sigmas(d, c)[0], 2 * 2 * std::tan(0.01), 1e-12);
    d.scans[0].alpha_h_rad = d.scans[0].alpha_v_rad = 0.0;
    EXPECT_THROW(compute_sigmas(d, c), std::invalid_argument);
}

// Two data points at range 1 (σ = tan(α/2)), one R̂ point 0.5σ from the first: P1 = g(0.5σ)/1,
// P2 floored at g(3σ)/N with N = 2; k = 3·4 for a 4-point alphabet.
TEST(Likelihood, HandComputedBic) {
    const double alpha = 0.02;
    Dataset d;
    d.scans.push_back(
        test::make_scan({Point3f(1, 0, 0), Point3f(0, 1, 0)}, Eigen::Vector3d::Zero(), alpha));
    LikelihoodConfig c;
    const auto sig = compute_sigmas(d, c);
    const double s = std::tan(alpha / 2);
    const PointCloud rhat{Point3f(1.0F, 0.0F, static_cast<float>(0.5 * s))};
    const double dz = static_cast<double>(static_cast<float>(0.5 * s));
    const double ll = std::log(gauss(dz, s)) + std::log(gauss(3 * s, s) / 2);
    const double bic = -2 * ll + 12 * std::log(2.0);
    const BicTerms t = evaluate_bic(d.scans[0].points, sig, rhat, 4, 1, c);
    EXPECT_NEAR(t.log_likelihood, ll, 1e-9 * std::abs(ll));
    EXPECT_NEAR(t.bic, bic, 1e-9 * std::abs(bic));
    EXPECT_EQ(t.k, 12u);
    EXPECT_NEAR(brute_force_log_likelihood(d.scans[0].points, sig, rhat, c), ll,
                1e-12 * std::abs(ll));
    c.criterion = Criterion::kMdl;
    EXPECT_EQ(evaluate_bic(d.scans[0].points, sig, rhat, 4, 1, c).k, 19u);
    // A shifted floor moves only the floored point's term.
    c.floor_shift_nats = -2.0;
    EXPECT_NEAR(evaluate_bic(d.scans[0].points, sig, rhat, 4, 1, c).log_likelihood, ll - 2.0, 1e-9);
}

// Three R̂ points around one data point: M = 3, sum of three Gaussians, one outside 3σ.
TEST(Likelihood, HandComputedThreePointWindow) {
    Dataset d;
    d.scans.push_back(test::make_scan({Point3f(0, 0, 2)}, Eigen::Vector3d::Zero(), 0.01));
    LikelihoodConfig c;
    const auto sig = compute_sigmas(d, c);
    const double s = sig[0];
    const PointCloud rhat{Point3f(0, 0, 2), Point3f(static_cast<float>(s), 0, 2),
                          Point3f(0, static_cast<float>(3.5 * s), 2)};
    const double d1 = static_cast<double>(static_cast<float>(s));
    const double p = (gauss(0, s) + gauss(d1, s)) / 3;
    const BicTerms t = evaluate_bic(d.scans[0].points, sig, rhat, 10, 1, c);
    EXPECT_NEAR(t.log_likelihood, std::log(p), 1e-9);
    EXPECT_NEAR(t.bic, -2 * std::log(p) + 30 * std::log(1.0), 1e-9);
}

struct RandomCase {
    Dataset data;
    PointCloud rhat;
};

RandomCase random_case(std::uint32_t seed, std::size_t n, std::size_t m) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0F, 0.3F);
    RandomCase rc;
    for (int s = 0; s < 2; ++s) {
        PointCloud pts;
        for (std::size_t i = 0; i < n / 2; ++i) pts.push_back(Point3f(u(rng), u(rng), u(rng)));
        rc.data.scans.push_back(
            test::make_scan(pts, Eigen::Vector3d(-1.0 - s, 0.5 * s, 0.3), 0.01 + 0.005 * s));
    }
    for (std::size_t j = 0; j < m; ++j) rc.rhat.push_back(Point3f(u(rng), u(rng), u(rng)));
    return rc;
}

TEST(Likelihood, MatchesBruteForceOnRandomClouds) {
    for (std::uint32_t seed : {1u, 2u, 3u}) {
        const RandomCase rc = random_case(seed, 2000, 1500);
        for (double shift : {0.0, 3.0, -5.0}) {
            LikelihoodConfig c;
            c.floor_shift_nats = shift;
            const auto sig = compute_sigmas(rc.data, c);
            PointCloud all;
            for (const auto& s : rc.data.scans)
                all.insert(all.end(), s.points.begin(), s.points.end());
            const double brute = brute_force_log_likelihood(all, sig, rc.rhat, c);
            const double fast = evaluate_bic(all, sig, rc.rhat, 0, 0, c).log_likelihood;
            EXPECT_NEAR(fast, brute, 1e-9 * std::abs(brute))
                << "seed " << seed << " shift " << shift;
        }
    }
}

TEST(Likelihood, FloorKeepsEmptyReconstructionFinite) {
    const RandomCase rc = random_case(4, 500, 0);
    LikelihoodConfig c;
    const auto sig = compute_sigmas(rc.data, c);
    PointCloud all;
    for (const auto& s : rc.data.scans) all.insert(all.end(), s.points.begin(), s.points.end());
    const BicTerms t = evaluate_bic(all, sig, {}, 0, 0, c);
    EXPECT_TRUE(std::isfinite(t.bic));
    double expected = 0.0;
    for (double s : sig) expected += std::log(gauss(3 * s, s) / static_cast<double>(all.size()));
    EXPECT_NEAR(t.log_likelihood, expected, 1e-9 * std::abs(expected));
    EXPECT_EQ(t.k, 0u);
}

TEST(Likelihood, NonFiniteBicThrowsNamingCandidate) {
    LikelihoodConfig c;
    try {
        make_bic_terms(std::nan(""), 1, 1, 1, 10, 0, c, 17);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("candidate 17"), std::string::npos) << e.what();
    }
}

// Moving data, sensors and R̂ by one rigid motion leaves ln L unchanged (up to float rounding
// of the moved coordinates).
TEST(Likelihood, RigidMotionInvariance) {
    RandomCase rc = random_case(5, 2000, 1500);
    LikelihoodConfig c;
    const auto sig = compute_sigmas(rc.data, c);
    PointCloud all;
    for (const auto& s : rc.data.scans) all.insert(all.end(), s.points.begin(), s.points.end());
    const double before = evaluate_bic(all, sig, rc.rhat, 0, 0, c).log_likelihood;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(3.0, -1.0, 0.5);
    for (auto& s : rc.data.scans) {
        for (auto& p : s.points) p = (T * p.cast<double>()).cast<float>();
        s.T_world_sensor = T * s.T_world_sensor;
    }
    for (auto& r : rc.rhat) r = (T * r.cast<double>()).cast<float>();
    const auto sig2 = compute_sigmas(rc.data, c);
    PointCloud all2;
    for (const auto& s : rc.data.scans) all2.insert(all2.end(), s.points.begin(), s.points.end());
    const double after = evaluate_bic(all2, sig2, rc.rhat, 0, 0, c).log_likelihood;
    EXPECT_NEAR(after, before, 1e-6 * std::abs(before));
}

// Unknown criterion or sigma_alpha names are refused when the config is parsed
// (tests/pipeline/config_test.cpp); validate() checks the numbers.
TEST(Likelihood, ConfigValidation) {
    LikelihoodConfig c;
    EXPECT_NO_THROW(c.validate());
    c.lambda = 0;
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c = {};
    c.window_sigmas = 0.4;  // the bytes criterion goes down to 0.5 (coverage within σ)
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c.window_sigmas = 0.5;
    EXPECT_NO_THROW(c.validate());
    c.bits_per_point = 0.0;
    EXPECT_THROW(c.validate(), std::invalid_argument);
    c = {};
    c.bits_per_instance = std::numeric_limits<double>::infinity();
    EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace recur3d
