// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The legend panel of every picture: what each colour means, a colour bar for height colours and
// a scale bar, drawn with the built-in font (render/text.hpp) in a panel at the right edge.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "render/render.hpp"

namespace recur3d {

/// One line of a legend: a colour swatch and what it means.
struct LegendEntry {
    Rgb colour{};
    std::string label;
};

/// A colour ramp with labelled values, low at the bottom.
struct ColourBar {
    std::string title;      ///< e.g. "height z [m]"
    double low = 0.0;       ///< value at the first ramp colour
    double high = 1.0;      ///< value at the last ramp colour, > low
    std::vector<Rgb> ramp;  ///< colours from low to high at even steps, >= 2
};

/// What a picture shows.
struct Legend {
    std::string title;                 ///< first line, e.g. "colour: word (share of points)"
    std::vector<LegendEntry> entries;  ///< swatches, in order
    std::optional<ColourBar> bar;      ///< for height-coloured points
    std::vector<std::string> notes;    ///< plain lines after the entries (e.g. a z cut)
    bool scale_bar = true;             ///< a round length in metres from the camera
};

/// A round length for a scale bar: 1, 2 or 5 × 10^k metres.
struct ScaleBar {
    double length_m = 0.0;   ///< the length it stands for
    double length_px = 0.0;  ///< its length in the image at the camera's target depth
};

/// The longest round length whose image at the target's depth (f / depth pixels per metre,
/// exact for points at that depth) is at most max_px pixels. max_px > 0.
ScaleBar scale_bar_for(const Camera& camera, double max_px);

/// "1 m", "20 cm", "5 mm", "2 km".
std::string format_length(double metres);

/// Where draw_legend put things, [x, y, w, h] in image pixels (for tests and callers).
struct LegendLayout {
    int x0 = 0;                                ///< left edge of the panel
    int width = 0;                             ///< panel width; 0 = no legend drawn
    std::vector<std::array<int, 4>> swatches;  ///< one per entry
    std::array<int, 4> bar{};                  ///< the colour ramp (zero size if none)
    std::array<int, 4> scale{};                ///< the scale bar line (zero size if none)
    ScaleBar scale_bar;                        ///< what it stands for
};

/// Font scale for an image of this height: 1 up to 600 pixels, then one more per 480.
int legend_text_scale(int image_height);

/// Width in pixels of the panel that holds `legend` at font scale `scale`.
int legend_panel_width(const Legend& legend, int scale);

/// Draws the panel over [x0, canvas.width) × [0, canvas.height); the scale bar (if asked for and
/// camera is given) uses the camera of the scene drawn left of x0.
LegendLayout draw_legend(
    Image& canvas, int x0, const Legend& legend, const Camera* camera, int scale);

/// Renders `points` from auto_camera(view) into the left part of a width × height image and the
/// legend into a panel on the right. If the panel would take more than 40 % of the width (tiny
/// images), the scene takes the whole image and no legend is drawn (layout->width == 0).
Image render_with_legend(std::span<const Point3f> points,
                         std::span<const Rgb> rgb,
                         CameraView view,
                         int width,
                         int height,
                         const RenderConfig& config,
                         const Legend& legend,
                         LegendLayout* layout = nullptr);

}  // namespace recur3d
