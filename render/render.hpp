// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// A small software point renderer (z-buffered disc splats) for the pictures of the reproduction:
// no GPU, no window, same input → same bytes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "stages/enum_names.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// An 8-bit RGB colour.
using Rgb = std::array<std::uint8_t, 3>;

/// An RGB image, row-major from the top-left pixel, 3 bytes per pixel.
struct Image {
    int width = 0;                  ///< pixels, >= 0
    int height = 0;                 ///< pixels, >= 0
    std::vector<std::uint8_t> rgb;  ///< width·height·3 bytes
    /// The colour of pixel (x, y), x to the right, y down; no bounds check beyond assert.
    Rgb at(int x, int y) const {
        const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                   static_cast<std::size_t>(x));
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

/// A pinhole camera looking from `eye` at `target`; image up is `up` projected onto the image
/// plane (world +z by default; +y is used instead when the view direction is parallel to it).
struct Camera {
    Eigen::Vector3d eye = Eigen::Vector3d(0.0, -5.0, 2.0);  ///< centre of projection, metres
    Eigen::Vector3d target = Eigen::Vector3d::Zero();       ///< point on the optical axis, metres
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();          ///< world up hint (not normalised)
    double vertical_fov_rad = 0.8726646259971648;  ///< full vertical field of view, (0, π)
    int width = 1280;                              ///< image width, pixels, >= 1
    int height = 960;                              ///< image height, pixels, >= 1
    double near_m = 1e-3;  ///< points nearer than this along the optical axis are not drawn, > 0
};

/// Where a world point lands in the image.
struct Projection {
    double x_px = 0.0;   ///< column, continuous: pixel i covers [i, i+1)
    double y_px = 0.0;   ///< row, continuous, downward: pixel j covers [j, j+1)
    double depth = 0.0;  ///< distance along the optical axis, metres (> 0 when in front)
};

/// Projects p with the pinhole model: focal f = (height/2)/tan(fov/2) pixels, principal point at
/// the image centre. nullopt if p is nearer than camera.near_m along the axis (or behind).
std::optional<Projection> project(const Camera& camera, const Eigen::Vector3d& p);

/// How a reconstruction picture colours its points (config key render.colour, --colour).
enum class ColourScheme {
    kWord,    ///< the most used words (by share of R̂ points) each its own colour, the rest grey
    kPaper,   ///< as the paper's figures: the most used word yellow, the others blue
    kHeight,  ///< a ramp over z, with a colour bar
    kPlain,   ///< one colour
};
inline constexpr EnumName<ColourScheme> kColourSchemeNames[] = {{ColourScheme::kWord, "word"},
                                                                {ColourScheme::kPaper, "paper"},
                                                                {ColourScheme::kHeight, "height"},
                                                                {ColourScheme::kPlain, "plain"}};
constexpr std::span<const EnumName<ColourScheme>> enum_names(ColourScheme) {
    return kColourSchemeNames;
}

/// How the renderer draws points.
struct RenderConfig {
    double point_radius_px =
        1.6;  ///< disc radius at the target's depth, pixels; falls as 1/depth; > 0
    double point_radius_m = 0.0;  ///< if > 0, the disc radius in metres instead (projected); >= 0
    double min_radius_px = 0.5;   ///< smallest disc radius, pixels; > 0
    double max_radius_px = 6.0;   ///< largest disc radius, pixels; >= min_radius_px
    int background = 250;         ///< background grey level (white to light grey), 0..255
    double depth_fade = 0.35;   ///< darkening of the farthest point relative to the nearest, [0, 1)
    double edge_shading = 1.0;  ///< strength of the silhouette (eye-dome) shading; 0 = off; >= 0
    ColourScheme colour = ColourScheme::kWord;  ///< how reconstructions are coloured

    template <class V>
    void visit(V& v) {
        v("point_radius_px", point_radius_px);
        v("point_radius_m", point_radius_m);
        v("min_radius_px", min_radius_px);
        v("max_radius_px", max_radius_px);
        v("background", background);
        v("depth_fade", depth_fade);
        v("edge_shading", edge_shading);
        v("colour", colour);
    }
    void validate() const {
        if (!(point_radius_px > 0.0 && std::isfinite(point_radius_px)))
            throw std::invalid_argument("point_radius_px must be > 0");
        if (!(point_radius_m >= 0.0 && std::isfinite(point_radius_m)))
            throw std::invalid_argument("point_radius_m must be >= 0 (0 = use point_radius_px)");
        if (!(min_radius_px > 0.0 && std::isfinite(min_radius_px)))
            throw std::invalid_argument("min_radius_px must be > 0");
        if (!(max_radius_px >= min_radius_px && std::isfinite(max_radius_px)))
            throw std::invalid_argument("max_radius_px must be >= min_radius_px");
        if (background < 0 || background > 255)
            throw std::invalid_argument("background must be in 0..255");
        if (!(depth_fade >= 0.0 && depth_fade < 1.0))
            throw std::invalid_argument("depth_fade must be in [0, 1)");
        if (!(edge_shading >= 0.0 && std::isfinite(edge_shading)))
            throw std::invalid_argument("edge_shading must be >= 0");
    }
};

/// Renders world-frame points with one colour each (rgb.size() == points.size(), else
/// std::invalid_argument) into a camera.width × camera.height image. Each point is a disc; a
/// pixel keeps the nearest disc (ties: the lower point index). Deterministic.
Image render_points(std::span<const Point3f> points,
                    std::span<const Rgb> rgb,
                    const Camera& camera,
                    const RenderConfig& config);

/// Default viewpoints of auto_camera.
enum class CameraView {
    kPerspective,  ///< from above and behind the scene centre, about 35° down, slightly oblique
    kTop,          ///< straight down, image up = world +y
};

/// "perspective" or "top"; std::invalid_argument otherwise.
CameraView parse_camera_view(std::string_view name);

/// A camera of the given size that shows the whole scene: it frames the box of the 1st–99th
/// percentile of each coordinate (so a few far stray returns do not shrink the scene), with a
/// small margin. Deterministic; an empty cloud gives a camera looking at the origin.
Camera auto_camera(std::span<const Point3f> points,
                   CameraView view,
                   int width,
                   int height,
                   double vertical_fov_rad = Camera{}.vertical_fov_rad);

/// Colours for clouds that carry none: a ramp over z between the 1st and 99th z percentile
/// (dark slate low, grey-green middle, sand high), so floors and walls read apart.
std::vector<Rgb> height_colours(std::span<const Point3f> points);

/// Pastes `tile` into `canvas` with its top-left corner at (x0, y0), clipped to the canvas.
void paste(Image& canvas, const Image& tile, int x0, int y0);

/// A canvas filled with one colour.
Image blank_image(int width, int height, Rgb colour);

}  // namespace recur3d
