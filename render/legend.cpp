// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/legend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/text.hpp"

namespace recur3d {
namespace {

constexpr Rgb kPanel{255, 255, 255};
constexpr Rgb kInk{40, 40, 40};
constexpr Rgb kRule{190, 190, 190};
constexpr int kLine = 11;      // line height, font pixels
constexpr int kPad = 6;        // panel padding, font pixels
constexpr int kBarWidth = 10;  // colour ramp width, font pixels
constexpr int kBarHeight = 60;

// Round steps 1, 2, 5 × 10^k: the largest one <= limit (limit > 0).
double round_step_below(double limit) {
    const double p = std::pow(10.0, std::floor(std::log10(limit)));
    for (const double m : {5.0, 2.0, 1.0})
        if (m * p <= limit * (1.0 + 1e-12)) return m * p;
    return p;
}

// Tick values of the colour bar: multiples of a round step, 3 to 6 of them within [low, high].
std::vector<double> bar_ticks(double low, double high) {
    const double step = round_step_below((high - low) / 3.0);
    std::vector<double> ticks;
    for (double t = std::ceil(low / step - 1e-9) * step; t <= high + 1e-9 * step; t += step)
        ticks.push_back(std::abs(t) < 1e-9 * step ? 0.0 : t);
    return ticks;
}

std::string tick_text(double value, double step) {
    const int decimals = step >= 1.0 ? 0 : step >= 0.1 ? 1 : 2;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
    return buf;
}

int bar_label_width(const ColourBar& bar, int scale) {
    const auto ticks = bar_ticks(bar.low, bar.high);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    int w = 0;
    for (const double t : ticks) w = std::max(w, text_width(tick_text(t, step), scale));
    return w;
}

}  // namespace

ScaleBar scale_bar_for(const Camera& camera, double max_px) {
    const Eigen::Vector3d forward = (camera.target - camera.eye).normalized();
    const double depth = (camera.target - camera.eye).dot(forward);
    const double f = 0.5 * camera.height / std::tan(0.5 * camera.vertical_fov_rad);
    const double px_per_m = f / depth;
    ScaleBar s;
    if (!(max_px > 0.0) || !(px_per_m > 0.0) || !std::isfinite(px_per_m)) return s;
    s.length_m = round_step_below(max_px / px_per_m);
    s.length_px = s.length_m * px_per_m;
    return s;
}

std::string format_length(double metres) {
    char buf[32];
    const auto fmt = [&](double v, const char* unit) {
        std::snprintf(buf, sizeof buf, "%.*f %s", std::abs(v - std::round(v)) < 1e-9 ? 0 : 1, v,
                      unit);
    };
    if (metres >= 1000.0)
        fmt(metres / 1000.0, "km");
    else if (metres >= 1.0)
        fmt(metres, "m");
    else if (metres >= 0.01)
        fmt(metres * 100.0, "cm");
    else
        fmt(metres * 1000.0, "mm");
    return buf;
}

int legend_text_scale(int image_height) {
    return image_height <= 600 ? 1 : 1 + (image_height - 600 + 479) / 480;
}

int legend_panel_width(const Legend& legend, int scale) {
    const int swatch = (kGlyphHeight + 3) * scale;
    int w = std::max(text_width(legend.title, scale), 80 * scale);  // room for a scale bar
    for (const LegendEntry& e : legend.entries)
        w = std::max(w, swatch + text_width(e.label, scale));
    for (const std::string& n : legend.notes) w = std::max(w, text_width(n, scale));
    if (legend.bar) {
        w = std::max(w, text_width(legend.bar->title, scale));
        w = std::max(w, (kBarWidth + 4) * scale + bar_label_width(*legend.bar, scale));
    }
    return w + 2 * kPad * scale;
}

LegendLayout draw_legend(
    Image& canvas, int x0, const Legend& legend, const Camera* camera, int scale) {
    LegendLayout out;
    out.x0 = x0;
    out.width = canvas.width - x0;
    fill_rect(canvas, x0, 0, out.width, canvas.height, kPanel);
    fill_rect(canvas, x0, 0, scale, canvas.height, kRule);
    const int left = x0 + kPad * scale;
    const int inner = out.width - 2 * kPad * scale;
    int y = kPad * scale;
    if (!legend.title.empty()) {
        draw_text(canvas, legend.title, left, y, scale, kInk);
        y += (kLine + 3) * scale;
    }
    for (const LegendEntry& e : legend.entries) {
        const int side = kGlyphHeight * scale;
        fill_rect(canvas, left, y, side, side, kInk);  // a dark rim so pale colours show
        fill_rect(canvas, left + scale, y + scale, side - 2 * scale, side - 2 * scale, e.colour);
        out.swatches.push_back({left + scale, y + scale, side - 2 * scale, side - 2 * scale});
        draw_text(canvas, e.label, left + side + 3 * scale, y, scale, kInk);
        y += kLine * scale;
    }
    if (legend.bar && legend.bar->ramp.size() >= 2 && legend.bar->high > legend.bar->low) {
        const ColourBar& bar = *legend.bar;
        y += 3 * scale;
        draw_text(canvas, bar.title, left, y, scale, kInk);
        y += kLine * scale;
        const int top = y + kGlyphHeight * scale / 2, h = kBarHeight * scale, w = kBarWidth * scale;
        // Row r from the bottom shows the ramp at t = r / (h − 1), linearly between stops.
        for (int r = 0; r < h; ++r) {
            const double t =
                static_cast<double>(r) / (h - 1) * static_cast<double>(bar.ramp.size() - 1);
            const auto i = std::min(static_cast<std::size_t>(t), bar.ramp.size() - 2);
            const double u = t - static_cast<double>(i);
            Rgb c;
            for (std::size_t ch = 0; ch < 3; ++ch)
                c[ch] = static_cast<std::uint8_t>(
                    std::lround((1.0 - u) * bar.ramp[i][ch] + u * bar.ramp[i + 1][ch]));
            fill_rect(canvas, left, top + h - 1 - r, w, 1, c);
        }
        out.bar = {left, top, w, h};
        const auto ticks = bar_ticks(bar.low, bar.high);
        const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
        for (const double t : ticks) {
            const int row =
                top + h - 1 -
                static_cast<int>(std::lround((t - bar.low) / (bar.high - bar.low) * (h - 1)));
            fill_rect(canvas, left + w, row, 2 * scale, std::max(1, scale / 2), kInk);
            draw_text(canvas, tick_text(t, step), left + w + 4 * scale,
                      row - kGlyphHeight * scale / 2, scale, kInk);
        }
        y = top + h + kGlyphHeight * scale;
    }
    for (const std::string& n : legend.notes) {
        y += 2 * scale;
        draw_text(canvas, n, left, y, scale, kInk);
        y += kLine * scale;
    }
    if (legend.scale_bar && camera != nullptr && inner > 0) {
        out.scale_bar = scale_bar_for(*camera, inner);
        if (out.scale_bar.length_px >= 1.0) {
            const int len = static_cast<int>(std::lround(out.scale_bar.length_px));
            const int base = canvas.height - kPad * scale - kGlyphHeight * scale;
            const int line_y = base - 4 * scale;
            fill_rect(canvas, left, line_y, len, scale, kInk);
            fill_rect(canvas, left, line_y - 2 * scale, scale, 5 * scale, kInk);
            fill_rect(canvas, left + len - scale, line_y - 2 * scale, scale, 5 * scale, kInk);
            out.scale = {left, line_y, len, scale};
            draw_text(canvas, format_length(out.scale_bar.length_m), left,
                      line_y - (3 + kGlyphHeight) * scale, scale, kInk);
            // Exact for points at the target's depth: in a top view, a height.
            const Eigen::Vector3d fwd = (camera->target - camera->eye).normalized();
            char where[48];
            if (fwd.z() < -0.999)
                std::snprintf(where, sizeof where, "at z = %.1f m", camera->target.z());
            else
                std::snprintf(where, sizeof where, "at the centre's depth");
            draw_text(canvas, where, left, base, scale, kInk);
        }
    }
    return out;
}

Image render_with_legend(std::span<const Point3f> points,
                         std::span<const Rgb> rgb,
                         CameraView view,
                         int width,
                         int height,
                         const RenderConfig& config,
                         const Legend& legend,
                         LegendLayout* layout) {
    const int scale = legend_text_scale(height);
    const int panel = legend_panel_width(legend, scale);
    if (panel > 0.4 * width) {
        if (layout != nullptr) *layout = LegendLayout{};
        return render_points(points, rgb, auto_camera(points, view, width, height), config);
    }
    const Camera camera = auto_camera(points, view, width - panel, height);
    const Image scene = render_points(points, rgb, camera, config);
    Image canvas = blank_image(width, height, Rgb{0, 0, 0});
    paste(canvas, scene, 0, 0);
    const LegendLayout l = draw_legend(canvas, width - panel, legend, &camera, scale);
    if (layout != nullptr) *layout = l;
    return canvas;
}

}  // namespace recur3d
