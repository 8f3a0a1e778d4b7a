// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/ceiling.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace recur3d {
namespace {

double quantile(std::vector<float> v, double q) {
    const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

std::vector<float> coordinate(std::span<const Point3f> points, int axis) {
    std::vector<float> v(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) v[i] = points[i][axis];
    return v;
}

}  // namespace

double mean_z(std::span<const Point3f> points) {
    double s = 0.0;
    for (const Point3f& p : points) s += p.z();
    return points.empty() ? 0.0 : s / static_cast<double>(points.size());
}

CeilingCut ceiling_cut(std::span<const Point3f> points, double eye_z_m) {
    constexpr std::size_t kMinPoints = 200;
    constexpr int kBins = 100, kGrid = 48;
    // Measured (docs/pictures.md): real and simulated rooms and corridors have 5–37 % of their
    // points in the top layer over 47–98 % of the footprint (a corridor's R̂ 5.0 %); KITTI, 3DTK
    // and campus_360 under 1 % over under 12 %.
    constexpr double kTopFraction = 0.15, kMinShare = 0.02, kMinCoverage = 0.3, kMinProduct = 0.03;
    CeilingCut cut;
    if (points.size() < kMinPoints) return cut;
    const std::vector<float> z = coordinate(points, 2);
    const double z_lo = quantile(z, 0.01), z_hi = quantile(z, 0.995);
    if (!(z_hi - z_lo > 0.5)) return cut;
    const double bin = (z_hi - z_lo) / kBins;
    std::vector<std::size_t> hist(kBins, 0);
    for (const float v : z) {
        // z_hi itself (a flat ceiling holds the top percentile) goes into the last bin.
        const double b = std::min(std::floor((v - z_lo) / bin), kBins - 1.0);
        if (b >= 0.0 && v <= z_hi) ++hist[static_cast<std::size_t>(b)];
    }
    // The densest bin of the top 15 % of the range, ties to the higher one.
    const int first = static_cast<int>(std::floor(kBins * (1.0 - kTopFraction)));
    int peak = first;
    for (int b = first; b < kBins; ++b)
        if (hist[static_cast<std::size_t>(b)] >= hist[static_cast<std::size_t>(peak)]) peak = b;
    const int lo_bin = std::max(0, peak - 2), hi_bin = std::min(kBins - 1, peak + 2);
    const double layer_lo = z_lo + lo_bin * bin, layer_hi = z_lo + (hi_bin + 1) * bin;
    cut.layer_z_m = z_lo + (peak + 0.5) * bin;

    // Footprint: xy cells of the whole cloud against those of the layer.
    const double x0 = quantile(coordinate(points, 0), 0.01),
                 x1 = quantile(coordinate(points, 0), 0.99);
    const double y0 = quantile(coordinate(points, 1), 0.01),
                 y1 = quantile(coordinate(points, 1), 0.99);
    const double cell = std::max({(x1 - x0) / kGrid, (y1 - y0) / kGrid, 1e-3});
    std::vector<std::uint8_t> all(kGrid * kGrid, 0), layer(kGrid * kGrid, 0);
    std::size_t in_layer = 0;
    for (const Point3f& p : points) {
        const double cx = std::floor((p.x() - x0) / cell), cy = std::floor((p.y() - y0) / cell);
        if (cx < 0.0 || cy < 0.0 || cx >= kGrid || cy >= kGrid) continue;
        const auto k = static_cast<std::size_t>(cy) * kGrid + static_cast<std::size_t>(cx);
        all[k] = 1;
        if (p.z() >= layer_lo && p.z() <= layer_hi) {
            layer[k] = 1;
            ++in_layer;
        }
    }
    std::size_t n_all = 0, n_layer = 0;
    for (std::size_t k = 0; k < all.size(); ++k) {
        n_all += all[k];
        n_layer += layer[k];
    }
    cut.share = static_cast<double>(in_layer) / static_cast<double>(points.size());
    cut.coverage = n_all > 0 ? static_cast<double>(n_layer) / static_cast<double>(n_all) : 0.0;
    cut.cut_z_m = layer_lo - bin;
    cut.found = cut.layer_z_m > eye_z_m && cut.share >= kMinShare && cut.coverage >= kMinCoverage &&
                cut.share * cut.coverage >= kMinProduct;
    return cut;
}

}  // namespace recur3d
