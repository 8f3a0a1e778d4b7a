// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages/enum_names.hpp"
#include "stages/knn.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// The upright frame of a feature whose normal is near vertical.
enum class FrameFallback {
    kDominant,  ///< 2-D PCA of the patch
    kWorldX,    ///< world x projected onto the tangent plane
};
inline constexpr EnumName<FrameFallback> kFrameFallbackNames[] = {
    {FrameFallback::kDominant, "dominant"}, {FrameFallback::kWorldX, "world_x"}};
constexpr std::span<const EnumName<FrameFallback>> enum_names(FrameFallback) {
    return kFrameFallbackNames;
}

/// How a descriptor cell gets its height.
enum class PatchSampling {
    kInterpolated,  ///< weighted mean of the front surface near the cell centre
    kCellMax,       ///< largest height of the points inside the cell
};
inline constexpr EnumName<PatchSampling> kPatchSamplingNames[] = {
    {PatchSampling::kInterpolated, "interpolated"}, {PatchSampling::kCellMax, "cell_max"}};
constexpr std::span<const EnumName<PatchSampling>> enum_names(PatchSampling) {
    return kPatchSamplingNames;
}

/// Normal, upright frame and height-patch descriptor of a feature (DESIGN.md stage 5).
struct DescriptorConfig {
    int patch_size = 10;  ///< descriptor side P (P×P cells over [−δ, δ]²); 2..64
    /// Normals closer than this to vertical (up or down) use frame_fallback, degrees; 0..45.
    double vertical_threshold_deg = 10.0;
    /// Frame for near-vertical normals: dominant (2-D PCA of the patch) or world_x.
    FrameFallback frame_fallback = FrameFallback::kDominant;
    /// PCA points count as collinear when λ_mid < collinear_ratio · λ_max; 0..1.
    double collinear_ratio = 0.05;
    /// "cell_max": dilation passes that fill empty patch cells from their 8 neighbours; 0..P.
    /// ("interpolated" needs none: its splat radius follows the beam spacing.)
    int fill_passes = 2;
    /// How a cell gets its height: interpolated (weighted mean of the front surface near the
    /// cell centre, little affected by where the beams happen to hit) or cell_max (largest
    /// height of the points inside the cell).
    PatchSampling patch_sampling = PatchSampling::kCellMax;
    /// "interpolated": points within this many cell widths of a cell centre contribute; 0.5..4.
    double splat_radius_cells = 1.5;
    /// "interpolated": points lower than the cell's highest nearby point by more than this
    /// fraction of δ belong to a surface behind it and are left out; > 0.
    double front_tolerance = 0.3;
    /// "interpolated": a cell whose summed point weight reaches this fraction of what a surface
    /// seen at the feature's beam spacing would give counts as fully covered; less coverage
    /// blends its height toward −1 ("nothing near"), so silhouettes move smoothly with the
    /// samples; 0 = no blending (any nearby point covers the cell); 0..1.
    double coverage_fraction = 0.5;
    /// PCA weights points by (1 − d²/r²)² (r = the PCA radius), so that the normal changes
    /// smoothly as points enter or leave the ball; false = equal weights.
    bool weighted_normals = false;
    /// The patch sees the points within this multiple of δ; √2 reaches the corners of the
    /// [−δ, δ]² square, 1 cuts them (and the in-plane reach of raised points) at the δ ball;
    /// 1..2. Normal, frame and support always use the points within δ.
    double patch_radius_factor = 1.0;
    /// Radius of the first PCA rung of the normal, as a fraction of δ (DESIGN.md: 1/2). At
    /// corners and edges, where interest points sit, a wider ball changes its balance of faces
    /// less when the samples shift by part of a beam, so the normal turns less; 0.25..1.
    double normal_radius_factor = 0.5;

    template <class V>
    void visit(V& v) {
        v("patch_size", patch_size);
        v("vertical_threshold_deg", vertical_threshold_deg);
        v("frame_fallback", frame_fallback);
        v("collinear_ratio", collinear_ratio);
        v("fill_passes", fill_passes);
        v("patch_sampling", patch_sampling);
        v("splat_radius_cells", splat_radius_cells);
        v("front_tolerance", front_tolerance);
        v("coverage_fraction", coverage_fraction);
        v("weighted_normals", weighted_normals);
        v("patch_radius_factor", patch_radius_factor);
        v("normal_radius_factor", normal_radius_factor);
    }
    void validate() const {
        if (patch_size < 2 || patch_size > 64)
            throw std::invalid_argument("patch_size must be in 2..64");
        if (!(vertical_threshold_deg >= 0.0 && vertical_threshold_deg <= 45.0))
            throw std::invalid_argument("vertical_threshold_deg must be in [0, 45]");
        if (!(collinear_ratio >= 0.0 && collinear_ratio < 1.0))
            throw std::invalid_argument("collinear_ratio must be in [0, 1)");
        if (fill_passes < 0 || fill_passes > patch_size)
            throw std::invalid_argument("fill_passes must be in 0..patch_size");
        if (!(splat_radius_cells >= 0.5 && splat_radius_cells <= 4.0))
            throw std::invalid_argument("splat_radius_cells must be in [0.5, 4]");
        if (!(front_tolerance > 0.0)) throw std::invalid_argument("front_tolerance must be > 0");
        if (!(coverage_fraction >= 0.0 && coverage_fraction <= 1.0))
            throw std::invalid_argument("coverage_fraction must be in [0, 1]");
        if (!(patch_radius_factor >= 1.0 && patch_radius_factor <= 2.0))
            throw std::invalid_argument("patch_radius_factor must be in [1, 2]");
        if (!(normal_radius_factor >= 0.25 && normal_radius_factor <= 1.0))
            throw std::invalid_argument("normal_radius_factor must be in [0.25, 1]");
    }
};

/// A surface normal and which rung of the fallback chain gave it.
struct NormalEstimate {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, toward the sensor
    NormalSource source = NormalSource::kPcaHalfDelta;
};

/// Normal at point p of `points` from its neighbours within δ (sorted by distance, as
/// KdTree::radius_search returns them): PCA within normal_radius_factor·δ (δ/2 by default) if
/// they hold ≥ 3 non-collinear points, else PCA within δ, else the direction toward the sensor.
/// Oriented toward `sensor_origin`.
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

/// P×P height patch (row-major, row = frame y, column = frame x, both from −δ to δ) of the
/// `neighbours`, heights (q − p)·z clamped to [−δ, δ] and divided by δ; cells with nothing near
/// are −1. "cell_max": each cell the largest height over it, empty cells filled by fill_passes
/// rounds of averaging filled 8-neighbours. "interpolated": see DescriptorConfig;
/// beam_spacing_m (range · α at the feature, 0 = unknown) sets the splat radius and the weight
/// of a fully covered cell, cos_incidence (|z · view direction|) the surface's point density.
std::vector<float> height_patch(const PointCloud& points,
                                const Eigen::Isometry3d& T_world_feature,
                                std::span<const Neighbor> neighbours,
                                double delta_m,
                                const DescriptorConfig& config,
                                double beam_spacing_m = 0.0,
                                double cos_incidence = 1.0);

/// The whole feature of point `point_index` of `scan`: normal, frame, descriptor, support (the
/// points within δ). `neighbours` are the points within patch_radius_factor·δ, sorted by
/// distance as KdTree::radius_search returns them; kind and scan index are left for the caller.
Feature compute_feature(const Scan& scan,
                        std::uint32_t point_index,
                        std::span<const Neighbor> neighbours,
                        double delta_m,
                        const DescriptorConfig& config);

/// Euclidean distance of two descriptors of equal length.
float descriptor_distance(std::span<const float> a, std::span<const float> b);

}  // namespace recur3d
