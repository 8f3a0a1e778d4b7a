// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/descriptor.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace recur3d {
namespace {

/// Smallest-eigenvalue direction of the neighbours closer than squared_radius; false when they
/// are fewer than 3 or (nearly) collinear.
bool pca_normal(const PointCloud& points,
                const Point3f& p,
                std::span<const Neighbor> sorted,
                float squared_radius,
                double collinear_ratio,
                Eigen::Vector3d& normal) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    std::size_t n = 0;
    const Eigen::Vector3d pd = p.cast<double>();
    for (const Neighbor& h : sorted) {
        if (h.squared_dist >= squared_radius) break;  // sorted: the rest are farther
        const Eigen::Vector3d q = points[h.index].cast<double>() - pd;
        sum += q;
        outer += q * q.transpose();
        ++n;
    }
    if (n < 3) return false;
    const double inv = 1.0 / static_cast<double>(n);
    const Eigen::Matrix3d cov = outer * inv - (sum * inv) * (sum * inv).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
    if (!(lambda(2) > 0.0) || lambda(1) < collinear_ratio * lambda(2)) return false;
    normal = eig.eigenvectors().col(0).normalized();
    return normal.allFinite();
}

/// v projected onto the plane ⊥ n, normalised; false if v is (nearly) parallel to n.
bool project_unit(const Eigen::Vector3d& v, const Eigen::Vector3d& n, Eigen::Vector3d& out) {
    out = v - v.dot(n) * n;
    const double len = out.norm();
    if (!(len > 1e-9)) return false;
    out /= len;
    return true;
}

/// A unit vector ⊥ n: world x projected, or world y when n is along x.
Eigen::Vector3d reference_axis(const Eigen::Vector3d& n) {
    Eigen::Vector3d out;
    if (project_unit(Eigen::Vector3d::UnitX(), n, out)) return out;
    project_unit(Eigen::Vector3d::UnitY(), n, out);
    return out;
}

/// DESIGN.md's fallback for near-vertical normals ("dominant"): y along the largest principal
/// axis of the patch projected on the plane. The axis has no sign of its own; take the one that
/// makes the third moment of the points along y positive, else the first moment along x, else
/// the side of n × (world x): the first two turn with the patch; the last only decides for
/// patches symmetric under a half turn.
Eigen::Vector3d dominant_axis(const PointCloud& points,
                              const Point3f& p,
                              std::span<const Neighbor> within_delta,
                              const Eigen::Vector3d& n,
                              double delta_m) {
    const Eigen::Vector3d e1 = reference_axis(n);
    const Eigen::Vector3d e2 = n.cross(e1);
    const Eigen::Vector3d pd = p.cast<double>();
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
    for (const Neighbor& h : within_delta) {
        const Eigen::Vector3d q = points[h.index].cast<double>() - pd;
        const Eigen::Vector2d uv(q.dot(e1), q.dot(e2));
        sum += uv;
        outer += uv * uv.transpose();
    }
    const auto count = static_cast<double>(within_delta.size());
    if (within_delta.size() < 2) return e2;
    const Eigen::Matrix2d cov = outer / count - (sum / count) * (sum / count).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    if (!(eig.eigenvalues()(1) > 1e-12 * delta_m * delta_m)) return e2;
    const Eigen::Vector2d d2 = eig.eigenvectors().col(1);
    Eigen::Vector3d y = (d2(0) * e1 + d2(1) * e2).normalized();
    const Eigen::Vector3d x = y.cross(n);
    double third = 0.0;
    double first_x = 0.0;
    for (const Neighbor& h : within_delta) {
        const Eigen::Vector3d q = points[h.index].cast<double>() - pd;
        const double t = q.dot(y) / delta_m;
        third += t * t * t;
        first_x += q.dot(x) / delta_m;
    }
    const double tol = 1e-3 * count;
    double sign = 1.0;
    if (std::abs(third) > tol) {
        sign = third > 0.0 ? 1.0 : -1.0;
    } else if (std::abs(first_x) > tol) {
        sign = first_x > 0.0 ? 1.0 : -1.0;
    } else {
        sign = y.dot(e2) >= 0.0 ? 1.0 : -1.0;
    }
    return sign * y;
}

}  // namespace

NormalEstimate estimate_normal(const PointCloud& points,
                               const Point3f& p,
                               std::span<const Neighbor> within_delta,
                               double delta_m,
                               const Eigen::Vector3d& sensor_origin,
                               const DescriptorConfig& config) {
    NormalEstimate out;
    const auto half = static_cast<float>(0.5 * delta_m);
    const auto full = static_cast<float>(delta_m);
    Eigen::Vector3d n;
    const Eigen::Vector3d view = sensor_origin - p.cast<double>();
    // DESIGN.md, last section: δ/2, then δ, then the view direction.
    if (pca_normal(points, p, within_delta, half * half, config.collinear_ratio, n)) {
        out.source = NormalSource::kPcaHalfDelta;
    } else if (pca_normal(points, p, within_delta, full * full, config.collinear_ratio, n)) {
        out.source = NormalSource::kPcaDelta;
    } else {
        out.source = NormalSource::kViewDirection;
        const double len = view.norm();
        n = len > 0.0 ? Eigen::Vector3d(view / len) : Eigen::Vector3d::UnitZ();
    }
    if (n.dot(view) < 0.0) n = -n;
    out.normal = n;
    return out;
}

Eigen::Matrix3d feature_frame(const PointCloud& points,
                              const Point3f& p,
                              std::span<const Neighbor> within_delta,
                              const Eigen::Vector3d& normal,
                              double delta_m,
                              const DescriptorConfig& config) {
    const Eigen::Vector3d z = normal.normalized();
    const double cos_threshold = std::cos(config.vertical_threshold_deg * std::numbers::pi / 180.0);
    Eigen::Vector3d x, y;
    const bool near_vertical = std::abs(z.z()) >= cos_threshold;
    if (!near_vertical && project_unit(Eigen::Vector3d::UnitZ(), z, y)) {
        x = y.cross(z);
    } else if (config.frame_fallback == "world_x") {
        x = reference_axis(z);
        y = z.cross(x);
    } else {
        y = dominant_axis(points, p, within_delta, z, delta_m);
        x = y.cross(z);
    }
    Eigen::Matrix3d r;
    r.col(0) = x.normalized();
    r.col(1) = y.normalized();
    r.col(2) = z;
    return r;
}

std::vector<float> height_patch(const PointCloud& points,
                                const Eigen::Isometry3d& T_world_feature,
                                std::span<const Neighbor> within_delta,
                                double delta_m,
                                const DescriptorConfig& config) {
    const int P = config.patch_size;
    const auto cells = static_cast<std::size_t>(P * P);
    constexpr double kEmpty = -std::numeric_limits<double>::infinity();
    std::vector<double> h(cells, kEmpty);
    const Eigen::Matrix3d Rt = T_world_feature.linear().transpose();
    const Eigen::Vector3d origin = T_world_feature.translation();
    const double cell_per_m = static_cast<double>(P) / (2.0 * delta_m);
    for (const Neighbor& n : within_delta) {
        const Eigen::Vector3d local = Rt * (points[n.index].cast<double>() - origin);
        const int col = static_cast<int>(std::floor((local.x() + delta_m) * cell_per_m));
        const int row = static_cast<int>(std::floor((local.y() + delta_m) * cell_per_m));
        if (col < 0 || col >= P || row < 0 || row >= P) continue;
        double& cell = h[static_cast<std::size_t>(row * P + col)];
        cell = std::max(cell, std::clamp(local.z(), -delta_m, delta_m) / delta_m);
    }
    // Fill holes from the cells filled before this pass, so the result is order-independent.
    std::vector<double> next;
    for (int pass = 0; pass < config.fill_passes; ++pass) {
        next = h;
        bool any_empty = false;
        for (int row = 0; row < P; ++row)
            for (int col = 0; col < P; ++col) {
                const auto i = static_cast<std::size_t>(row * P + col);
                if (h[i] != kEmpty) continue;
                double sum = 0.0;
                int count = 0;
                for (int dr = -1; dr <= 1; ++dr)
                    for (int dc = -1; dc <= 1; ++dc) {
                        const int r = row + dr, c = col + dc;
                        if (r < 0 || r >= P || c < 0 || c >= P) continue;
                        const double v = h[static_cast<std::size_t>(r * P + c)];
                        if (v == kEmpty) continue;
                        sum += v;
                        ++count;
                    }
                if (count > 0)
                    next[i] = sum / count;
                else
                    any_empty = true;
            }
        h.swap(next);
        if (!any_empty) break;
    }
    std::vector<float> out(cells);
    for (std::size_t i = 0; i < cells; ++i)
        out[i] = h[i] == kEmpty ? -1.0F : static_cast<float>(h[i]);
    return out;
}

Feature compute_feature(const Scan& scan,
                        std::uint32_t point_index,
                        std::span<const Neighbor> within_delta,
                        double delta_m,
                        const DescriptorConfig& config) {
    Feature f;
    f.point_index = point_index;
    const Point3f& p = scan.points[point_index];
    const NormalEstimate normal =
        estimate_normal(scan.points, p, within_delta, delta_m, sensor_origin(scan), config);
    f.normal_source = normal.source;
    f.T_world_feature.linear() =
        feature_frame(scan.points, p, within_delta, normal.normal, delta_m, config);
    f.T_world_feature.translation() = p.cast<double>();
    f.descriptor = height_patch(scan.points, f.T_world_feature, within_delta, delta_m, config);
    f.support = static_cast<std::uint32_t>(within_delta.size());
    return f;
}

float descriptor_distance(std::span<const float> a, std::span<const float> b) {
    const std::size_t n = std::min(a.size(), b.size());
    float sum = 0.0F;
    for (std::size_t i = 0; i < n; ++i) {
        const float d = a[i] - b[i];
        sum += d * d;
    }
    return std::sqrt(sum);
}

}  // namespace recur3d
