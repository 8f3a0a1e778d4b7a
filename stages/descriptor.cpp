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
/// are fewer than 3 or (nearly) collinear. `weighted`: weights (1 − d²/r²)², so a point entering
/// or leaving the ball moves the normal continuously (on a 2 cm beam grid a δ/2 ball holds ~20
/// points, and equal weights let the grid's phase tilt normals at edges by several degrees).
bool pca_normal(const PointCloud& points,
                const Point3f& p,
                std::span<const Neighbor> sorted,
                float squared_radius,
                double collinear_ratio,
                bool weighted,
                Eigen::Vector3d& normal) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    double total = 0.0;
    std::size_t n = 0;
    const Eigen::Vector3d pd = p.cast<double>();
    const double inv_r2 = 1.0 / static_cast<double>(squared_radius);
    for (const Neighbor& h : sorted) {
        if (h.squared_dist >= squared_radius) break;  // sorted: the rest are farther
        const Eigen::Vector3d q = points[h.index].cast<double>() - pd;
        const double t = 1.0 - static_cast<double>(h.squared_dist) * inv_r2;
        const double w = weighted ? t * t : 1.0;
        sum += w * q;
        outer += w * (q * q.transpose());
        total += w;
        ++n;
    }
    if (n < 3 || !(total > 0.0)) return false;
    const double inv = 1.0 / total;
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

/// The "interpolated" patch (DescriptorConfig): the paper's patch is an interpolated range image
/// seen along the normal, whereas the largest height inside a 2 cm cell jumps with the beam
/// grid's phase, most of all at silhouettes, where a cell flips between a height and −1. Each
/// cell takes a (1 − d²/r²)²-weighted mean over the points within r of its centre in the plane,
/// keeping only the front surface (within front_tolerance·δ of the highest of them) so a depth
/// jump stays a jump; partly covered cells blend toward −1 by their weight, so the silhouette
/// moves continuously with the samples. Writes h (already −inf) in place; cells left at −inf
/// have no point within r.
void interpolated_patch(const PointCloud& points,
                        const Eigen::Matrix3d& Rt,
                        const Eigen::Vector3d& origin,
                        std::span<const Neighbor> neighbours,
                        double delta_m,
                        const DescriptorConfig& config,
                        double beam_spacing_m,
                        double cos_incidence,
                        std::vector<double>& h) {
    const int P = config.patch_size;
    const auto cells = static_cast<std::size_t>(P * P);
    const double cell_m = 2.0 * delta_m / static_cast<double>(P);
    const double cell_per_m = 1.0 / cell_m;
    // The splat radius follows the coarser of cell and beam spacing, so far surfaces have no holes.
    const double spacing = std::max(cell_m, beam_spacing_m);
    const double r = config.splat_radius_cells * spacing;
    const double r2 = r * r;
    const int reach = static_cast<int>(std::ceil(r * cell_per_m));
    // A surface sampled at spacing s, seen at incidence cos θ, has cos θ / s² points per m² of
    // the patch plane; ∫(1 − d²/r²)² dA = π r² / 3.
    double full_weight = 0.0;
    if (beam_spacing_m > 0.0 && config.coverage_fraction > 0.0) {
        const double density = std::max(0.2, cos_incidence) / (beam_spacing_m * beam_spacing_m);
        full_weight = config.coverage_fraction * density * std::numbers::pi * r2 / 3.0;
    }
    struct Local {
        double x, y, z;
    };
    std::vector<Local> locals;
    locals.reserve(neighbours.size());
    for (const Neighbor& n : neighbours) {
        const Eigen::Vector3d l = Rt * (points[n.index].cast<double>() - origin);
        locals.push_back({l.x(), l.y(), std::clamp(l.z(), -delta_m, delta_m) / delta_m});
    }
    // Visits the cells whose centre lies within r of the point, in the plane.
    auto for_cells = [&](const Local& q, auto&& body) {
        const double fx = (q.x + delta_m) * cell_per_m - 0.5;  // in cell-centre units
        const double fy = (q.y + delta_m) * cell_per_m - 0.5;
        const int c0 = static_cast<int>(std::floor(fx));
        const int r0 = static_cast<int>(std::floor(fy));
        for (int row = std::max(0, r0 - reach + 1); row <= std::min(P - 1, r0 + reach); ++row)
            for (int col = std::max(0, c0 - reach + 1); col <= std::min(P - 1, c0 + reach); ++col) {
                const double dx = (fx - col) * cell_m, dy = (fy - row) * cell_m;
                const double d2 = dx * dx + dy * dy;
                if (d2 < r2) body(static_cast<std::size_t>(row * P + col), d2);
            }
    };
    for (const Local& q : locals)
        for_cells(q, [&](std::size_t i, double) { h[i] = std::max(h[i], q.z); });
    std::vector<double> sum(cells, 0.0), weight(cells, 0.0);
    for (const Local& q : locals)
        for_cells(q, [&](std::size_t i, double d2) {
            if (q.z < h[i] - config.front_tolerance) return;
            const double t = 1.0 - d2 / r2;
            sum[i] += t * t * q.z;
            weight[i] += t * t;
        });
    for (std::size_t i = 0; i < cells; ++i) {
        if (!(weight[i] > 0.0)) continue;
        const double mean = sum[i] / weight[i];
        const double c = full_weight > 0.0 ? std::min(1.0, weight[i] / full_weight) : 1.0;
        h[i] = c * mean - (1.0 - c);
    }
}

}  // namespace

NormalEstimate estimate_normal(const PointCloud& points,
                               const Point3f& p,
                               std::span<const Neighbor> within_delta,
                               double delta_m,
                               const Eigen::Vector3d& sensor_origin,
                               const DescriptorConfig& config) {
    NormalEstimate out;
    const auto first = static_cast<float>(config.normal_radius_factor * delta_m);
    const auto full = static_cast<float>(delta_m);
    Eigen::Vector3d n;
    const Eigen::Vector3d view = sensor_origin - p.cast<double>();
    // DESIGN.md, last section: δ/2 (normal_radius_factor), then δ, then the view direction.
    if (pca_normal(points, p, within_delta, first * first, config.collinear_ratio,
                   config.weighted_normals, n)) {
        out.source = NormalSource::kPcaHalfDelta;
    } else if (pca_normal(points, p, within_delta, full * full, config.collinear_ratio,
                          config.weighted_normals, n)) {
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
    } else if (config.frame_fallback == FrameFallback::kWorldX) {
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
                                std::span<const Neighbor> neighbours,
                                double delta_m,
                                const DescriptorConfig& config,
                                double beam_spacing_m,
                                double cos_incidence) {
    const int P = config.patch_size;
    const auto cells = static_cast<std::size_t>(P * P);
    constexpr double kEmpty = -std::numeric_limits<double>::infinity();
    std::vector<double> h(cells, kEmpty);
    const Eigen::Matrix3d Rt = T_world_feature.linear().transpose();
    const Eigen::Vector3d origin = T_world_feature.translation();
    const double cell_m = 2.0 * delta_m / static_cast<double>(P);
    const double cell_per_m = 1.0 / cell_m;
    if (config.patch_sampling == PatchSampling::kInterpolated) {
        interpolated_patch(points, Rt, origin, neighbours, delta_m, config, beam_spacing_m,
                           cos_incidence, h);
        std::vector<float> out(cells);
        for (std::size_t i = 0; i < cells; ++i)
            out[i] = h[i] == kEmpty ? -1.0F : static_cast<float>(h[i]);
        return out;
    }
    for (const Neighbor& n : neighbours) {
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
                        std::span<const Neighbor> neighbours,
                        double delta_m,
                        const DescriptorConfig& config) {
    Feature f;
    f.point_index = point_index;
    const Point3f& p = scan.points[point_index];
    // The sorted prefix within δ, the set a radius query at δ would return.
    const auto r = static_cast<float>(delta_m);
    const auto end =
        std::partition_point(neighbours.begin(), neighbours.end(),
                             [&](const Neighbor& h) { return h.squared_dist < r * r; });
    const std::span<const Neighbor> within_delta(neighbours.begin(), end);
    const NormalEstimate normal =
        estimate_normal(scan.points, p, within_delta, delta_m, sensor_origin(scan), config);
    f.normal_source = normal.source;
    f.T_world_feature.linear() =
        feature_frame(scan.points, p, within_delta, normal.normal, delta_m, config);
    f.T_world_feature.translation() = p.cast<double>();
    const Eigen::Vector3d view = sensor_origin(scan) - p.cast<double>();
    const double range = view.norm();
    const double cos_incidence =
        range > 0.0 ? std::abs(f.T_world_feature.linear().col(2).dot(view)) / range : 1.0;
    f.descriptor = height_patch(scan.points, f.T_world_feature, neighbours, delta_m, config,
                                range * coarser_alpha_rad(scan), cos_incidence);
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
