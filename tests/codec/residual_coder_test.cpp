// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The residual coder's fast paths against independent computations: its cells against
// quantize_scan (libm rounding, a comparison sort), its inlier count against a brute-force count
// on the decoded positions, and round_even against std::nearbyint.
#include "codec/residual_coder.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "codec/det_math.hpp"

namespace recur3d::codec {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNoBound = std::numeric_limits<double>::infinity();

TEST(DetMath, RoundEvenIsNearbyintInTheDefaultMode) {
    ASSERT_EQ(std::fegetround(), FE_TONEAREST);
    std::vector<double> xs = {0.0,
                              -0.0,
                              0.5,
                              1.5,
                              2.5,
                              -0.5,
                              -1.5,
                              -2.5,
                              1e-300,
                              0.49999999999999994,
                              -0.49999999999999994,
                              4503599627370495.5,
                              2251799813685247.5,
                              2251799813685248.0,
                              -2251799813685249.0,
                              1e300,
                              -1e300};
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-2e4, 2e4);
    for (int i = 0; i < 100000; ++i) xs.push_back(u(rng));
    for (int i = -4000; i <= 4000; ++i) xs.push_back(i * 0.25);  // every halfway case near 0
    for (double x : xs) {
        const double a = round_even(x), b = std::nearbyint(x);
        EXPECT_EQ(a, b) << x;
        EXPECT_EQ(std::signbit(a), std::signbit(b)) << x;
    }
}

// Points of a box-shaped room around a sensor with pose T, on a regular beam pattern with a
// little range noise, plus a few exact duplicates and points very near the sensor.
PointCloud room(const Eigen::Isometry3d& T, double alpha, std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, 0.004);
    PointCloud pts;
    for (double el = -0.9; el < 0.9; el += alpha)
        for (double az = -kPi; az < kPi; az += 0.7 * alpha) {
            const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                    std::sin(el));
            double t = 1e9;
            const Eigen::Vector3d lo(-4, -3, -1.2), hi(6, 5, 1.5);
            for (int a = 0; a < 3; ++a) {
                if (d[a] > 1e-9) t = std::min(t, hi[a] / d[a]);
                if (d[a] < -1e-9) t = std::min(t, lo[a] / d[a]);
            }
            pts.push_back((T * (d * (t + noise(rng)))).cast<float>());
        }
    for (int i = 0; i < 50; ++i) pts.push_back(pts[static_cast<std::size_t>(i) * 37]);
    pts.push_back((T * Eigen::Vector3d(1e-4, 0.0, 0.0)).cast<float>());  // coded at 1 mm
    return pts;
}

// σ_i = 1.5·tan(α/2)·range_i, the range from the sensor of pose T.
std::vector<double> sigmas_of(const PointCloud& pts, const Eigen::Isometry3d& T, double alpha) {
    std::vector<double> sigma(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
        sigma[i] = 1.5 * std::tan(0.5 * alpha) *
                   std::max((pts[i].cast<double>() - T.translation()).norm(), 1e-3);
    return sigma;
}

TEST(ResidualCoder, CellsEqualQuantizeScanAndInliersEqualABruteForceCount) {
    std::mt19937 rng(11);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()));
    T.pretranslate(Eigen::Vector3d(12.0, -3.0, 0.8));
    const double alpha = 0.012;
    const PointCloud pts = room(T, alpha, rng);
    const std::vector<double> sigma = sigmas_of(pts, T, alpha);
    for (double target : {0.6, 0.9, 0.99}) {
        ResidualConfig config;
        config.target_inliers = target;
        config.band_cells = 1024;
        const std::vector<std::uint8_t> covered(pts.size(), 0);
        ResidualReport rep;
        const ResidualScan coded = encode_residual(pts, covered, sigma, T, alpha, config, &rep);
        ASSERT_GT(coded.cells(), 0U);
        // The cells of the chosen grid, computed independently.
        const QuantizedScan q = quantize_scan(pts, T, coded.grid);
        ASSERT_EQ(coded.cells(), q.cells.size()) << target;
        const PointCloud expected = cell_positions(q.cells, T, coded.grid);
        PointCloud positions;
        const ResidualScan again =
            encode_residual(pts, covered, sigma, T, alpha, config, nullptr, &positions);
        EXPECT_EQ(again.bytes(), coded.bytes());
        EXPECT_EQ(positions, expected);  // what the encoder hands on instead of decoding
        const PointCloud decoded = decode_residual(coded, T);
        ASSERT_EQ(decoded.size(), expected.size());
        for (std::size_t i = 0; i < decoded.size(); ++i)
            ASSERT_EQ(decoded[i], expected[i]) << "cell " << i << " at target " << target;
        // Inliers: every point against its own cell's decoded position.
        std::size_t inliers = 0;
        for (std::size_t i = 0; i < pts.size(); ++i)
            if ((expected[q.cell_of_point[i]] - pts[i]).cast<double>().norm() <= sigma[i])
                ++inliers;
        EXPECT_EQ(rep.inliers, inliers) << target;
        EXPECT_EQ(rep.target_met,
                  static_cast<double>(inliers) >= target * static_cast<double>(pts.size()) - 1e-9);
    }
}

// The inlier estimate, two points at a time, against the same formulas one point and one step at
// a time with the library's rounding (std::nearbyint, std::floor): random points, points on the
// cells' edges (where ⌊·⌋ and the clamps decide) and at the poles and the seam, in clouds of
// sizes around the block and pair boundaries.
TEST(ResidualCoder, InlierEstimateEqualsOnePointAtATime) {
    const double alpha = 0.0087;
    const std::vector<double> af{0.4, 0.5, 0.7, 1.0, 1.2};
    const std::vector<double> rf{0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0};  // odd: a padded pair
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto polar = [](double range, double az, double el) {
        return PolarPoint{range, std::log(range), az, el, std::cos(el), std::sin(el)};
    };
    std::vector<PolarPoint> all;
    std::vector<double> all_sigma;
    for (int i = 0; i < 3000; ++i) {
        const double range = 0.3 * std::pow(300.0, u(rng));
        double az = -kPi + 2.0 * kPi * u(rng), el = -0.5 * kPi + kPi * u(rng);
        if (i % 5 == 1) az = -kPi + std::floor(u(rng) * 200.0) * af[i % af.size()] * alpha;
        if (i % 5 == 2) el = -0.5 * kPi + std::floor(u(rng) * 100.0) * af[i % af.size()] * alpha;
        if (i % 97 == 3) az = kPi;
        if (i % 89 == 4) el = (i % 2 ? 0.5 : -0.5) * kPi;
        all.push_back(polar(range, az, el));
        all_sigma.push_back((0.3 + 2.0 * u(rng)) * range * std::tan(0.5 * alpha));
    }
    const auto one_at_a_time = [&](std::size_t n) {
        std::vector<std::size_t> counts(af.size() * rf.size(), 0);
        const auto omc = [](double x) { return x * x * (0.5 - x * x / 24.0); };
        for (std::size_t i = 0; i < n; ++i) {
            const PolarPoint& p = all[i];
            for (std::size_t a = 0; a < af.size(); ++a) {
                const SphericalGrid g = make_grid(alpha, af[a], 1.0);
                const int col =
                    std::clamp(static_cast<int>(std::floor((p.azimuth + kPi) / g.azimuth_step_rad)),
                               0, g.columns() - 1);
                const int row = std::clamp(
                    static_cast<int>(std::floor((p.elevation + 0.5 * kPi) / g.elevation_step_rad)),
                    0, g.rows() - 1);
                const double d_az = p.azimuth - (-kPi + (col + 0.5) * g.azimuth_step_rad);
                const double d_el = p.elevation - (-0.5 * kPi + (row + 0.5) * g.elevation_step_rad);
                const double cos_el_c =
                    p.cos_elevation * (1.0 - 0.5 * d_el * d_el) + p.sin_elevation * d_el;
                const double gap = omc(d_el) + p.cos_elevation * cos_el_c * omc(d_az);
                for (std::size_t s = 0; s < rf.size(); ++s) {
                    const double step = rf[s] * std::tan(0.5 * alpha);
                    const double delta = std::nearbyint(p.log_range / step) * step - p.log_range;
                    const double ratio = 1.0 + delta * (1.0 + delta * (0.5 + delta / 6.0));
                    const double dr = p.range * (ratio - 1.0);
                    const double scale = 2.0 * p.range * p.range * ratio;
                    if (dr * dr + scale * gap <= all_sigma[i] * all_sigma[i])
                        ++counts[a * rf.size() + s];
                }
            }
        }
        return counts;
    };
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{63},
                          std::size_t{64}, std::size_t{65}, std::size_t{129}, all.size()}) {
        const std::vector<std::size_t> expected = one_at_a_time(n);
        const std::vector<std::size_t> counts =
            inliers_per_step(std::span(all).first(n), std::span(all_sigma).first(n), alpha, af, rf);
        EXPECT_EQ(counts, expected) << n << " points";
        if (n == all.size()) {  // neither all nor none inside: the comparisons decide
            EXPECT_GT(*std::max_element(counts.begin(), counts.end()), n / 2);
            EXPECT_LT(*std::min_element(counts.begin(), counts.end()), n / 2);
        }
    }
}

// The price the report gives is the coder's own count of the cells the estimate chose (here from
// quantize_scan, independently of the rate control), the coded bands take at least that many
// bits, and a residual is given up exactly when that price reaches give_up_bits: at each angular
// step alone and at all of them, with a quarter of the points covered. The price is handed to
// on_priced once, before the residual is coded, and not when it is given up.
TEST(ResidualCoder, GivesUpExactlyAtItsPriceWhichTheBandsExceed) {
    std::mt19937 rng(17);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.pretranslate(Eigen::Vector3d(-2.0, 1.0, 0.3));
    const double alpha = 0.012;
    const PointCloud pts = room(T, alpha, rng);
    const std::vector<double> sigma = sigmas_of(pts, T, alpha);
    std::vector<std::uint8_t> covered(pts.size(), 0);
    PointCloud todo;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        covered[i] = i % 4 == 0 ? 1 : 0;
        if (!covered[i]) todo.push_back(pts[i]);
    }
    ResidualConfig all;
    all.band_cells = 1024;
    std::vector<ResidualConfig> configs{all};
    for (double f : all.angle_factors) {
        ResidualConfig one = all;
        one.angle_factors = {f};
        configs.push_back(one);
    }
    std::size_t counted = 0;
    double least_single = std::numeric_limits<double>::infinity(), price_all = 0.0;
    for (const ResidualConfig& config : configs) {
        SCOPED_TRACE(config.angle_factors.size() == 1 ? config.angle_factors.front() : 0.0);
        ResidualReport rep;
        std::vector<double> handed;
        const auto hand = [&handed](double bits) { handed.push_back(bits); };
        const ResidualScan coded = encode_residual(pts, covered, sigma, T, alpha, config, &rep,
                                                   nullptr, kNoBound, nullptr, hand);
        ASSERT_GT(rep.price_bits, 0.0);
        EXPECT_EQ(handed, std::vector<double>{rep.price_bits});
        if (config.angle_factors.size() == 1)
            least_single = std::min(least_single, rep.price_bits);
        else
            price_all = rep.price_bits;
        EXPECT_FALSE(rep.given_up);
        EXPECT_LE(rep.price_bits, 8.0 * static_cast<double>(coded.bytes()));
        // Where the exact count kept the estimate's grid, the price is that grid's count.
        const auto counts = [&](const SphericalGrid& g) {
            return cells_cost_bits(quantize_scan(todo, T, g).cells, g);
        };
        if (rep.price_bits == counts(coded.grid)) ++counted;
        ResidualReport at, above;
        handed.clear();
        const ResidualScan none = encode_residual(pts, covered, sigma, T, alpha, config, &at,
                                                  nullptr, rep.price_bits, nullptr, hand);
        EXPECT_TRUE(at.given_up);
        EXPECT_TRUE(handed.empty());
        EXPECT_TRUE(none.bands.empty());
        EXPECT_EQ(at.price_bits, rep.price_bits);
        const ResidualScan again = encode_residual(pts, covered, sigma, T, alpha, config, &above,
                                                   nullptr, std::nextafter(rep.price_bits, 1e300));
        EXPECT_FALSE(above.given_up);
        EXPECT_EQ(again.bytes(), coded.bytes());
    }
    EXPECT_GE(counted, configs.size() / 2);
    // The steps priced together (counts stop once they pass the least so far) choose the least
    // of the prices each step has alone.
    EXPECT_EQ(price_all, least_single);
}

// A coding of what instances leave, with what the whole scan's coding kept (ResidualReuse),
// equals the same coding computed afresh: the report (price and inliers to the bit), the bytes
// and the decoded points, for the angular steps near a choice and for all of them, with a
// clustered quarter of the points covered. A reuse whose counts are wiped changes the result
// (so it is read), and one made for other σ (another array) is not used.
TEST(ResidualCoder, ReusedPolarAndCountsGiveTheSameCodingAsAfresh) {
    std::mt19937 rng(23);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.rotate(Eigen::AngleAxisd(-0.3, Eigen::Vector3d(0.1, -0.2, 1.0).normalized()));
    T.pretranslate(Eigen::Vector3d(3.0, 7.0, -0.4));
    const double alpha = 0.012;
    const PointCloud pts = room(T, alpha, rng);
    const std::vector<double> sigma = sigmas_of(pts, T, alpha);
    ResidualConfig all;
    all.band_cells = 1024;
    const double inf = std::numeric_limits<double>::infinity();
    ResidualReuse reuse;
    const std::vector<std::uint8_t> none(pts.size(), 0);
    const ResidualScan direct =
        encode_residual(pts, none, sigma, T, alpha, all, nullptr, nullptr, inf, &reuse);
    ASSERT_EQ(reuse.polar.size(), pts.size());
    ASSERT_EQ(reuse.counts.size(), all.angle_factors.size() * all.range_factors.size());
    const std::vector<std::size_t> kept_counts = reuse.counts;
    // Covered: the points in front of the sensor's x axis within a metre and a half of a corner,
    // and every seventh point.
    std::vector<std::uint8_t> covered(pts.size(), 0);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const Eigen::Vector3d p = T.inverse() * pts[i].cast<double>();
        covered[i] = (p - Eigen::Vector3d(6.0, 5.0, 0.0)).norm() < 3.5 || i % 7 == 0 ? 1 : 0;
    }
    const auto n_covered = static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 1));
    ASSERT_GT(n_covered, pts.size() / 8);
    ASSERT_LT(n_covered, pts.size() / 2);
    ResidualConfig near = all;
    near.angle_factors = {0.6, 0.7, 0.8};
    for (const ResidualConfig& config : {near, all}) {
        SCOPED_TRACE(config.angle_factors.size());
        for (double target : {0.9, 0.97}) {
            ResidualConfig c = config;
            c.target_inliers = target;
            ResidualReport fresh_rep, reused_rep;
            PointCloud fresh_points, reused_points;
            const ResidualScan fresh =
                encode_residual(pts, covered, sigma, T, alpha, c, &fresh_rep, &fresh_points);
            const ResidualScan reused = encode_residual(pts, covered, sigma, T, alpha, c,
                                                        &reused_rep, &reused_points, inf, &reuse);
            ASSERT_GT(fresh.cells(), 0U);
            EXPECT_EQ(reused_rep.price_bits, fresh_rep.price_bits);
            EXPECT_EQ(reused_rep.inliers, fresh_rep.inliers);
            EXPECT_EQ(reused_rep.coded_points, fresh_rep.coded_points);
            EXPECT_EQ(reused_rep.angle_factor, fresh_rep.angle_factor);
            EXPECT_EQ(reused_rep.range_factor, fresh_rep.range_factor);
            EXPECT_EQ(reused_rep.target_met, fresh_rep.target_met);
            ASSERT_EQ(reused.bands.size(), fresh.bands.size());
            for (std::size_t b = 0; b < fresh.bands.size(); ++b)
                EXPECT_EQ(reused.bands[b].bytes, fresh.bands[b].bytes) << "band " << b;
            EXPECT_EQ(reused_points, fresh_points);
            EXPECT_EQ(reuse.counts, kept_counts);  // a coding of a part leaves the reuse alone
            // Wiped counts: no step meets the target by the estimate, so the finest is coded.
            ResidualReuse wiped = reuse;
            std::fill(wiped.counts.begin(), wiped.counts.end(), 0);
            ResidualReport wiped_rep;
            encode_residual(pts, covered, sigma, T, alpha, c, &wiped_rep, nullptr, inf, &wiped);
            EXPECT_NE(wiped_rep.price_bits, fresh_rep.price_bits);
            // Made for other σ (equal values, another array): not used.
            const std::vector<double> other_sigma = sigma;
            ResidualReport other_rep;
            encode_residual(pts, covered, other_sigma, T, alpha, c, &other_rep, nullptr, inf,
                            &wiped);
            EXPECT_EQ(other_rep.price_bits, fresh_rep.price_bits);
            EXPECT_EQ(other_rep.angle_factor, fresh_rep.angle_factor);
        }
    }
    EXPECT_GT(direct.cells(), 0U);
}

TEST(ResidualCoder, SameBytesWhateverTheThreadCount) {
    std::mt19937 rng(5);
    const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const double alpha = 0.01;
    const PointCloud pts = room(T, alpha, rng);
    std::vector<double> sigma(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
        sigma[i] = std::tan(0.5 * alpha) * std::max(pts[i].cast<double>().norm(), 1e-3);
    const std::vector<std::uint8_t> covered(pts.size(), 0);
    ResidualConfig config;
    config.band_cells = 1024;
    std::vector<std::vector<std::uint8_t>> streams;
    for (int threads : {1, 2, 4}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
        const ResidualScan coded = encode_residual(pts, covered, sigma, T, alpha, config);
        std::vector<std::uint8_t> all;
        for (const auto& b : coded.bands) all.insert(all.end(), b.bytes.begin(), b.bytes.end());
        streams.push_back(all);
    }
    EXPECT_EQ(streams[0], streams[1]);
    EXPECT_EQ(streams[0], streams[2]);
}

}  // namespace
}  // namespace recur3d::codec
