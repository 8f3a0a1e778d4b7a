// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages/knn.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Normal, upright frame and height-patch descriptor of a feature (DESIGN.md stage 5).
struct DescriptorConfig {
    int patch_size = 10;  ///< descriptor side P (P×P cells over [−δ, δ]²); 2..64
    /// Normals closer than this to vertical (up or down) use frame_fallback, degrees; 0..45.
    double vertical_threshold_deg = 10.0;
    /// Frame for near-vertical normals: "dominant" (2-D PCA of the patch) or "world_x".
    std::string frame_fallback = "dominant";
    /// PCA points count as collinear when λ_mid < collinear_ratio · λ_max; 0..1.
    double collinear_ratio = 0.05;
    /// Dilation passes that fill empty patch cells from their 8 neighbours; 0..P.
    int fill_passes = 2;

    template <class V>
    void visit(V& v) {
        v("patch_size", patch_size);
        v("vertical_threshold_deg", vertical_threshold_deg);
        v("frame_fallback", frame_fallback);
        v("collinear_ratio", collinear_ratio);
        v("fill_passes", fill_passes);
    }
    void validate() const {
        if (patch_size < 2 || patch_size > 64)
            throw std::invalid_argument("patch_size must be in 2..64");
        if (!(vertical_threshold_deg >= 0.0 && vertical_threshold_deg <= 45.0))
            throw std::invalid_argument("vertical_threshold_deg must be in [0, 45]");
        if (frame_fallback != "dominant" && frame_fallback != "world_x")
            throw std::invalid_argument("frame_fallback must be \"dominant\" or \"world_x\"");
        if (!(collinear_ratio >= 0.0 && collinear_ratio < 1.0))
            throw std::invalid_argument("collinear_ratio must be in [0, 1)");
        if (fill_passes < 0 || fill_passes > patch_size)
            throw std::invalid_argument("fill_passes must be in 0..patch_size");
    }
};

/// A surface normal and which rung of the fallback chain gave it.
struct NormalEstimate {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, toward the sensor
    NormalSource source = NormalSource::kPcaHalfDelta;
};

/// Normal at point p of `points` from its neighbours within δ (sorted by distance, as
/// KdTree::radius_search returns them): PCA within δ/2 if they hold ≥ 3 non-collinear points,
/// else PCA within δ, else the direction toward the sensor. Oriented toward `sensor_origin`.
NormalEstimate estimate_normal(const PointCloud& points,
                               const Point3f& p,
                               std::span<const Neighbor> within_delta,
                               double delta_m,
                               const Eigen::Vector3d& sensor_origin,
                               const DescriptorConfig& config);

/// Rotation [x y z] of the feature frame: z = normal, y = world up (0,0,1) projected onto the
/// plane ⊥ z, x = y × z. Within vertical_threshold_deg of vertical: "dominant" takes y along the
/// largest 2-D principal axis of the neighbours projected on the plane, its sign chosen by the
/// patch (third moment along y, then first moment along x, then n × world x); "world_x" takes
/// x = world x projected and y = z × x. Always orthonormal and finite.
Eigen::Matrix3d feature_frame(const PointCloud& points,
                              const Point3f& p,
                              std::span<const Neighbor> within_delta,
                              const Eigen::Vector3d& normal,
                              double delta_m,
                              const DescriptorConfig& config);

/// P×P height patch (row-major, row = frame y, column = frame x, both from −δ to δ): each cell
/// the largest height (q − p)·z of the neighbours over it, clamped to [−δ, δ] and divided by δ;
/// empty cells filled by fill_passes rounds of averaging filled 8-neighbours, the rest −1.
std::vector<float> height_patch(const PointCloud& points,
                                const Eigen::Isometry3d& T_world_feature,
                                std::span<const Neighbor> within_delta,
                                double delta_m,
                                const DescriptorConfig& config);

/// The whole feature of point `point_index` of `scan`: normal, frame, descriptor, support
/// (= within_delta.size()). kind and scan index are left for the caller.
Feature compute_feature(const Scan& scan,
                        std::uint32_t point_index,
                        std::span<const Neighbor> within_delta,
                        double delta_m,
                        const DescriptorConfig& config);

/// Euclidean distance of two descriptors of equal length.
float descriptor_distance(std::span<const float> a, std::span<const float> b);

}  // namespace recur3d
