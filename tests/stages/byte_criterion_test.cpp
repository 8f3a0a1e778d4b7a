// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The bytes criterion (issue 12): on a scene where the answer is known — three shapes repeated
// many times, plus stray single points — learning picks whole-shape words, a one-point word
// never pays, the reduction by bytes keeps one instance a copy, and the incremental bits equal a
// full recomputation.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "stages/alphabet_learning.hpp"
#include "stages/instance_reduction.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

constexpr double kDelta = 0.1;
constexpr int kShapes = 3;
constexpr int kCopies = 15;
constexpr int kStrays = 6;
constexpr int kShapePoints = 100;

struct Scene {
    Dataset data;
    std::vector<Feature> features;
    std::vector<std::uint32_t> stray_features;
};

// A shape with no inner repetition: points spread at random in a ball of radius 7 cm (at least
// 1 cm apart), so only a word of the whole shape explains a copy.
PointCloud random_shape(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-0.07, 0.07);
    PointCloud pts;
    while (pts.size() < static_cast<std::size_t>(kShapePoints)) {
        const Eigen::Vector3d p(u(rng), u(rng), u(rng));
        if (p.norm() > 0.07) continue;
        bool apart = true;
        for (const Point3f& q : pts) apart = apart && (q.cast<double>() - p).norm() >= 0.01;
        if (apart) pts.push_back(p.cast<float>());
    }
    return pts;
}

// Copies placed exactly (rotated about z and moved); features at every copy's centre (its frame
// = the copy's pose), at three of its points (same frame orientation: exact correspondences
// between copies), and one on each stray point.
Scene make_scene() {
    Scene s;
    std::mt19937 rng(7);
    std::vector<PointCloud> shapes;
    for (int k = 0; k < kShapes; ++k) shapes.push_back(random_shape(rng));
    PointCloud pts;
    std::vector<std::pair<Eigen::Isometry3d, int>> copies;
    for (int c = 0; c < kShapes * kCopies; ++c) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = Eigen::AngleAxisd(0.37 * c, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        T.translation() = Eigen::Vector3d(0.35 * (c % 9), 0.35 * (c / 9), 0.5);
        for (const Point3f& p : shapes[static_cast<std::size_t>(c % kShapes)])
            pts.push_back((T * p.cast<double>()).cast<float>());
        copies.emplace_back(T, c % kShapes);
    }
    for (int k = 0; k < kStrays; ++k)
        pts.push_back(Eigen::Vector3f(4.0F + 0.5F * static_cast<float>(k), -1.0F, 0.3F));
    const double alpha = 2.0 * std::atan(0.005);  // σ = 5 mm at 1 m
    s.data.scans.push_back(
        test::make_scan(std::move(pts), Eigen::Vector3d(1.5, 0.7, 2.0), alpha, "shapes"));
    const DataCloud cloud(s.data);
    for (const auto& [T, shape] : copies) {
        s.features.push_back(test::make_feature(cloud, T, kDelta, 8));
        for (int i : {5, 40, 77}) {
            Eigen::Isometry3d at = T;
            at.translation() =
                T *
                shapes[static_cast<std::size_t>(shape)][static_cast<std::size_t>(i)].cast<double>();
            s.features.push_back(test::make_feature(cloud, at, kDelta, 8));
        }
    }
    for (int k = 0; k < kStrays; ++k) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = Eigen::Vector3d(4.0 + 0.5 * k, -1.0, 0.3);
        s.stray_features.push_back(static_cast<std::uint32_t>(s.features.size()));
        s.features.push_back(test::make_feature(cloud, T, kDelta, 8));
    }
    return s;
}

LearnerSettings bytes_settings() {
    LearnerSettings s;
    s.delta_m = kDelta;
    s.likelihood.criterion = Criterion::kBytes;
    s.likelihood.window_sigmas = 1.0;
    s.likelihood.bits_per_word_point = 16.0;
    s.likelihood.bits_per_instance = 40.0;
    s.likelihood.bits_per_point = 3.0;
    return s;
}

TEST(ByteCriterion, PicksWholeShapeWordsAndNeverAOnePointWord) {
    const Scene s = make_scene();
    AlphabetLearner learner(s.data, s.features, bytes_settings());
    const double empty_bits = learner.current().bic;
    EXPECT_DOUBLE_EQ(empty_bits, 3.0 * static_cast<double>(s.data.total_points()));

    // A one-point word (a stray point's) never pays: its criterion is not below the current one.
    for (std::uint32_t f : s.stray_features)
        EXPECT_GE(learner.evaluate(std::vector<std::uint32_t>{f}).front().bic, empty_bits) << f;

    // Every feature a candidate in every round: the greedy choice is the best word there is.
    std::vector<std::uint32_t> all(s.features.size());
    std::iota(all.begin(), all.end(), 0U);
    std::vector<std::uint32_t> sequence;
    for (int round = 0; round < 4; ++round) sequence.insert(sequence.end(), all.begin(), all.end());
    LearningConfig config;
    config.candidates_per_round = all.size();
    config.max_candidates = sequence.size();
    learn_alphabet(learner, sequence, config);

    const Alphabet& a = learner.alphabet();
    ASSERT_EQ(a.words.size(), static_cast<std::size_t>(kShapes)) << "one word per shape";
    // Whole shapes: every word holds all points of a shape.
    for (const Word& w : a.words)
        EXPECT_EQ(w.points.size(), static_cast<std::size_t>(kShapePoints));
    for (std::uint32_t f : learner.accepted_features())
        EXPECT_EQ(std::count(s.stray_features.begin(), s.stray_features.end(), f), 0);
    // The shape points are explained (all but a handful of the 4,500), the strays coded directly.
    const BicTerms t = learner.current();
    EXPECT_GE(t.covered + 5, s.data.total_points() - kStrays);
    EXPECT_LE(t.covered, s.data.total_points() - kStrays);
    EXPECT_LT(t.bic, 0.6 * empty_bits);

    // The reduction by bytes keeps about one instance per copy.
    ReductionConfig rc;
    const ReductionReport report = reduce_instances(learner, rc);
    EXPECT_LE(report.bic_after, report.bic_before);
    EXPECT_EQ(report.instances_after, static_cast<std::size_t>(kShapes * kCopies));
    EXPECT_EQ(report.covered_after, report.covered_before);
}

// The bits of a candidate, incrementally and from scratch, agree; so does the state after
// accepting (the bytes criterion's instance filter is part of both paths).
TEST(ByteCriterion, IncrementalBitsEqualFullRecomputation) {
    const Scene s = make_scene();
    AlphabetLearner learner(s.data, s.features, bytes_settings());
    std::mt19937 rng(4);
    for (int step = 0; step < 6; ++step) {
        const auto f = static_cast<std::uint32_t>(rng() % s.features.size());
        const BicTerms inc = learner.evaluate(std::vector<std::uint32_t>{f}).front();
        const BicTerms full = learner.evaluate_from_scratch(f);
        EXPECT_EQ(inc.instances, full.instances) << f;
        EXPECT_EQ(inc.covered, full.covered) << f;
        EXPECT_DOUBLE_EQ(inc.bic, full.bic) << f;
        if (inc.bic < learner.current().bic) {
            const BicTerms after = learner.accept(f);
            const BicTerms rebuilt = learner.full_recompute();
            EXPECT_EQ(after.instances, rebuilt.instances);
            EXPECT_EQ(after.covered, rebuilt.covered);
            EXPECT_DOUBLE_EQ(after.bic, rebuilt.bic);
        }
    }
}

}  // namespace
}  // namespace recur3d
