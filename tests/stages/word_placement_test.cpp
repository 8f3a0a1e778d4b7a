// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Placing a known alphabet's words (stages/word_placement.hpp) against brute force: which
// instances fit, what each kept one newly explains, that the greedy left nothing that pays,
// thread independence, and the spherical buckets' neighbourhood.
#include "stages/word_placement.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tests/stages/feature_scenes.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

constexpr double kAlpha = 0.5 * std::numbers::pi / 180.0;

// A wall 4 m in front of the sensor (x = 4), seen over ±0.4 rad azimuth and ±0.3 rad elevation.
Scan wall_scan() {
    test::ScanSpec spec;
    spec.T_world_sensor = Eigen::Translation3d(0, 0, 1.5) * Eigen::Isometry3d::Identity();
    spec.alpha_rad = kAlpha;
    spec.az_min = -0.4;
    spec.az_max = 0.4;
    spec.el_min = -0.3;
    spec.el_max = 0.3;
    spec.noise_m = 0.002;
    return test::cast_scan({test::make_box({4.05, 0, 1.5}, {0.05, 3, 1.5})}, spec);
}

// σ_i = λ·range_i·tan(α/2), λ = 1.
std::vector<double> sigmas_of(const Scan& scan) {
    std::vector<double> s;
    const Eigen::Vector3d o = scan.T_world_sensor.translation();
    for (const Point3f& p : scan.points)
        s.push_back((p.cast<double>() - o).norm() * std::tan(0.5 * kAlpha));
    return s;
}

// A word: points on a disk of radius r in its x-y plane at height z, spacing h.
Word disk_word(double r, double z, double h, float descriptor_value) {
    Word w;
    for (double x = -r; x <= r + 1e-9; x += h)
        for (double y = -r; y <= r + 1e-9; y += h)
            if (x * x + y * y <= r * r)
                w.points.push_back(Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y),
                                                   static_cast<float>(z)));
    w.descriptor.assign(4, descriptor_value);
    return w;
}

// Features every `step`-th point, frames facing the sensor, descriptors all zero.
std::vector<Feature> wall_features(const Scan& scan, std::size_t step) {
    std::vector<Feature> out;
    for (std::size_t i = 0; i < scan.points.size(); i += step) {
        Feature f;
        f.T_world_feature =
            test::upright_frame(scan.points[i].cast<double>(), Eigen::Vector3d(-1, 0, 0));
        f.descriptor.assign(4, 0.0F);
        f.point_index = static_cast<std::uint32_t>(i);
        out.push_back(f);
    }
    return out;
}

PointCloud placed_points(const Word& w, const Eigen::Isometry3d& T) {
    PointCloud out;
    for (const Point3f& p : w.points) out.push_back((T * p.cast<double>()).cast<float>());
    return out;
}

// Brute force: the data points within k·σ_i of some point of `placed`.
std::vector<std::uint8_t> within(const Scan& scan,
                                 const std::vector<double>& sigma,
                                 const PointCloud& placed,
                                 double k) {
    std::vector<std::uint8_t> out(scan.points.size(), 0);
    for (std::size_t i = 0; i < scan.points.size(); ++i)
        for (const Point3f& q : placed)
            if ((scan.points[i].cast<double>() - q.cast<double>()).norm() <= k * sigma[i]) {
                out[i] = 1;
                break;
            }
    return out;
}

// Brute force: does the instance fit (min_fit of its points within fit_sigmas·σ_i of a point)?
bool fits(const Scan& scan,
          const std::vector<double>& sigma,
          const PointCloud& placed,
          const PlacementConfig& c) {
    std::size_t ok = 0;
    for (const Point3f& q : placed) {
        for (std::size_t i = 0; i < scan.points.size(); ++i)
            if ((scan.points[i].cast<double>() - q.cast<double>()).norm() <=
                c.fit_sigmas * sigma[i]) {
                ++ok;
                break;
            }
    }
    const auto misses = placed.size() - ok;
    return misses <= static_cast<std::size_t>(
                         std::floor((1.0 - c.min_fit) * static_cast<double>(placed.size())));
}

TEST(WordPlacement, LeastGainIsTheInstancePriceOverThePointPrice) {
    PlacementConfig c;
    c.bits_per_instance = 44.0;
    c.bits_per_point = 4.0;
    EXPECT_EQ(min_gain(c), 12U);  // 11 points pay exactly 44 bits: not more than the instance
    c.bits_per_point = 3.48;
    EXPECT_EQ(min_gain(c), 13U);  // 44 / 3.48 = 12.6
}

TEST(WordPlacement, KeptInstancesMatchBruteForceAndNothingLeftPays) {
    const Scan scan = wall_scan();
    const std::vector<double> sigma = sigmas_of(scan);
    ASSERT_GT(scan.points.size(), 3000U);
    Alphabet alphabet;
    alphabet.delta_m = 0.15;
    alphabet.words.push_back(disk_word(0.15, 0.0, 0.03, 0.0F));
    const std::vector<Feature> features = wall_features(scan, 37);
    PlacementConfig c;
    c.bits_per_point = 3.0;
    const Placement p = place_words(scan, sigma, features, alphabet, ModelConfig{}, c);
    ASSERT_FALSE(p.instances.empty());
    EXPECT_EQ(p.candidates, features.size());

    std::size_t fitting = 0;
    for (const Feature& f : features)
        fitting += fits(scan, sigma, placed_points(alphabet.words[0], f.T_world_feature), c);
    EXPECT_EQ(p.fitting, fitting);

    // Each kept instance newly explains exactly what brute force says, and pays.
    std::vector<std::uint8_t> explained(scan.points.size(), 0);
    std::size_t total = 0;
    for (std::size_t k = 0; k < p.instances.size(); ++k) {
        const auto mine =
            within(scan, sigma, placed_points(alphabet.words[0], p.instances[k].T_world_word),
                   c.coverage_sigmas);
        std::uint32_t fresh = 0;
        for (std::size_t i = 0; i < mine.size(); ++i)
            if (mine[i] && !explained[i]) {
                ++fresh;
                explained[i] = 1;
            }
        EXPECT_EQ(fresh, p.gain[k]) << k;
        EXPECT_GT(fresh * c.bits_per_point, c.bits_per_instance) << k;
        total += fresh;
    }
    EXPECT_EQ(p.explained, total);
    // Greedy ran to the end: no fitting instance left would explain enough new points to pay.
    for (const Feature& f : features) {
        const PointCloud placed = placed_points(alphabet.words[0], f.T_world_feature);
        if (!fits(scan, sigma, placed, c)) continue;
        const auto mine = within(scan, sigma, placed, c.coverage_sigmas);
        std::uint32_t fresh = 0;
        for (std::size_t i = 0; i < mine.size(); ++i) fresh += mine[i] && !explained[i];
        EXPECT_LT(fresh, min_gain(c));
    }
}

TEST(WordPlacement, AWordThatDoesNotFitTheSurfaceIsNeverPlaced) {
    const Scan scan = wall_scan();
    const std::vector<double> sigma = sigmas_of(scan);
    Alphabet alphabet;
    alphabet.delta_m = 0.15;
    // 8 cm in front of the wall: over 4σ at 4 m (σ ≈ 1.7 cm).
    alphabet.words.push_back(disk_word(0.15, 0.08, 0.03, 0.0F));
    const Placement p =
        place_words(scan, sigma, wall_features(scan, 37), alphabet, ModelConfig{}, {});
    EXPECT_GT(p.candidates, 0U);
    EXPECT_EQ(p.fitting, 0U);
    EXPECT_TRUE(p.instances.empty());
}

TEST(WordPlacement, SameInstancesWhateverTheThreadCount) {
    const Scan scan = wall_scan();
    const std::vector<double> sigma = sigmas_of(scan);
    Alphabet alphabet;
    alphabet.delta_m = 0.15;
    alphabet.words.push_back(disk_word(0.15, 0.0, 0.03, 0.0F));
    alphabet.words.push_back(disk_word(0.10, 0.0, 0.02, 0.0F));  // same descriptor: ties to 0
    const std::vector<Feature> features = wall_features(scan, 11);
    Placement one, two;
    tbb::task_arena(1).execute(
        [&] { one = place_words(scan, sigma, features, alphabet, ModelConfig{}, {}); });
    tbb::task_arena(2).execute(
        [&] { two = place_words(scan, sigma, features, alphabet, ModelConfig{}, {}); });
    ASSERT_EQ(one.instances.size(), two.instances.size());
    ASSERT_FALSE(one.instances.empty());
    for (std::size_t k = 0; k < one.instances.size(); ++k) {
        EXPECT_EQ(one.instances[k].feature, two.instances[k].feature);
        EXPECT_EQ(one.instances[k].word, 0U);
        EXPECT_EQ(one.gain[k], two.gain[k]);
    }
}

TEST(WordPlacement, BucketsVisitEveryPointWithinReach) {
    const Scan scan = wall_scan();
    const std::vector<double> sigma = sigmas_of(scan);
    const SphericalBuckets buckets(scan, sigma);
    std::mt19937 rng(3);
    std::uniform_int_distribution<std::size_t> pick(0, scan.points.size() - 1);
    std::normal_distribution<double> off(0.0, 0.02);
    for (int t = 0; t < 200; ++t) {
        const Point3f q =
            scan.points[pick(rng)] + Eigen::Vector3d(off(rng), off(rng), off(rng)).cast<float>();
        std::vector<std::uint8_t> seen(scan.points.size(), 0);
        buckets.for_each_near(q, 2.0, [&](const SphericalBuckets::Entry& e) {
            EXPECT_EQ(e.point, scan.points[e.index]);
            EXPECT_EQ(e.sigma, sigma[e.index]);
            seen[e.index] = 1;
        });
        for (std::size_t i = 0; i < scan.points.size(); ++i) {
            if ((scan.points[i].cast<double>() - q.cast<double>()).norm() <= 2.0 * sigma[i]) {
                EXPECT_TRUE(seen[i]) << "query " << t << " point " << i;
            }
        }
    }
}

// The buckets' angle against the library's atan2 over every direction (a dense sweep, each
// octant's edges, and points far from and near the axes): within kBucketAngleError.
TEST(WordPlacement, BucketAngleIsAtan2WithinItsStatedError) {
    double worst = 0.0;
    const auto check = [&](double y, double x) {
        const double e = std::abs(bucket_angle(y, x) - std::atan2(y, x));
        worst = std::max(worst, std::min(e, 2.0 * std::numbers::pi - e));  // ±π are one angle
    };
    for (int k = 0; k <= 400000; ++k) {
        const double t = -std::numbers::pi + 2.0 * std::numbers::pi * k / 400000.0;
        for (const double r : {1e-3, 1.0, 37.5, 1e4}) check(r * std::sin(t), r * std::cos(t));
    }
    for (const double a : {0.0, 1e-12, 1.0, 1e6})
        for (const double b : {1e-9, 1.0, 2.5, 1e7})
            for (const double sy : {-1.0, 1.0})
                for (const double sx : {-1.0, 1.0}) {
                    check(sy * a, sx * b);
                    check(sy * b, sx * a);
                }
    EXPECT_LE(worst, kBucketAngleError);
    EXPECT_GT(worst, 1e-10);  // an approximation indeed, not the library's
    EXPECT_EQ(bucket_angle(0.0, 0.0), 0.0);
}

// The narrowed window on a full turn (the seam at ±π, elevations to ±1.2 rad) seen from a sensor
// far from the world origin (float positions there are coarse): every point within reach of a
// query is still visited, and the window is at most the one cell plus ⌊reach/cell⌋ either side.
TEST(WordPlacement, NarrowedWindowKeepsEveryPointWithinReachOnAFullTurn) {
    test::ScanSpec spec;
    spec.T_world_sensor = Eigen::Translation3d(512.3, -287.9, 31.5) *
                          Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                          Eigen::Isometry3d::Identity();
    spec.alpha_rad = kAlpha;
    spec.noise_m = 0.003;
    std::vector<test::Box> boxes = test::room();
    for (test::Box& b : boxes)
        b.T_world_box = spec.T_world_sensor * Eigen::Translation3d(0, 0, -1.5) * b.T_world_box;
    const Scan scan = test::cast_scan(boxes, spec);
    ASSERT_GT(scan.points.size(), 100000U);
    const std::vector<double> sigma = sigmas_of(scan);
    const SphericalBuckets buckets(scan, sigma);
    std::mt19937 rng(11);
    std::uniform_int_distribution<std::size_t> pick(0, scan.points.size() - 1);
    std::normal_distribution<double> off(0.0, 0.01);
    std::size_t narrowed = 0;
    for (int t = 0; t < 400; ++t) {
        const double sigmas_out = t % 2 == 0 ? 2.0 : 0.9;
        const Eigen::Vector3d q =
            scan.points[pick(rng)].cast<double>() + Eigen::Vector3d(off(rng), off(rng), off(rng));
        const Point3f qf = q.cast<float>();
        std::vector<std::uint8_t> seen(scan.points.size(), 0);
        buckets.for_each_near(qf, sigmas_out,
                              [&](const SphericalBuckets::Entry& e) { seen[e.index] = 1; });
        for (std::size_t i = 0; i < scan.points.size(); ++i) {
            if ((scan.points[i].cast<double>() - q).norm() <= sigmas_out * sigma[i]) {
                ASSERT_TRUE(seen[i]) << "query " << t << " point " << i;
            }
        }
        // The wide window: rows ±(1 + ⌊reach/α⌋), columns ±(1 + ⌊reach/(α cos e)⌋).
        const Eigen::Vector3d s = spec.T_world_sensor.inverse() * qf.cast<double>();
        const double elev = std::atan2(s.z(), std::hypot(s.x(), s.y()));
        const double reach = sigmas_out * std::tan(0.5 * kAlpha);
        const auto half_rows = static_cast<std::size_t>(1 + reach / kAlpha);
        const auto half_cols = static_cast<std::size_t>(1 + reach / (kAlpha * std::cos(elev)));
        const std::size_t wide = (2 * half_rows + 1) * (2 * half_cols + 1);
        const std::size_t cells = buckets.window(qf, sigmas_out).cells();
        EXPECT_LE(cells, wide) << "query " << t;
        EXPECT_GE(cells, 4U) << "query " << t;  // clipped at the grid's top or bottom row: 2 × 2
        if (sigmas_out == 2.0 && cells < wide) ++narrowed;
    }
    EXPECT_GT(narrowed, 150U);  // at 2σ most queries need 3 of the 5 rows and columns
}

TEST(WordPlacement, RefusesMismatchedInput) {
    const Scan scan = wall_scan();
    const std::vector<double> short_sigmas(3, 0.01);
    EXPECT_THROW(place_words(scan, short_sigmas, {}, Alphabet{}, ModelConfig{}, {}),
                 std::invalid_argument);
    PlacementConfig bad;
    bad.min_fit = 1.5;
    EXPECT_THROW(place_words(scan, sigmas_of(scan), {}, Alphabet{}, ModelConfig{}, bad),
                 std::invalid_argument);
}

}  // namespace
}  // namespace recur3d
