// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/feature_extraction.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "io/dataset_reader.hpp"
#include "tests/stages/feature_scenes.hpp"

namespace recur3d {
namespace {

/// The room with one object in front of a sensor at 1.2 m, a 115° × 75° field of view.
Scan room_scan(const Eigen::Isometry3d& motion = Eigen::Isometry3d::Identity()) {
    std::vector<test::Box> boxes = test::room();
    const auto obj =
        test::place(test::object_parts(), Eigen::Isometry3d(Eigen::Translation3d(2.0, 0.3, 0.0)));
    boxes.insert(boxes.end(), obj.begin(), obj.end());
    test::ScanSpec spec;
    spec.T_world_sensor = Eigen::Translation3d(0, 0, 1.2) * Eigen::Isometry3d::Identity();
    spec.az_min = -1.0;
    spec.az_max = 1.0;
    spec.el_min = -0.8;
    spec.el_max = 0.5;
    spec.noise_m = 0.003;
    Scan scan = test::cast_scan(boxes, spec);
    // Move points and sensor together (the invariance test); identity leaves them as cast.
    for (auto& p : scan.points) p = (motion * p.cast<double>()).cast<float>();
    scan.T_world_sensor = motion * scan.T_world_sensor;
    return scan;
}

bool all_finite(const Feature& f) {
    if (!f.T_world_feature.matrix().allFinite()) return false;
    return std::all_of(f.descriptor.begin(), f.descriptor.end(),
                       [](float v) { return std::isfinite(v) && v >= -1.0F && v <= 1.0F; });
}

/// Every sampled point lies within ρ of a feature point (brute force over all features).
void expect_covered(const Scan& scan,
                    const std::vector<Feature>& features,
                    double rho,
                    std::size_t stride) {
    std::size_t checked = 0, uncovered = 0;
    for (std::size_t i = 0; i < scan.points.size(); i += stride) {
        const Eigen::Vector3d q = scan.points[i].cast<double>();
        double best = std::numeric_limits<double>::infinity();
        for (const Feature& f : features)
            best = std::min(best, (f.T_world_feature.translation() - q).squaredNorm());
        ++checked;
        if (std::sqrt(best) > rho + 1e-6) ++uncovered;
    }
    EXPECT_GT(checked, 100u);
    EXPECT_EQ(uncovered, 0u) << "of " << checked << " sampled points";
}

TEST(FeatureExtraction, CoversEveryPointSynthetic) {
    const Scan scan = room_scan();
    const FeatureConfig cfg;
    const ScanFeatures f = extract_scan_features(scan, 3, cfg);
    ASSERT_GT(f.features.size(), 100u);
    EXPECT_EQ(f.counts.points, scan.points.size());
    EXPECT_EQ(f.counts.features(), f.features.size());
    EXPECT_GT(f.counts.interest, 0u);
    for (const Feature& ft : f.features) {
        EXPECT_TRUE(all_finite(ft));
        EXPECT_EQ(ft.scan, 3u);
        EXPECT_EQ(ft.descriptor.size(), 100u);
        EXPECT_GE(ft.support, 1u);
        // The feature sits on its source point and its normal faces the sensor.
        EXPECT_EQ(ft.T_world_feature.translation(), scan.points[ft.point_index].cast<double>());
        const Eigen::Vector3d view = sensor_origin(scan) - ft.T_world_feature.translation();
        EXPECT_GE(ft.T_world_feature.linear().col(2).dot(view), 0.0);
    }
    expect_covered(scan, f.features, cfg.cover.radius_factor * cfg.delta_m, 7);
}

TEST(FeatureExtraction, CoversEveryPointRealRoomScan) {
    const std::string path =
        std::string(RECUR3D_SOURCE_DIR) + "/../shared/data/real/pcl_room_scans/room_scan1.pcd";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found at " << path;
    io::InputConfig input;
    input.min_range_m = 0.5;
    const Dataset data = io::read_dataset(path, input);
    ASSERT_EQ(data.scans.size(), 1u);
    const FeatureConfig cfg;
    const DatasetFeatures f = extract_features(data, cfg);
    ASSERT_GT(f.features.size(), 1000u);
    for (const Feature& ft : f.features) ASSERT_TRUE(all_finite(ft));
    expect_covered(data.scans[0], f.features, cfg.cover.radius_factor * cfg.delta_m, 97);
    const FeatureCounts t = f.total();
    std::printf("room_scan1: %zu points, %zu interest, %zu uniform, normals δ %zu view %zu\n",
                t.points, t.interest, t.uniform, t.normal_delta, t.normal_view);
}

TEST(FeatureExtraction, InvariantToYawAndTranslation) {
    const Eigen::Isometry3d motion =
        Eigen::Translation3d(1.5, -2.0, 0.3) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
    const Scan a = room_scan();
    const Scan b = room_scan(motion);
    const FeatureConfig cfg;
    const ScanFeatures fa = extract_scan_features(a, 0, cfg);
    const ScanFeatures fb = extract_scan_features(b, 0, cfg);
    std::map<std::uint32_t, const Feature*> by_point;
    for (const Feature& f : fb.features) by_point[f.point_index] = &f;
    std::size_t matched = 0, close_descriptor = 0, close_pose = 0;
    for (const Feature& f : fa.features) {
        const auto it = by_point.find(f.point_index);
        if (it == by_point.end()) continue;
        ++matched;
        const Feature& g = *it->second;
        if (descriptor_distance(f.descriptor, g.descriptor) < 0.05F) ++close_descriptor;
        const Eigen::Isometry3d expected = motion * f.T_world_feature;
        const double dt = (expected.translation() - g.T_world_feature.translation()).norm();
        const double dr =
            Eigen::AngleAxisd(expected.linear().transpose() * g.T_world_feature.linear()).angle();
        if (dt < 1e-4 && dr < 1e-2) ++close_pose;
    }
    // Float rounding of the moved points can flip a few greedy choices; nearly all must agree.
    const auto n = static_cast<double>(fa.features.size());
    EXPECT_GE(static_cast<double>(matched), 0.97 * n);
    EXPECT_GE(static_cast<double>(close_descriptor), 0.97 * static_cast<double>(matched));
    EXPECT_GE(static_cast<double>(close_pose), 0.97 * static_cast<double>(matched));
}

TEST(FeatureExtraction, BitIdenticalOneVsFourThreads) {
    Dataset data;
    data.scans.push_back(room_scan());
    data.scans.push_back(
        room_scan(Eigen::Translation3d(0.5, 0.2, 0) * Eigen::Isometry3d::Identity()));
    const FeatureConfig cfg;
    DatasetFeatures one, four;
    tbb::task_arena(1).execute([&] { one = extract_features(data, cfg); });
    tbb::task_arena(4).execute([&] { four = extract_features(data, cfg); });
    ASSERT_EQ(one.features.size(), four.features.size());
    EXPECT_EQ(one.scan_begin, four.scan_begin);
    for (std::size_t k = 0; k < one.features.size(); ++k) {
        const Feature& a = one.features[k];
        const Feature& b = four.features[k];
        ASSERT_EQ(a.point_index, b.point_index) << k;
        ASSERT_EQ(a.scan, b.scan);
        ASSERT_EQ(a.kind, b.kind);
        ASSERT_EQ(a.support, b.support);
        ASSERT_EQ(a.normal_source, b.normal_source);
        ASSERT_TRUE(a.T_world_feature.matrix() == b.T_world_feature.matrix()) << k;
        ASSERT_EQ(a.descriptor, b.descriptor) << k;
    }
}

// A feature below cover.min_support is dropped before its normal, frame and descriptor are
// computed: the features kept are those of extracting everything and dropping afterwards.
TEST(FeatureExtraction, MinSupportDropsTheSameFeaturesAsFilteringAfterwards) {
    const Scan scan = room_scan();
    FeatureConfig all;
    FeatureConfig gated = all;
    gated.cover.min_support = 40;
    const ScanFeatures a = extract_scan_features(scan, 0, all);
    const ScanFeatures b = extract_scan_features(scan, 0, gated);
    std::vector<const Feature*> kept;
    for (const Feature& f : a.features)
        if (f.support >= gated.cover.min_support) kept.push_back(&f);
    ASSERT_GT(kept.size(), 10U);
    ASSERT_LT(kept.size(), a.features.size());  // the gate drops some
    EXPECT_EQ(b.counts.rejected_support, a.features.size() - kept.size());
    ASSERT_EQ(b.features.size(), kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) {
        const Feature& x = *kept[k];
        const Feature& y = b.features[k];
        ASSERT_EQ(x.point_index, y.point_index) << k;
        EXPECT_EQ(x.kind, y.kind);
        EXPECT_EQ(x.support, y.support);
        EXPECT_EQ(x.normal_source, y.normal_source);
        EXPECT_TRUE(x.T_world_feature.matrix() == y.T_world_feature.matrix()) << k;
        EXPECT_EQ(x.descriptor, y.descriptor) << k;
    }
    // The sites do not depend on the support asked for: found without a gate and described
    // with it, the same features (compress --alphabet finds them before it knows the gate).
    const ScanFeatures c = describe_feature_sites(scan, find_feature_sites(scan, all), 0, gated);
    EXPECT_EQ(c.counts.rejected_support, b.counts.rejected_support);
    EXPECT_EQ(c.counts.interest_candidates, b.counts.interest_candidates);
    ASSERT_EQ(c.features.size(), b.features.size());
    for (std::size_t k = 0; k < c.features.size(); ++k) {
        ASSERT_EQ(c.features[k].point_index, b.features[k].point_index) << k;
        EXPECT_TRUE(c.features[k].T_world_feature.matrix() ==
                    b.features[k].T_world_feature.matrix())
            << k;
        EXPECT_EQ(c.features[k].descriptor, b.features[k].descriptor) << k;
    }
}

// Recurrence over interest points: copy 2 is copy 1 turned 1 rad about the sensor, i.e. 114.59
// beams over, so its samples fall 0.59 beam off those of copy 1. The test is stated over
// interest points because the uniform cover cannot promise a copy-2 feature within 3 cm of the
// place corresponding to a copy-1 one (76 % have one); interest points sit on the structure.
// With the defaults 10 of the 24 distinctive copy-1 interest points here match at the right
// place (43 of 116 over five scenes; 24 % of all features), for three reasons, each met by an
// option set below:
// - suppression on the pixel's own response lets the maximum wander along edges with the
//   sampling: copy-1 interest points have a copy-2 one within 1/2/3 cm of the corresponding
//   place for 16/52/75 %; interest.smooth_radius_factor (suppress on the response averaged
//   over δ/4 in 3D) gives 22/64/81 % (over this scene and four other rotations and noise seeds);
// - the PCA normal within δ/2 turns by 16° (median) between corresponding interest points,
//   because at corners and edges a shift changes the ball's balance of faces; PCA over δ
//   (descriptor.normal_radius_factor = 1) with smooth weights (weighted_normals) cuts it to 8.5°;
// - cell-max sampling flips silhouette cells between a height and −1; the interpolated patch
//   over the √2·δ square (patch_sampling, patch_radius_factor) moves them smoothly.
// Together: 13 of 21 here (65 of 108 over the five scenes). These options are what make
// recurrence work; the defaults keep DESIGN.md's reading of the paper.
TEST(FeatureExtraction, RecurrentObjectMatchesAtCorrespondingPlace) {
    // Two copies; copy 2 = copy 1 turned 1 rad about the sensor's vertical axis, so both are
    // seen alike, sampled by a different part of the beam grid.
    const Eigen::Isometry3d T1 =
        Eigen::Translation3d(2.4 * std::cos(-0.5), 2.4 * std::sin(-0.5), 0.0) *
        Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d M(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
    const Eigen::Isometry3d T2 = M * T1;
    std::vector<test::Box> boxes = {test::make_box({0, 0, -0.05}, {8, 8, 0.05})};
    for (const auto& T : {T1, T2}) {
        const auto obj = test::place(test::object_parts(), T);
        boxes.insert(boxes.end(), obj.begin(), obj.end());
    }
    test::ScanSpec spec;
    spec.T_world_sensor = Eigen::Translation3d(0, 0, 1.2) * Eigen::Isometry3d::Identity();
    spec.az_min = -1.3;
    spec.az_max = 1.3;
    spec.el_min = -0.9;
    spec.el_max = 0.0;
    spec.noise_m = 0.002;
    const Scan scan = test::cast_scan(boxes, spec);
    FeatureConfig cfg;
    cfg.interest.smooth_radius_factor = 0.25;
    cfg.descriptor.normal_radius_factor = 1.0;
    cfg.descriptor.weighted_normals = true;
    cfg.descriptor.patch_sampling = PatchSampling::kInterpolated;
    cfg.descriptor.patch_radius_factor = std::sqrt(2.0);
    const ScanFeatures f = extract_scan_features(scan, 0, cfg);

    auto on_copy = [&](const Eigen::Vector3d& p, const Eigen::Isometry3d& T) {
        const Eigen::Vector3d local = T.inverse() * p;
        return std::abs(local.x()) < 0.5 && std::abs(local.y()) < 0.35 && local.z() > 0.02;
    };
    auto position = [](const Feature& ft) -> Eigen::Vector3d {
        return ft.T_world_feature.translation();
    };

    // Repeatability: a copy-1 interest point has a copy-2 one near its corresponding place.
    std::vector<Eigen::Vector3d> ip1, ip2;
    for (const Feature& a : f.features) {
        if (a.kind != FeatureKind::kInterest) continue;
        if (on_copy(position(a), T1)) ip1.push_back(position(a));
        if (on_copy(position(a), T2)) ip2.push_back(position(a));
    }
    std::size_t repeated = 0;
    for (const Eigen::Vector3d& p : ip1) {
        double d = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& q : ip2) d = std::min(d, (q - M * p).norm());
        if (d < 0.03) ++repeated;
    }

    const std::vector<float> flat(100, 0.0F);
    std::size_t tried = 0, right = 0;
    for (const Feature& a : f.features) {
        // Distinctive interest points of copy 1: far from a flat patch.
        if (a.kind != FeatureKind::kInterest || !on_copy(position(a), T1) ||
            descriptor_distance(a.descriptor, flat) < 2.0F)
            continue;
        // Its nearest descriptor among all features (interest or cover) not on copy 1.
        const Feature* best = nullptr;
        float best_d = std::numeric_limits<float>::infinity();
        for (const Feature& b : f.features) {
            if (on_copy(position(b), T1)) continue;
            const float d = descriptor_distance(a.descriptor, b.descriptor);
            if (d < best_d) {
                best_d = d;
                best = &b;
            }
        }
        ++tried;
        if (!best || !on_copy(position(*best), T2)) continue;
        // The match's frames map copy 1 onto copy 2: compare on the points within δ of a.
        const Eigen::Isometry3d estimate = best->T_world_feature * a.T_world_feature.inverse();
        double err = 0.0;
        std::size_t n = 0;
        for (const auto& p : scan.points) {
            const Eigen::Vector3d q = p.cast<double>();
            if ((q - position(a)).norm() >= cfg.delta_m) continue;
            err += (estimate * q - M * q).norm();
            ++n;
        }
        if (n > 0 && err / static_cast<double>(n) < 0.03) ++right;
    }
    std::printf(
        "recurrence: %zu of %zu copy-1 interest points repeated within 3 cm; "
        "%zu of %zu distinctive ones matched at the right place\n",
        repeated, ip1.size(), right, tried);
    ASSERT_GE(ip1.size(), 15u);
    // Measured 17 of 21 (81 %) and 13 of 21 (62 %).
    EXPECT_GE(static_cast<double>(repeated), 0.7 * static_cast<double>(ip1.size()));
    ASSERT_GE(tried, 15u);
    EXPECT_GE(static_cast<double>(right), 0.5 * static_cast<double>(tried));
}

TEST(FeatureExtraction, DegenerateInputsGiveClearCounts) {
    FeatureConfig cfg;
    // Empty scan.
    Scan empty;
    empty.alpha_h_rad = empty.alpha_v_rad = 0.01;
    const ScanFeatures e = extract_scan_features(empty, 0, cfg);
    EXPECT_TRUE(e.features.empty());
    EXPECT_EQ(e.counts.points, 0u);

    // One plane only.
    test::ScanSpec spec;
    spec.T_world_sensor = Eigen::Translation3d(0, 0, 1.0) * Eigen::Isometry3d::Identity();
    spec.el_min = -1.2;
    spec.el_max = -0.4;
    spec.az_min = -0.6;
    spec.az_max = 0.6;
    const Scan plane = test::cast_scan({test::make_box({0, 0, -0.05}, {20, 20, 0.05})}, spec);
    const ScanFeatures pf = extract_scan_features(plane, 0, cfg);
    ASSERT_GT(pf.features.size(), 10u);
    for (const Feature& ft : pf.features) {
        ASSERT_TRUE(all_finite(ft));
        if (ft.normal_source != NormalSource::kViewDirection) {
            EXPECT_GT(ft.T_world_feature.linear()(2, 2), 0.999);
        }
    }

    // Isolated points, 1 m apart: each is its own feature, normal from the view direction.
    Scan sparse;
    sparse.alpha_h_rad = sparse.alpha_v_rad = 0.01;
    for (int i = 0; i < 20; ++i)
        sparse.points.emplace_back(2.0F + static_cast<float>(i), 1.0F, 0.5F);
    const ScanFeatures sf = extract_scan_features(sparse, 0, cfg);
    EXPECT_EQ(sf.features.size(), 20u);
    EXPECT_EQ(sf.counts.normal_view, 20u);
    for (const Feature& ft : sf.features) {
        EXPECT_TRUE(all_finite(ft));
        EXPECT_EQ(ft.support, 1u);
    }
    cfg.cover.min_support = 3;
    const ScanFeatures rejected = extract_scan_features(sparse, 0, cfg);
    EXPECT_TRUE(rejected.features.empty());
    EXPECT_EQ(rejected.counts.rejected_support, 20u);

    // A few points, no α: interest points need the range image; the cover alone works.
    Scan few;
    few.points = {{1, 0, 0}, {1.01F, 0, 0}, {1, 0.01F, 0}};
    EXPECT_THROW(extract_scan_features(few, 0, FeatureConfig{}), std::invalid_argument);
    FeatureConfig no_interest;
    no_interest.interest.enabled = false;
    const ScanFeatures ff = extract_scan_features(few, 0, no_interest);
    EXPECT_EQ(ff.features.size(), 1u);
    for (const Feature& ft : ff.features) EXPECT_TRUE(all_finite(ft));
}

}  // namespace
}  // namespace recur3d
