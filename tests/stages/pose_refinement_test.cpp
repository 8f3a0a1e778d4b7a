// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/pose_refinement.hpp"

#include <gtest/gtest.h>

#include <random>

#include "stages/alphabet_learning.hpp"
#include "stages/likelihood.hpp"
#include "stages/reconstruction.hpp"
#include "stages/word_extraction.hpp"
#include "tests/support/synthetic.hpp"

namespace recur3d {
namespace {

// A box corner seen from above: three planes, so every rotation and translation is observable.
Dataset corner_scene() {
    std::vector<Eigen::Isometry3d> poses;
    Dataset d = test::repeated_objects_scene(1, &poses, 0.005);
    return d;
}

Eigen::Isometry3d small_motion(double angle,
                               const Eigen::Vector3d& axis,
                               const Eigen::Vector3d& t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    T.translation() = t;
    return T;
}

// The word of the box's top corner, in the frame of a feature at that corner.
struct Fixture {
    Dataset data = corner_scene();
    DataCloud cloud{data};
    std::vector<double> sigmas = compute_sigmas(data, LikelihoodConfig{});
    Eigen::Isometry3d T_true;
    PointCloud word;
    Fixture() {
        const Eigen::Vector3d corner(0.3 + 0.12, 0.3 + 0.08, 0.10);
        T_true = test::upright_frame(corner, Eigen::Vector3d(1, 1, 1));
        std::vector<Feature> f{test::make_feature(cloud, T_true, 0.06, 8)};
        word = extract_word(cloud, f, 0, 0.06).points;
    }
};

TEST(PoseRefinement, RecoversAKnownOffsetOfACorner) {
    const Fixture fx;
    ASSERT_GT(fx.word.size(), 50u);
    // Start 8 mm and 3° (about the corner) away from the pose the word was taken at.
    const Eigen::Isometry3d start = fx.T_true * small_motion(0.05, Eigen::Vector3d(1, -2, 0.5),
                                                             Eigen::Vector3d(0.006, -0.004, 0.003));
    RefinementConfig config;
    config.iterations = 30;
    config.max_distance_sigmas = 10.0;
    const Eigen::Isometry3d refined = refine_pose(fx.cloud, fx.sigmas, fx.word, start, config);
    const double cost_start = placement_cost(fx.cloud, fx.sigmas, fx.word, start, 10.0);
    const double cost_refined = placement_cost(fx.cloud, fx.sigmas, fx.word, refined, 10.0);
    const double cost_true = placement_cost(fx.cloud, fx.sigmas, fx.word, fx.T_true, 10.0);
    EXPECT_LT(cost_refined, 0.1 * cost_start);
    EXPECT_LE(cost_true, 1e-9);  // the word is the data there
    const Eigen::Isometry3d err = fx.T_true.inverse() * refined;
    EXPECT_LT(err.translation().norm(), 0.002);
    EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 0.01);
}

TEST(PoseRefinement, NeverWorsensTheFitAndZeroIterationsKeepsThePose) {
    const Fixture fx;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    RefinementConfig config;
    config.iterations = 5;
    for (int trial = 0; trial < 20; ++trial) {
        const Eigen::Isometry3d start =
            small_motion(0.3 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng) + 2.0),
                         0.03 * Eigen::Vector3d(u(rng), u(rng), u(rng))) *
            fx.T_true;
        const Eigen::Isometry3d refined = refine_pose(fx.cloud, fx.sigmas, fx.word, start, config);
        EXPECT_LE(placement_cost(fx.cloud, fx.sigmas, fx.word, refined, 4.0),
                  placement_cost(fx.cloud, fx.sigmas, fx.word, start, 4.0))
            << "trial " << trial;
        // Only iterates are returned: a rotation matrix, up to rounding.
        EXPECT_NEAR(refined.linear().determinant(), 1.0, 1e-9);
    }
    config.iterations = 0;
    const Eigen::Isometry3d start =
        small_motion(0.1, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0.01, 0, 0)) * fx.T_true;
    EXPECT_TRUE(refine_pose(fx.cloud, fx.sigmas, fx.word, start, config).isApprox(start, 0.0));
}

TEST(PoseRefinement, MovesWithTheSceneUnderARigidMotion) {
    const Fixture fx;
    const Eigen::Isometry3d G =
        small_motion(1.1, Eigen::Vector3d(0.3, 0.2, 1.0), Eigen::Vector3d(2.0, -1.0, 0.5));
    Dataset moved = fx.data;
    for (Scan& s : moved.scans) {
        for (Point3f& p : s.points) p = (G * p.cast<double>()).cast<float>();
        s.T_world_sensor = G * s.T_world_sensor;
    }
    const DataCloud cloud2(moved);
    const std::vector<double> sigmas2 = compute_sigmas(moved, LikelihoodConfig{});
    const Eigen::Isometry3d start =
        small_motion(0.04, Eigen::Vector3d(1, 0, 1), Eigen::Vector3d(0.004, 0.002, -0.003)) *
        fx.T_true;
    RefinementConfig config;
    config.iterations = 10;
    const Eigen::Isometry3d a = refine_pose(fx.cloud, fx.sigmas, fx.word, start, config);
    const Eigen::Isometry3d b = refine_pose(cloud2, sigmas2, fx.word, G * start, config);
    const Eigen::Isometry3d diff = (G * a).inverse() * b;  // float points: not bit-identical
    EXPECT_LT(diff.translation().norm(), 1e-4);
    EXPECT_LT(Eigen::AngleAxisd(diff.linear()).angle(), 1e-3);
}

// After set_instance_poses the incremental removals (instance reduction) agree with a full
// recomputation of the refined state, and refined poses do not lower ln L on a scene whose
// features sit on noisy data.
TEST(PoseRefinement, LearnerStateWithRefinedPosesMatchesFullRecompute) {
    Dataset d = test::mixed_scene(0.02);
    test::add_noise(d.scans[0].points, 0.004, 3);
    const auto features = test::cover_features(d, 0.06, 0.1, 8);
    LearnerSettings s;
    s.delta_m = 0.1;
    AlphabetLearner learner(d, features, s);
    for (std::uint32_t c : {0u, 5u, 11u, 17u}) learner.accept(c);
    std::vector<std::uint32_t> words(features.size());
    for (std::size_t f = 0; f < words.size(); ++f)
        words[f] = learner.instance_word(static_cast<std::uint32_t>(f));
    RefinementConfig config;
    config.iterations = 5;
    const auto poses = refine_instance_poses(learner.cloud(), learner.sigmas(), learner.alphabet(),
                                             features, words, config);
    const BicTerms before = learner.current();
    const BicTerms after = learner.set_instance_poses(poses);
    EXPECT_GE(after.log_likelihood, before.log_likelihood - 1e-6 * std::abs(before.log_likelihood));
    EXPECT_EQ(after.instances, before.instances);
    // The model carries the refined poses.
    const Model m = learner.model();
    for (const Instance& inst : m.instances)
        EXPECT_TRUE(inst.T_world_word.isApprox(poses[inst.feature], 0.0));
    // Incremental removal == full recomputation, with the refined poses.
    const std::uint32_t f = m.instances[m.instances.size() / 2].feature;
    const auto effect = learner.evaluate_removal(f);
    learner.remove_instance(f);
    const BicTerms incremental = learner.current();
    const BicTerms full = learner.full_recompute();
    EXPECT_EQ(incremental.reconstruction_size, full.reconstruction_size);
    EXPECT_NEAR(incremental.log_likelihood, full.log_likelihood,
                1e-9 * std::abs(full.log_likelihood));
    EXPECT_NEAR(effect.log_likelihood, full.log_likelihood, 1e-9 * std::abs(full.log_likelihood));
    // No more candidates once poses are fitted to the current words.
    const std::vector<std::uint32_t> c{1};
    EXPECT_THROW(learner.evaluate(c), std::logic_error);
}

}  // namespace
}  // namespace recur3d
