// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/word_extraction.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "stages/reconstruction.hpp"

namespace recur3d {
namespace {

// d moved onto the least-squares plane of the data points within radius of it (centroid and
// smallest-eigenvalue direction of their scatter, in double, in the tree's sorted order).
Point3f project_to_local_plane(const DataCloud& cloud,
                               const Point3f& d,
                               double radius_m,
                               std::vector<Neighbor>& near) {
    cloud.tree().radius_search(d, static_cast<float>(radius_m), near);
    if (near.size() < 5) return d;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Neighbor& h : near) c += cloud.points()[h.index].cast<double>();
    c /= static_cast<double>(near.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Neighbor& h : near) {
        const Eigen::Vector3d e = cloud.points()[h.index].cast<double>() - c;
        scatter += e * e.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    const Eigen::Vector3d p = d.cast<double>();
    return (p - n * n.dot(p - c)).cast<float>();
}

// The lowest-index point of every voxel of the given edge, in index order.
PointCloud thinned(const PointCloud& points, double edge_m) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        keys[i] = {voxel_key(points[i], edge_m), static_cast<std::uint32_t>(i)};
    std::sort(keys.begin(), keys.end());
    std::vector<std::uint32_t> keep;
    for (std::size_t e = 0; e < keys.size(); ++e)
        if (e == 0 || keys[e].first != keys[e - 1].first) keep.push_back(keys[e].second);
    std::sort(keep.begin(), keep.end());  // back to index order
    PointCloud out;
    out.reserve(keep.size());
    for (std::uint32_t i : keep) out.push_back(points[i]);
    return out;
}

}  // namespace

Word extract_word(const DataCloud& cloud,
                  const std::vector<Feature>& features,
                  std::uint32_t feature,
                  double delta_m,
                  double thin_epsilon_m,
                  double smooth_radius_m,
                  std::size_t max_points) {
    const Feature& f = features.at(feature);
    Word w;
    w.descriptor = f.descriptor;
    w.source_scan = f.scan;
    w.source_feature = feature;
    const Eigen::Vector3d p = f.T_world_feature.translation();
    const Point3f pf = p.cast<float>();
    // The tree's float radius test is only a prefilter; the exact test is done in double.
    auto hits = cloud.tree().radius_search(pf, static_cast<float>(delta_m * (1.0 + 1e-5) + 1e-6));
    std::vector<std::uint32_t> inside;
    inside.reserve(hits.size());
    for (const Neighbor& h : hits)
        if ((cloud.points()[h.index].cast<double>() - p).squaredNorm() < delta_m * delta_m)
            inside.push_back(h.index);
    std::sort(inside.begin(), inside.end());
    const Eigen::Isometry3d T_feature_world = f.T_world_feature.inverse();
    w.points.reserve(inside.size());
    std::vector<Neighbor> near;
    for (std::uint32_t i : inside) {
        const Point3f& d = cloud.points()[i];
        if (smooth_radius_m > 0.0) {
            w.points.push_back(
                place(T_feature_world, project_to_local_plane(cloud, d, smooth_radius_m, near)));
        } else {
            w.points.push_back(place(T_feature_world, d));
        }
    }
    if (thin_epsilon_m > 0.0) w.points = thinned(w.points, thin_epsilon_m);
    if (max_points > 0 && w.points.size() > max_points) {
        // The smallest edge of the sequence e0·√2^k whose voxels keep at most max_points.
        double edge = thin_epsilon_m > 0.0 ? thin_epsilon_m : delta_m / 64.0;
        PointCloud kept;
        do {
            edge *= std::sqrt(2.0);
            kept = thinned(w.points, edge);
        } while (kept.size() > max_points);
        w.points = std::move(kept);
    }
    return w;
}

}  // namespace recur3d
