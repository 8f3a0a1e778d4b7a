// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The interest detector against a slow reimplementation of what its header documents: the
// response as a 2-D difference of Gaussians over every pixel of the image (not separable, no
// precomputed weights), and non-maximum suppression by brute force over all points in 3-D.
#include "stages/interest_points.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim/simulator.hpp"

namespace recur3d {
namespace {

constexpr double kPi = std::numbers::pi;

// The response of one pixel, straight from the documentation: the kernel spans δ/2 at the
// pixel's range r0 (atan2(δ/2, r0)/α pixels per axis, at least one), is sampled every `stride`
// pixels so that at most max_kernel_px samples lie on each side, and never wraps onto itself
// along the ring; σ_outer = half the kernel radius, σ_inner = σ_outer/2; offsets are clamped
// to ±δ/2; the DoG of the weighted means is divided by δ/2 and clamped to [−1, 1].
double reference_response(const RangeImage& image, int row, int col, double delta, int max_px) {
    const double half_delta = 0.5 * delta;
    const double r0 = image.range(row, col);
    const double theta = std::atan2(half_delta, r0);
    const double rh = std::max(1.0, theta / image.alpha_h_rad());
    const double rv = std::max(1.0, theta / image.alpha_v_rad());
    const int stride = std::max(1, static_cast<int>(std::ceil(std::max(rh, rv) / max_px)));
    const int reach_h = std::min(static_cast<int>(rh) / stride, (image.width() - 1) / 2 / stride);
    const int reach_v = static_cast<int>(rv) / stride;
    double sum_out = 0.0, w_out = 0.0, sum_in = 0.0, w_in = 0.0;
    for (int r = 0; r < image.height(); ++r) {
        for (int c = 0; c < image.width(); ++c) {
            if (image.point(r, c) == RangeImage::kNoPoint) continue;
            // Signed column offset the short way round the ring.
            int dc = c - col;
            if (dc > image.width() / 2) dc -= image.width();
            if (dc < -image.width() / 2) dc += image.width();
            const int dr = r - row;
            if (dr % stride != 0 || dc % stride != 0) continue;
            if (std::abs(dr) > reach_v * stride || std::abs(dc) > reach_h * stride) continue;
            const double x = dc / (0.5 * rh);
            const double y = dr / (0.5 * rv);
            const double wo = std::exp(-0.5 * (x * x + y * y));
            const double wi = std::exp(-0.5 * 4.0 * (x * x + y * y));  // σ/2
            const double d = std::clamp(image.range(r, c) - r0, -half_delta, half_delta);
            sum_out += wo * d;
            w_out += wo;
            sum_in += wi * d;
            w_in += wi;
        }
    }
    return std::clamp((sum_out / w_out - sum_in / w_in) / half_delta, -1.0, 1.0);
}

// A scan of one point per pixel centre, sensor at `origin`, square pixels α: a spherical
// background at 3 m (constant range, so a flat range image), a block sticking out to 2.6 m,
// a recess back to 3.4 m and a few pixels without a return.
constexpr double kAlpha = 0.01;
constexpr int kCols = 60;  // pixel columns 290..349 of the 629-column ring (azimuth ≈ ±0.3 rad)
constexpr int kRows = 30;  // elevation bands −15..14

double synthetic_range(int i_el, int j) {
    if (i_el >= -4 && i_el < 2 && j >= 10 && j < 16) return 2.6;  // block (6 × 6 pixels)
    if (i_el >= 3 && i_el < 7 && j >= 38 && j < 42) return 3.4;   // recess (4 × 4 pixels)
    return 3.0;
}

Scan synthetic_scan() {
    Scan s;
    s.name = "synthetic";
    s.T_world_sensor.translation() = Eigen::Vector3d(0.5, -1.0, 1.2);
    s.alpha_h_rad = kAlpha;
    s.alpha_v_rad = kAlpha;
    for (int i_el = -15; i_el < -15 + kRows; ++i_el) {
        for (int j = 0; j < kCols; ++j) {
            if (i_el == 10 && (j == 20 || j == 21)) continue;  // no return here
            const double az = -kPi + (290 + j + 0.5) * kAlpha;
            const double el = (i_el + 0.5) * kAlpha;
            const double r = synthetic_range(i_el, j);
            const Eigen::Vector3d p(r * std::cos(el) * std::cos(az),
                                    r * std::cos(el) * std::sin(az), r * std::sin(el));
            s.points.push_back((s.T_world_sensor * p).cast<float>());
        }
    }
    s.raw_points = s.points.size();
    return s;
}

void expect_responses_match_reference(const Scan& scan,
                                      const RangeImage& image,
                                      double delta,
                                      const InterestPointConfig& config) {
    const std::vector<float> got = interest_responses(image, delta, config, scan.points.size());
    ASSERT_EQ(got.size(), scan.points.size());
    std::vector<bool> holds_pixel(scan.points.size(), false);
    for (int r = 0; r < image.height(); ++r) {
        for (int c = 0; c < image.width(); ++c) {
            const std::uint32_t i = image.point(r, c);
            if (i == RangeImage::kNoPoint) continue;
            holds_pixel[i] = true;
            EXPECT_NEAR(got[i], reference_response(image, r, c, delta, config.max_kernel_px), 1e-6)
                << "pixel " << r << "," << c;
        }
    }
    for (std::size_t i = 0; i < got.size(); ++i) {
        if (!holds_pixel[i]) {
            EXPECT_EQ(got[i], 0.0F) << "point " << i << " holds no pixel";
        }
        EXPECT_LE(std::abs(got[i]), 1.0F);
    }
}

float squared_dist(const Point3f& a, const Point3f& b) {
    float s = 0.0F;
    for (int d = 0; d < 3; ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
    return s;
}

// Detection by brute force over every pair of points: threshold, then a candidate is kept if
// no point within δ/2 is stronger (ties: the lower index). With smooth_radius_factor > 0 the
// strength is the Gaussian mean (σ = ρ/2) of the same-sign responses within ρ = factor·δ, and
// only candidates compete.
InterestPoints brute_force_detect(const Scan& scan,
                                  const std::vector<float>& response,
                                  double delta,
                                  const InterestPointConfig& config) {
    const std::size_t n = scan.points.size();
    std::vector<bool> candidate(n, false);
    InterestPoints out;
    for (std::size_t i = 0; i < n; ++i) {
        candidate[i] = response[i] != 0.0F && std::abs(response[i]) >= config.threshold;
        out.candidates += candidate[i] ? 1 : 0;
    }
    std::vector<float> strength(n, 0.0F);
    for (std::size_t i = 0; i < n; ++i) strength[i] = std::abs(response[i]);
    if (config.smooth_radius_factor > 0.0) {
        const double rho = config.smooth_radius_factor * delta;
        const float rho_f = static_cast<float>(rho);
        std::vector<float> smooth(n, 0.0F);
        for (std::size_t i = 0; i < n; ++i) {
            if (!candidate[i]) continue;
            const float sign = response[i] > 0.0F ? 1.0F : -1.0F;
            // In (distance, index) order, the order the kd-tree returns them in.
            std::vector<std::pair<float, std::size_t>> near;
            for (std::size_t j = 0; j < n; ++j) {
                const float d2 = squared_dist(scan.points[i], scan.points[j]);
                if (d2 < rho_f * rho_f) near.emplace_back(d2, j);
            }
            std::sort(near.begin(), near.end());
            double sum = 0.0, weight = 0.0;
            for (const auto& [d2, j] : near) {
                const double w = std::exp(-static_cast<double>(d2) / (0.5 * rho * rho));
                sum += w * std::max(0.0F, sign * response[j]);
                weight += w;
            }
            smooth[i] = static_cast<float>(sum / weight);
        }
        strength = smooth;
    }
    const auto radius = static_cast<float>(0.5 * delta);
    for (std::size_t i = 0; i < n; ++i) {
        if (!candidate[i]) continue;
        bool best = true;
        for (std::size_t j = 0; j < n && best; ++j) {
            if (squared_dist(scan.points[i], scan.points[j]) >= radius * radius) continue;
            if (strength[j] > strength[i] || (strength[j] == strength[i] && j < i)) best = false;
        }
        if (!best) continue;
        out.points.push_back(static_cast<std::uint32_t>(i));
        out.responses.push_back(response[i]);
    }
    return out;
}

void expect_detection_matches_brute_force(const Scan& scan,
                                          double delta,
                                          const InterestPointConfig& config) {
    const RangeImage image(scan);
    const KdTree tree(scan.points);
    const InterestPoints got = detect_interest_points(scan, image, tree, delta, config);
    const std::vector<float> response =
        interest_responses(image, delta, config, scan.points.size());
    const InterestPoints want = brute_force_detect(scan, response, delta, config);
    EXPECT_EQ(got.candidates, want.candidates);
    EXPECT_EQ(got.points, want.points);
    EXPECT_EQ(got.responses, want.responses);
    ASSERT_FALSE(got.points.empty()) << "the scene has no interest point: the test shows nothing";
    EXPECT_TRUE(std::is_sorted(got.points.begin(), got.points.end()));
    for (std::size_t k = 0; k < got.points.size(); ++k) {
        EXPECT_GE(std::abs(got.responses[k]), config.threshold);
        EXPECT_EQ(got.responses[k], response[got.points[k]]);
    }
}

TEST(InterestResponses, MatchTheReferenceOnASyntheticImage) {
    const Scan scan = synthetic_scan();
    const RangeImage image(scan);
    ASSERT_EQ(image.occupied(), scan.points.size());  // one point per pixel
    InterestPointConfig config;
    // δ/2 = 0.12 m spans 4 pixels at 3 m: stride 1; then a kernel wider than max_kernel_px.
    expect_responses_match_reference(scan, image, 0.24, config);
    config.max_kernel_px = 2;
    expect_responses_match_reference(scan, image, 0.24, config);
    config.max_kernel_px = 8;
    expect_responses_match_reference(scan, image, 0.6, config);
}

TEST(InterestResponses, FlatIsZeroBumpsArePositiveHollowsNegative) {
    const Scan scan = synthetic_scan();
    const RangeImage image(scan);
    const std::vector<float> response =
        interest_responses(image, 0.24, InterestPointConfig{}, scan.points.size());
    auto at = [&](int i_el, int j) {
        const int row = i_el + 15;
        return response[image.point(row, 290 + j)];
    };
    EXPECT_EQ(at(-12, 50), 0.0F);  // constant range all round: every offset is 0
    EXPECT_EQ(at(12, 5), 0.0F);
    EXPECT_GT(at(-2, 12), 0.1F);  // inside the block, nearer than its surroundings
    EXPECT_LT(at(4, 39), -0.1F);  // inside the recess
    EXPECT_LT(at(-2, 9), 0.0F);   // the background just beside the block: a valley
    // The block is deeper than δ/2: offsets are clamped, so a deeper block responds alike.
    Scan deeper = scan;
    const Eigen::Vector3d o = sensor_origin(scan);
    for (auto& p : deeper.points) {
        const Eigen::Vector3d v = p.cast<double>() - o;
        if (v.norm() < 2.8) p = (o + v.normalized() * 2.0).cast<float>();
    }
    const RangeImage deeper_image(deeper);
    const std::vector<float> deeper_response =
        interest_responses(deeper_image, 0.24, InterestPointConfig{}, deeper.points.size());
    // Points outside the block see the same clamped offsets (kernel radii there are unchanged).
    EXPECT_EQ(deeper_response[image.point(-2 + 15, 290 + 9)], at(-2, 9));
}

TEST(InterestResponses, MatchTheReferenceOnASimulatedScan) {
    // Small kernels everywhere (δ = 0.1 m at 1–4 m), a narrow image: every pixel checked.
    const Dataset d = simulate_preset("tiny", 2, SimulatorConfig{});
    const RangeImage image(d.scans[0]);
    InterestPointConfig config;
    config.max_kernel_px = 3;
    expect_responses_match_reference(d.scans[0], image, 0.1, config);
}

TEST(InterestPoints, SuppressionMatchesBruteForceOnASyntheticImage) {
    InterestPointConfig config;
    config.threshold = 0.05;
    expect_detection_matches_brute_force(synthetic_scan(), 0.24, config);
}

TEST(InterestPoints, SuppressionMatchesBruteForceOnASimulatedScan) {
    const Dataset d = simulate_preset("tiny", 2, SimulatorConfig{});
    InterestPointConfig config;  // the defaults
    expect_detection_matches_brute_force(d.scans[0], 0.1, config);
    config.threshold = 0.3;
    expect_detection_matches_brute_force(d.scans[0], 0.1, config);
}

TEST(InterestPoints, SmoothedSuppressionMatchesBruteForce) {
    const Dataset d = simulate_preset("tiny", 2, SimulatorConfig{});
    InterestPointConfig config;
    config.smooth_radius_factor = 0.25;
    expect_detection_matches_brute_force(d.scans[0], 0.1, config);
    config.smooth_radius_factor = 1.0;
    expect_detection_matches_brute_force(synthetic_scan(), 0.24, config);
}

TEST(InterestPoints, DisabledOrEmptyGivesNone) {
    const Scan scan = synthetic_scan();
    const RangeImage image(scan);
    const KdTree tree(scan.points);
    InterestPointConfig off;
    off.enabled = false;
    const InterestPoints none = detect_interest_points(scan, image, tree, 0.24, off);
    EXPECT_TRUE(none.points.empty());
    EXPECT_EQ(none.candidates, 0u);

    Scan empty;
    empty.alpha_h_rad = empty.alpha_v_rad = 0.01;
    const RangeImage empty_image(empty);
    const KdTree empty_tree(empty.points);
    const InterestPoints e =
        detect_interest_points(empty, empty_image, empty_tree, 0.24, InterestPointConfig{});
    EXPECT_TRUE(e.points.empty());
    EXPECT_EQ(e.candidates, 0u);

    // A threshold above every response: candidates none, points none.
    InterestPointConfig high;
    high.threshold = 1.5;
    const InterestPoints h = detect_interest_points(scan, image, tree, 0.24, high);
    EXPECT_EQ(h.candidates, 0u);
    EXPECT_TRUE(h.points.empty());
}

}  // namespace
}  // namespace recur3d
