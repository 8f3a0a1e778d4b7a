// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

// Synthetic scenes and features for the learning-stage tests: planes, boxes and repeated
// objects at known poses, with features whose frames are exact (or PCA-estimated on a cover)
// and a simple upright height-patch descriptor. Header-only, test code only.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "stages/data_cloud.hpp"
#include "stages/knn.hpp"
#include "stages/types.hpp"

namespace recur3d::test {

/// Grid points on the rectangle [0, sx] × [0, sy] of the x-y plane of T, spacing h.
inline PointCloud grid_patch(const Eigen::Isometry3d& T, double sx, double sy, double h) {
    PointCloud out;
    const int nx = static_cast<int>(std::floor(sx / h + 1e-9)) + 1;
    const int ny = static_cast<int>(std::floor(sy / h + 1e-9)) + 1;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            out.push_back((T * Eigen::Vector3d(i * h, j * h, 0.0)).cast<float>());
    return out;
}

/// Five faces (no bottom) of an axis-aligned box [0, size] placed by T, spacing h.
inline PointCloud box_surface(const Eigen::Isometry3d& T, const Eigen::Vector3d& size, double h) {
    PointCloud out;
    const auto add = [&](const Eigen::Isometry3d& face, double a, double b) {
        for (const auto& p : grid_patch(T * face, a, b, h)) out.push_back(p);
    };
    Eigen::Isometry3d top = Eigen::Isometry3d::Identity();
    top.translation() = Eigen::Vector3d(0, 0, size.z());
    add(top, size.x(), size.y());
    Eigen::Isometry3d front = Eigen::Isometry3d::Identity();  // y = 0 face, spans x and z
    front.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    add(front, size.x(), size.z() - h * 0.5);
    Eigen::Isometry3d back = front;
    back.translation() = Eigen::Vector3d(0, size.y(), 0);
    add(back, size.x(), size.z() - h * 0.5);
    Eigen::Isometry3d left = Eigen::Isometry3d::Identity();  // x = 0 face, spans y and z
    left.linear() = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    add(left, size.z() - h * 0.5, size.y());
    Eigen::Isometry3d right = left;
    right.translation() = Eigen::Vector3d(size.x(), 0, 0);
    add(right, size.z() - h * 0.5, size.y());
    return out;
}

/// A scan from points with its sensor at `origin` and square angular resolution alpha.
inline Scan make_scan(PointCloud points,
                      const Eigen::Vector3d& origin,
                      double alpha_rad,
                      std::string name = "synthetic") {
    Scan s;
    s.name = std::move(name);
    s.points = std::move(points);
    s.T_world_sensor.translation() = origin;
    s.alpha_h_rad = alpha_rad;
    s.alpha_v_rad = alpha_rad;
    s.raw_points = s.points.size();
    return s;
}

/// Adds Gaussian noise of std dev sd (metres) to every point (fixed seed).
inline void add_noise(PointCloud& pts, double sd, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, sd);
    for (auto& p : pts) p += Eigen::Vector3d(n(rng), n(rng), n(rng)).cast<float>();
}

/// Upright frame at p with z = normal: y = world up projected (world x when nearly vertical).
inline Eigen::Isometry3d upright_frame(const Eigen::Vector3d& p, const Eigen::Vector3d& normal) {
    const Eigen::Vector3d z = normal.normalized();
    Eigen::Vector3d y = Eigen::Vector3d::UnitZ() - z * z.z();
    if (y.norm() < 0.17) {  // within ~10° of vertical: y from world x
        const Eigen::Vector3d x0 = Eigen::Vector3d::UnitX() - z * z.x();
        y = z.cross(x0.normalized());
    }
    y.normalize();
    const Eigen::Vector3d x = y.cross(z);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = x;
    T.linear().col(1) = y;
    T.linear().col(2) = z;
    T.translation() = p;
    return T;
}

/// P×P height patch over [−δ, δ]² of T's x-y plane from the cloud's points within δ: the
/// largest height per cell divided by δ, clamped to [−1, 1]; empty cells −1.
inline std::vector<float> height_patch(const DataCloud& cloud,
                                       const Eigen::Isometry3d& T,
                                       double delta,
                                       int P) {
    std::vector<float> d(static_cast<std::size_t>(P * P), -1.0F);
    std::vector<bool> filled(d.size(), false);
    const Eigen::Isometry3d inv = T.inverse();
    for (const Neighbor& n :
         cloud.tree().radius_search(T.translation().cast<float>(), static_cast<float>(delta))) {
        const Eigen::Vector3d q = inv * cloud.points()[n.index].cast<double>();
        const int cx = std::clamp(static_cast<int>((q.x() + delta) / (2 * delta) * P), 0, P - 1);
        const int cy = std::clamp(static_cast<int>((q.y() + delta) / (2 * delta) * P), 0, P - 1);
        const auto c = static_cast<std::size_t>(cy * P + cx);
        const float h = static_cast<float>(std::clamp(q.z() / delta, -1.0, 1.0));
        if (!filled[c] || h > d[c]) d[c] = h;
        filled[c] = true;
    }
    return d;
}

/// A feature with frame T, descriptor from the cloud.
inline Feature make_feature(const DataCloud& cloud,
                            const Eigen::Isometry3d& T,
                            double delta,
                            int P,
                            std::uint32_t scan = 0) {
    Feature f;
    f.T_world_feature = T;
    f.descriptor = height_patch(cloud, T, delta, P);
    f.scan = scan;
    f.support = static_cast<std::uint32_t>(
        cloud.tree().radius_count(T.translation().cast<float>(), static_cast<float>(delta)));
    return f;
}

/// Greedy cover: every data point within `spacing` of a feature point (index order), normal
/// by PCA of the points within δ/2 oriented toward the point's sensor, upright frame.
inline std::vector<Feature> cover_features(const Dataset& data,
                                           double spacing,
                                           double delta,
                                           int P) {
    const DataCloud cloud(data);
    std::vector<bool> covered(cloud.size(), false);
    std::vector<Feature> out;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (covered[i]) continue;
        const Point3f& p = cloud.points()[i];
        for (const Neighbor& n : cloud.tree().radius_search(p, static_cast<float>(spacing)))
            covered[n.index] = true;
        const auto nb = cloud.tree().radius_search(p, static_cast<float>(delta / 2));
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const Neighbor& n : nb) mean += cloud.points()[n.index].cast<double>();
        mean /= static_cast<double>(nb.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const Neighbor& n : nb) {
            const Eigen::Vector3d d = cloud.points()[n.index].cast<double>() - mean;
            cov += d * d.transpose();
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
        Eigen::Vector3d normal = es.eigenvectors().col(0);
        const std::uint32_t scan = cloud.scan_of(i);
        const Eigen::Vector3d origin = sensor_origin(data.scans[scan]);
        if (normal.dot(origin - p.cast<double>()) < 0) normal = -normal;
        Feature f = make_feature(cloud, upright_frame(p.cast<double>(), normal), delta, P, scan);
        f.point_index = static_cast<std::uint32_t>(i - cloud.scan_begin(scan));
        out.push_back(std::move(f));
    }
    return out;
}

/// A room corner: floor and two walls, spacing h, one scan from `origin`.
inline Dataset planes_scene(double h = 0.02,
                            double size = 1.2,
                            Eigen::Vector3d origin = Eigen::Vector3d(0.6, 0.6, 0.8)) {
    PointCloud pts = grid_patch(Eigen::Isometry3d::Identity(), size, size, h);
    Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
    wall.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    wall.translation() = Eigen::Vector3d(0, size, 0);
    for (const auto& p : grid_patch(wall, size, 0.8, h)) pts.push_back(p);
    Dataset d;
    d.name = "planes";
    const double alpha = 2.0 * std::atan(0.5 * h / 1.0);  // σ ≈ h/2 at 1 m
    d.scans.push_back(make_scan(std::move(pts), origin, alpha, "planes"));
    return d;
}

/// planes_scene plus two boxes on the floor: planes, edges and corners for the learning tests.
inline Dataset mixed_scene(double h = 0.02) {
    Dataset d = planes_scene(h);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.2, 0.3, 0.0);
    for (const auto& p : box_surface(T, Eigen::Vector3d(0.3, 0.2, 0.25), h))
        d.scans[0].points.push_back(p);
    T.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.8, 0.4, 0.0);
    for (const auto& p : box_surface(T, Eigen::Vector3d(0.2, 0.2, 0.15), h))
        d.scans[0].points.push_back(p);
    d.name = "mixed";
    return d;
}

/// Copies of one small box (0.12 × 0.08 × 0.10 m) on a floor, each rotated about z; the poses
/// of the copies go to *poses. Box points are sampled in the box frame, so copies are exact.
inline Dataset repeated_objects_scene(int copies,
                                      std::vector<Eigen::Isometry3d>* poses,
                                      double h = 0.01) {
    PointCloud pts;
    const double spacing = 0.45;
    for (int c = 0; c < copies; ++c) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = Eigen::AngleAxisd(0.7 * c, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        T.translation() = Eigen::Vector3d(0.3 + spacing * (c % 4), 0.3 + spacing * (c / 4), 0.0);
        if (poses != nullptr) poses->push_back(T);
        for (const auto& p : box_surface(T, Eigen::Vector3d(0.12, 0.08, 0.10), h)) pts.push_back(p);
    }
    Dataset d;
    d.name = "repeated";
    const double alpha = 2.0 * std::atan(0.5 * h / 1.0);
    d.scans.push_back(make_scan(std::move(pts), Eigen::Vector3d(0.9, -0.5, 1.0), alpha, "objects"));
    return d;
}

/// Features of repeated_objects_scene with exact frames: a cover of copy 0 in its own frame,
/// moved to each copy by its pose (descriptors from the full scene). Features of copy c are
/// [c·K, (c+1)·K) for K = features per copy.
inline std::vector<Feature> repeated_object_features(const Dataset& data,
                                                     const std::vector<Eigen::Isometry3d>& poses,
                                                     double spacing,
                                                     double delta,
                                                     int P,
                                                     double h = 0.01) {
    Dataset one;
    one.scans.push_back(
        make_scan(box_surface(Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.12, 0.08, 0.10), h),
                  Eigen::Vector3d(0.06, 0.04, 0.6), data.scans[0].alpha_h_rad));
    const std::vector<Feature> local = cover_features(one, spacing, delta, P);
    const DataCloud cloud(data);
    std::vector<Feature> out;
    for (const auto& T : poses)
        for (const Feature& f : local)
            out.push_back(make_feature(cloud, T * f.T_world_feature, delta, P));
    return out;
}

}  // namespace recur3d::test
