// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/descriptor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace recur3d {
namespace {

/// A feature of point 0 of `scan` with every other point as candidate neighbour.
Feature feature_of(const Scan& scan, double delta, const DescriptorConfig& cfg = {}) {
    const KdTree tree(scan.points);
    const auto hits =
        tree.radius_search(scan.points[0], static_cast<float>(cfg.patch_radius_factor * delta));
    return compute_feature(scan, 0, hits, delta, cfg);
}

/// Points of z = slope·x on a 4 mm grid within 0.15 m of (cx, cy), the first at the centre.
Scan tilted_plane(double slope, double cx, double cy, double noise, unsigned seed) {
    Scan s;
    s.T_world_sensor = Eigen::Translation3d(cx, cy - 1.0, 1.5) * Eigen::Isometry3d::Identity();
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, noise);
    s.points.emplace_back(static_cast<float>(cx), static_cast<float>(cy),
                          static_cast<float>(slope * cx));
    for (double x = -0.15; x <= 0.15; x += 0.004)
        for (double y = -0.15; y <= 0.15; y += 0.004) {
            if (std::abs(x) < 1e-9 && std::abs(y) < 1e-9) continue;
            const double px = cx + x, py = cy + y;
            s.points.emplace_back(static_cast<float>(px), static_cast<float>(py),
                                  static_cast<float>(slope * px + (noise > 0 ? n(rng) : 0.0)));
        }
    return s;
}

TEST(Descriptor, PlaneNormalFrameAndFlatPatch) {
    const Scan s = tilted_plane(0.5, 1.0, 2.0, 0.0, 1);
    const Feature f = feature_of(s, 0.1);
    const Eigen::Vector3d expected =
        Eigen::Vector3d(-0.5, 0.0, 1.0).normalized();  // toward sensor (above)
    const Eigen::Matrix3d R = f.T_world_feature.linear();
    EXPECT_EQ(f.normal_source, NormalSource::kPcaHalfDelta);
    EXPECT_NEAR((R.col(2) - expected).norm(), 0.0, 1e-5);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
    // Upright: y is world up projected onto the plane.
    const Eigen::Vector3d up(0, 0, 1);
    const Eigen::Vector3d y = (up - up.dot(expected) * expected).normalized();
    EXPECT_NEAR((R.col(1) - y).norm(), 0.0, 1e-5);
    for (float v : f.descriptor) EXPECT_NEAR(v, 0.0F, 1e-4F);
}

TEST(Descriptor, HandWorkedHeightPatch) {
    // Identity frame at the origin, δ = 0.1, P = 10: cells are 2 cm wide, from −0.1 to 0.1.
    PointCloud pts = {
        {0.0F, 0.0F, 0.0F}, {0.05F, 0.05F, 0.03F}, {0.055F, 0.052F, 0.01F}, {-0.09F, -0.09F, 0.5F}};
    std::vector<Neighbor> hits;
    for (std::uint32_t i = 0; i < pts.size(); ++i) hits.push_back({i, pts[i].squaredNorm()});
    DescriptorConfig cfg;
    cfg.fill_passes = 0;
    const auto h = height_patch(pts, Eigen::Isometry3d::Identity(), hits, 0.1, cfg);
    ASSERT_EQ(h.size(), 100u);
    EXPECT_FLOAT_EQ(h[7 * 10 + 7], 0.3F);  // largest of 0.03 and 0.01, divided by δ
    EXPECT_FLOAT_EQ(h[5 * 10 + 5], 0.0F);  // the feature point itself
    EXPECT_FLOAT_EQ(h[0], 1.0F);           // 0.5 m clamped to δ
    int empty = 0;
    for (float v : h) empty += v == -1.0F;
    EXPECT_EQ(empty, 97);
    // One fill pass: the 8 neighbours of a lone filled cell take its value.
    cfg.fill_passes = 1;
    const auto g = height_patch(pts, Eigen::Isometry3d::Identity(), hits, 0.1, cfg);
    EXPECT_FLOAT_EQ(g[8 * 10 + 8], 0.3F);
    EXPECT_FLOAT_EQ(g[6 * 10 + 6], 0.15F);  // between (5,5) = 0 and (7,7) = 0.3
    EXPECT_FLOAT_EQ(g[3 * 10 + 3], -1.0F);  // nothing near
}

TEST(Descriptor, NormalFallbackChain) {
    Scan s;
    s.T_world_sensor = Eigen::Translation3d(0, -2, 0) * Eigen::Isometry3d::Identity();
    // A line along x within δ/2 only: collinear at δ/2 and at δ → view direction.
    for (int i = 0; i < 9; ++i) s.points.emplace_back(0.01F * static_cast<float>(i), 0.0F, 0.0F);
    Feature f = feature_of(s, 0.1);
    EXPECT_EQ(f.normal_source, NormalSource::kViewDirection);
    EXPECT_NEAR((f.T_world_feature.linear().col(2) - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-9);
    // A second line 7 cm away (beyond δ/2, within δ) makes the δ rung work: plane y = 0.
    for (int i = 0; i < 5; ++i) s.points.emplace_back(0.01F * static_cast<float>(i), 0.0F, 0.07F);
    f = feature_of(s, 0.1);
    EXPECT_EQ(f.normal_source, NormalSource::kPcaDelta);
    EXPECT_NEAR(std::abs(f.T_world_feature.linear()(1, 2)), 1.0, 1e-6);
    EXPECT_LT(f.T_world_feature.linear()(1, 2), 0.0);  // toward the sensor at y = −2
}

TEST(Descriptor, VerticalNormalFramesAreFiniteAndTurnWithThePatch) {
    // An asymmetric floor patch: a strip along x, denser at +x, seen from above.
    auto patch = [](double yaw) {
        Scan s;
        s.T_world_sensor = Eigen::Translation3d(0, 0, 1.5) * Eigen::Isometry3d::Identity();
        const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
        s.points.emplace_back(0.0F, 0.0F, 0.0F);
        for (double x = -0.09; x <= 0.09; x += 0.005)
            for (double y = -0.02; y <= 0.02; y += 0.005) {
                const int copies = x > 0.04 ? 2 : 1;
                for (int c = 0; c < copies; ++c) {
                    const Eigen::Vector2d q = R * Eigen::Vector2d(x + 0.001 * c, y);
                    s.points.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                          0.0F);
                }
            }
        return s;
    };
    DescriptorConfig cfg;
    const Feature a = feature_of(patch(0.0), 0.1, cfg);
    const Feature b = feature_of(patch(1.1), 0.1, cfg);
    for (const Feature* f : {&a, &b}) {
        ASSERT_TRUE(f->T_world_feature.matrix().allFinite());
        const Eigen::Matrix3d R = f->T_world_feature.linear();
        EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
        EXPECT_NEAR(R(2, 2), 1.0, 1e-9);
    }
    // "dominant": y along the strip toward its denser end, so it turns with the patch.
    EXPECT_NEAR((a.T_world_feature.linear().col(1) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-3);
    const Eigen::Vector3d turned(std::cos(1.1), std::sin(1.1), 0.0);
    EXPECT_NEAR((b.T_world_feature.linear().col(1) - turned).norm(), 0.0, 1e-3);
    EXPECT_LT(descriptor_distance(a.descriptor, b.descriptor), 1e-3F);
    // "world_x": x is world x whatever the patch.
    cfg.frame_fallback = FrameFallback::kWorldX;
    const Feature c = feature_of(patch(1.1), 0.1, cfg);
    EXPECT_NEAR((c.T_world_feature.linear().col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-9);
}

TEST(Descriptor, PlanesMatchEachOtherFarBetterThanCorners) {
    // Planes of different tilt, place and noise (2 mm) against a convex 90° edge and a box corner.
    std::vector<std::vector<float>> planes;
    for (int k = 0; k < 6; ++k)
        planes.push_back(
            feature_of(tilted_plane(0.3 * k - 0.6, 0.5 * k, -0.3 * k, 0.002, 10u + k), 0.1)
                .descriptor);
    auto edge_scan = [](bool corner) {
        Scan s;
        s.T_world_sensor = Eigen::Translation3d(1.0, -1.0, 1.0) * Eigen::Isometry3d::Identity();
        s.points.emplace_back(0.0F, 0.0F, 0.0F);
        for (double a = 0.004; a <= 0.15; a += 0.004)
            for (double b = -0.15; b <= 0.15; b += 0.004) {
                if (!corner || b >= 0.0)
                    s.points.emplace_back(static_cast<float>(-a), static_cast<float>(b),
                                          0.0F);  // top
                if (!corner || b >= 0.0)
                    s.points.emplace_back(0.0F, static_cast<float>(b),
                                          static_cast<float>(-a));  // side face
                if (corner && b <= 0.0)
                    s.points.emplace_back(static_cast<float>(-a), 0.0F,
                                          static_cast<float>(b));  // front
            }
        return s;
    };
    const std::vector<float> edge = feature_of(edge_scan(false), 0.1).descriptor;
    const std::vector<float> corner = feature_of(edge_scan(true), 0.1).descriptor;
    float plane_max = 0.0F, edge_min = 1e9F, corner_min = 1e9F;
    for (std::size_t i = 0; i < planes.size(); ++i) {
        for (std::size_t j = i + 1; j < planes.size(); ++j)
            plane_max = std::max(plane_max, descriptor_distance(planes[i], planes[j]));
        edge_min = std::min(edge_min, descriptor_distance(edge, planes[i]));
        corner_min = std::min(corner_min, descriptor_distance(corner, planes[i]));
    }
    std::printf("plane-plane max %.3f, edge-plane min %.3f, corner-plane min %.3f\n", plane_max,
                edge_min, corner_min);
    // Stated margins: planes within 0.5 of each other; edges and corners at least 4× farther.
    EXPECT_LT(plane_max, 0.5F);
    EXPECT_GT(edge_min, 4.0F * plane_max);
    EXPECT_GT(corner_min, 4.0F * plane_max);
}

TEST(Descriptor, DistanceIsEuclidean) {
    const std::vector<float> a = {0.0F, 3.0F, 1.0F};
    const std::vector<float> b = {4.0F, 0.0F, 1.0F};
    EXPECT_FLOAT_EQ(descriptor_distance(a, b), 5.0F);
    EXPECT_FLOAT_EQ(descriptor_distance(a, a), 0.0F);
}

}  // namespace
}  // namespace recur3d
