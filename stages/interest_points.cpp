// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/interest_points.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace recur3d {

std::vector<float> interest_responses(const RangeImage& image,
                                      double delta_m,
                                      const InterestPointConfig& config,
                                      std::size_t point_count) {
    std::vector<float> response(point_count, 0.0F);
    const double half_delta = 0.5 * delta_m;
    const int max_px = config.max_kernel_px;
    const int max_half_cols = (image.width() - 1) / 2;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, image.height()), [&](const tbb::blocked_range<int>& rows) {
            std::vector<double> wh_out, wh_in, wv_out, wv_in;
            for (int row = rows.begin(); row != rows.end(); ++row) {
                for (int col = 0; col < image.width(); ++col) {
                    const std::uint32_t centre = image.point(row, col);
                    if (centre == RangeImage::kNoPoint) continue;
                    const double r0 = image.range(row, col);
                    // Kernel radius in pixels: what δ/2 spans at this range (at least one pixel).
                    const double theta = std::atan2(half_delta, r0);
                    const double rh = std::max(1.0, theta / image.alpha_h_rad());
                    const double rv = std::max(1.0, theta / image.alpha_v_rad());
                    const int stride =
                        std::max(1, static_cast<int>(
                                        std::ceil(std::max(rh, rv) / static_cast<double>(max_px))));
                    const int nh = std::min(static_cast<int>(rh) / stride, max_half_cols / stride);
                    const int nv = static_cast<int>(rv) / stride;
                    // Separable Gaussians: σ = half the kernel radius (outer), σ/2 (inner); DoG ∝
                    // LoG.
                    auto fill = [](std::vector<double>& w, int n, int step, double sigma) {
                        w.resize(static_cast<std::size_t>(n) + 1);
                        for (int k = 0; k <= n; ++k) {
                            const double x = static_cast<double>(k * step) / sigma;
                            w[static_cast<std::size_t>(k)] = std::exp(-0.5 * x * x);
                        }
                    };
                    fill(wh_out, nh, stride, 0.5 * rh);
                    fill(wh_in, nh, stride, 0.25 * rh);
                    fill(wv_out, nv, stride, 0.5 * rv);
                    fill(wv_in, nv, stride, 0.25 * rv);
                    double sum_out = 0.0, w_out = 0.0, sum_in = 0.0, w_in = 0.0;
                    for (int dr = -nv; dr <= nv; ++dr) {
                        const int r = row + dr * stride;
                        if (!image.valid_row(r)) continue;
                        const auto adr = static_cast<std::size_t>(std::abs(dr));
                        const double vo = wv_out[adr];
                        const double vi = wv_in[adr];
                        for (int dc = -nh; dc <= nh; ++dc) {
                            const int c = col + dc * stride;
                            if (image.point(r, c) == RangeImage::kNoPoint) continue;
                            const double d = std::clamp(static_cast<double>(image.range(r, c)) - r0,
                                                        -half_delta, half_delta);
                            const auto adc = static_cast<std::size_t>(std::abs(dc));
                            const double wo = vo * wh_out[adc];
                            const double wi = vi * wh_in[adc];
                            sum_out += wo * d;
                            w_out += wo;
                            sum_in += wi * d;
                            w_in += wi;
                        }
                    }
                    // w_in >= 1 (the centre pixel itself), so both means are defined.
                    const double dog = sum_out / w_out - sum_in / w_in;
                    response[centre] = static_cast<float>(std::clamp(dog / half_delta, -1.0, 1.0));
                }
            }
        });
    return response;
}

InterestPoints detect_interest_points(const Scan& scan,
                                      const RangeImage& image,
                                      const RadiusIndex& tree,
                                      double delta_m,
                                      const InterestPointConfig& config) {
    if (!config.enabled || scan.points.empty()) return {};
    return select_interest_points(scan,
                                  interest_responses(image, delta_m, config, scan.points.size()),
                                  tree, delta_m, config);
}

InterestPoints select_interest_points(const Scan& scan,
                                      std::span<const float> response,
                                      const RadiusIndex& tree,
                                      double delta_m,
                                      const InterestPointConfig& config) {
    InterestPoints out;
    if (!config.enabled || scan.points.empty()) return out;
    if (response.size() != scan.points.size())
        throw std::invalid_argument("select_interest_points: one response per point expected");
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t i = 0; i < response.size(); ++i)
        if (std::abs(response[i]) >= config.threshold && response[i] != 0.0F)
            candidates.push_back(i);
    out.candidates = candidates.size();

    // A candidate is kept if it is the strongest within δ/2 (ties by index); every decision reads
    // only the strengths, so the slots can be filled in any order.
    std::vector<std::uint8_t> keep(candidates.size(), 0);
    const auto radius = static_cast<float>(0.5 * delta_m);
    // What suppression compares: |response|, or its Gaussian mean over the candidate's 3-D
    // neighbourhood. The pixel's own response jumps with where the beams happen to hit (the
    // kernel spans two or three pixels at δ/2), so along an edge its maximum lands anywhere;
    // the mean over a metric ball changes smoothly as the samples shift, and peaks where the
    // structure does (at corners and ends of edges).
    std::vector<float> strength(response.size());
    for (std::size_t i = 0; i < response.size(); ++i) strength[i] = std::abs(response[i]);
    if (config.smooth_radius_factor > 0.0) {
        std::vector<float> smooth(response.size(), 0.0F);  // non-candidates never win
        const double rho = config.smooth_radius_factor * delta_m;
        const double inv_two_sigma2 = 1.0 / (0.5 * rho * rho);  // σ = ρ/2
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, candidates.size(), 64),
            [&](const tbb::blocked_range<std::size_t>& range) {
                std::vector<Neighbor> hits;
                for (std::size_t k = range.begin(); k != range.end(); ++k) {
                    const std::uint32_t i = candidates[k];
                    const float sign = response[i] > 0.0F ? 1.0F : -1.0F;
                    tree.radius_search(scan.points[i], static_cast<float>(rho), hits);
                    double sum = 0.0, weight = 0.0;
                    for (const Neighbor& h : hits) {
                        const double w =
                            std::exp(-static_cast<double>(h.squared_dist) * inv_two_sigma2);
                        // Only the candidate's sign counts: a ridge next to a valley is no peak.
                        sum += w * static_cast<double>(std::max(0.0F, sign * response[h.index]));
                        weight += w;
                    }
                    smooth[i] = static_cast<float>(sum / weight);  // i is among its hits
                }
            });
        strength = std::move(smooth);
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          std::vector<Neighbor> hits;
                          for (std::size_t k = range.begin(); k != range.end(); ++k) {
                              const std::uint32_t i = candidates[k];
                              const float a = strength[i];
                              // Whether any neighbour is stronger: the order does not matter.
                              tree.radius_search_unsorted(scan.points[i], radius, hits);
                              bool best = true;
                              for (const Neighbor& h : hits) {
                                  const float b = strength[h.index];
                                  if (b > a || (b == a && h.index < i)) {
                                      best = false;
                                      break;
                                  }
                              }
                              keep[k] = best ? 1 : 0;
                          }
                      });
    for (std::size_t k = 0; k < candidates.size(); ++k) {
        if (!keep[k]) continue;
        out.points.push_back(candidates[k]);
        out.responses.push_back(response[candidates[k]]);
    }
    return out;
}

}  // namespace recur3d
