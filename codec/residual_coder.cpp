// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/residual_coder.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace recur3d::codec {
namespace {

constexpr double kPi = std::numbers::pi;

// A point in the sensor frame as cell_of sees it: range (at least 1 mm), its logarithm, azimuth
// and elevation, and the elevation's sine and cosine for the error estimate.
struct Polar {
    double range;
    double log_range;
    double azimuth;
    double elevation;
    double cos_elevation;
    double sin_elevation;
};

Polar polar_of(const Eigen::Vector3d& p) {
    const double range = std::max(p.norm(), 1e-3);  // as cell_of
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    return {range, std::log(range), std::atan2(p.y(), p.x()), el, std::cos(el), std::sin(el)};
}

// The cell of a polar point: the same formulas as cell_of on the same values, so the cells
// equal quantize_scan's.
Cell polar_cell(const Polar& p, const SphericalGrid& g, std::int32_t columns, std::int32_t rows) {
    Cell c;
    c.col =
        std::clamp(static_cast<std::int32_t>(std::floor((p.azimuth + kPi) / g.azimuth_step_rad)), 0,
                   columns - 1);
    c.row = std::clamp(
        static_cast<std::int32_t>(std::floor((p.elevation + 0.5 * kPi) / g.elevation_step_rad)), 0,
        rows - 1);
    c.k = static_cast<std::int32_t>(std::lround(p.log_range / g.log_range_step));
    return c;
}

// Cells of polar points, unique and sorted, and each point's cell: quantize_scan without the
// trigonometry. Sorting 64-bit keys (row, column and range bin packed, order-preserving).
QuantizedScan quantize_polar(std::span<const Polar> pts, const SphericalGrid& g) {
    const std::int32_t columns = g.columns(), rows = g.rows();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(pts.size());
    std::vector<Cell> cell(pts.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const Cell c = polar_cell(pts[i], g, columns, rows);
                              cell[i] = c;
                              // rows < 2^23, columns < 2^24, k in ±2^16 (1e-3 m .. beyond 1e6 m)
                              const auto k = static_cast<std::uint64_t>(
                                  std::clamp(c.k + (1 << 16), 0, (1 << 17) - 1));
                              keys[i] = {(static_cast<std::uint64_t>(c.row) << 41) |
                                             (static_cast<std::uint64_t>(c.col) << 17) | k,
                                         static_cast<std::uint32_t>(i)};
                          }
                      });
    tbb::parallel_sort(keys.begin(), keys.end());
    QuantizedScan q;
    q.cell_of_point.resize(pts.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (i == 0 || keys[i].first != keys[i - 1].first) q.cells.push_back(cell[keys[i].second]);
        q.cell_of_point[keys[i].second] = static_cast<std::uint32_t>(q.cells.size() - 1);
    }
    return q;
}

// Points within σ_i of their own cell's centre for each range step of `range_factors`, on the
// angular grid of `angle_factor`. The distance from the angles to the pixel centre and the two
// ranges, d² = (r − r̂)² + 2·r·r̂·(1 − cos γ), with 1 − cos γ from the small angle differences
// (series to the fourth order: the steps are below 0.03 rad) and r̂ = r·e^δ, δ = k·Δρ − ln r:
// an estimate for choosing the steps (the exact decoded positions decide after). Integer
// counts: the same whatever the thread count.
std::vector<std::size_t> inliers_per_range_step(std::span<const Polar> pts,
                                                std::span<const double> sigmas,
                                                double alpha_rad,
                                                double angle_factor,
                                                std::span<const double> range_factors) {
    const SphericalGrid g = make_grid(alpha_rad, angle_factor, 1.0);
    const std::int32_t columns = g.columns(), rows = g.rows();
    std::vector<double> steps;
    for (double f : range_factors) steps.push_back(f * std::tan(0.5 * alpha_rad));
    const auto one_minus_cos = [](double x) {
        const double x2 = x * x;
        return x2 * (0.5 - x2 / 24.0);
    };
    using Counts = std::vector<std::size_t>;
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, pts.size(), 2048), Counts(steps.size(), 0),
        [&](const tbb::blocked_range<std::size_t>& r, Counts acc) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const Polar& p = pts[i];
                const Cell c = polar_cell(p, g, columns, rows);
                const double d_az = p.azimuth - (-kPi + (c.col + 0.5) * g.azimuth_step_rad);
                const double d_el =
                    p.elevation - (-0.5 * kPi + (c.row + 0.5) * g.elevation_step_rad);
                // cos(el_c) = cos(el − Δel) = cos el·cos Δel + sin el·sin Δel ≈ cos el + sin el·Δel
                const double cos_el_c =
                    p.cos_elevation * (1.0 - 0.5 * d_el * d_el) + p.sin_elevation * d_el;
                const double gap =
                    one_minus_cos(d_el) + p.cos_elevation * cos_el_c * one_minus_cos(d_az);
                const double s2 = sigmas[i] * sigmas[i];
                for (std::size_t s = 0; s < steps.size(); ++s) {
                    const double delta =
                        std::nearbyint(p.log_range / steps[s]) * steps[s] - p.log_range;
                    const double ratio = 1.0 + delta * (1.0 + delta * (0.5 + delta / 6.0));  // e^δ
                    const double dr = p.range * (ratio - 1.0);
                    const double d2 = dr * dr + 2.0 * p.range * p.range * ratio * gap;
                    if (d2 <= s2) ++acc[s];
                }
            }
            return acc;
        },
        [](Counts a, const Counts& b) {
            for (std::size_t s = 0; s < a.size(); ++s) a[s] += b[s];
            return a;
        });
}

// Bands of whole rows with at least `band_cells` cells each (the last may have fewer).
std::vector<std::pair<std::size_t, std::size_t>> band_ranges(std::span<const Cell> cells,
                                                             std::size_t band_cells) {
    std::vector<std::pair<std::size_t, std::size_t>> bands;
    std::size_t begin = 0;
    while (begin < cells.size()) {
        std::size_t end = std::min(cells.size(), begin + band_cells);
        while (end < cells.size() && cells[end].row == cells[end - 1].row) ++end;
        bands.emplace_back(begin, end);
        begin = end;
    }
    return bands;
}

}  // namespace

ResidualScan encode_residual(const PointCloud& world_points,
                             std::span<const std::uint8_t> covered,
                             std::span<const double> sigmas,
                             const Eigen::Isometry3d& T_world_sensor,
                             double alpha_rad,
                             const ResidualConfig& config,
                             ResidualReport* report) {
    if (covered.size() != world_points.size() || sigmas.size() != world_points.size())
        throw std::invalid_argument("encode_residual: covered and sigmas must match the points");
    ResidualReport rep;
    rep.points = world_points.size();
    PointCloud todo;
    std::vector<double> todo_sigma;
    for (std::size_t i = 0; i < world_points.size(); ++i) {
        if (covered[i]) {
            ++rep.already_covered;
        } else {
            todo.push_back(world_points[i]);
            todo_sigma.push_back(sigmas[i]);
        }
    }
    rep.coded_points = todo.size();
    const auto needed = static_cast<std::size_t>(
        std::ceil(config.target_inliers * static_cast<double>(world_points.size()) - 1e-9));
    ResidualScan out;
    if (todo.empty()) {
        rep.inliers = rep.already_covered;
        rep.target_met = rep.inliers >= needed;
        if (report != nullptr) *report = rep;
        return out;
    }

    const Eigen::Isometry3d T_sensor_world = T_world_sensor.inverse();
    std::vector<Polar> polar(todo.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              polar[i] = polar_of(T_sensor_world * todo[i].cast<double>());
                          }
                      });

    // For each angular step the coarsest range step that meets the target, then the cheapest of
    // those by the coder's own price.
    const auto& af = config.angle_factors;
    const auto& rf = config.range_factors;
    struct Option {
        std::size_t range_index = 0;
        bool meets = false;
        double bits = 0.0;
    };
    std::vector<Option> options(af.size());
    tbb::parallel_for(std::size_t{0}, af.size(), [&](std::size_t a) {
        const auto counts = inliers_per_range_step(polar, todo_sigma, alpha_rad, af[a], rf);
        Option& o = options[a];
        for (std::size_t s = 0; s < rf.size(); ++s)
            if (rep.already_covered + counts[s] >= needed) {
                o.range_index = s;
                o.meets = true;
            }
        if (!o.meets) return;
        const SphericalGrid g = make_grid(alpha_rad, af[a], rf[o.range_index]);
        o.bits = cells_cost_bits(quantize_polar(polar, g).cells, g);
    });
    std::size_t best = af.size();
    for (std::size_t a = 0; a < af.size(); ++a)
        if (options[a].meets && (best == af.size() || options[a].bits < options[best].bits))
            best = a;

    // The exact count on the decoded positions decides; a borderline estimate steps finer.
    std::size_t a = best == af.size() ? 0 : best;
    std::size_t s = best == af.size() ? 0 : options[best].range_index;
    QuantizedScan q;
    std::size_t inliers = 0;
    while (true) {
        out.grid = make_grid(alpha_rad, af[a], rf[s]);
        q = quantize_polar(polar, out.grid);
        const PointCloud decoded = cell_positions(q.cells, T_world_sensor, out.grid);
        inliers = 0;
        for (std::size_t i = 0; i < todo.size(); ++i)
            if ((decoded[q.cell_of_point[i]] - todo[i]).cast<double>().norm() <= todo_sigma[i])
                ++inliers;
        if (rep.already_covered + inliers >= needed || s == 0) break;
        --s;
    }
    rep.inliers = rep.already_covered + inliers;
    rep.target_met = rep.inliers >= needed;
    rep.angle_factor = af[a];
    rep.range_factor = rf[s];

    const auto ranges = band_ranges(q.cells, config.band_cells);
    out.bands.resize(ranges.size());
    tbb::parallel_for(std::size_t{0}, ranges.size(), [&](std::size_t b) {
        const auto [begin, end] = ranges[b];
        const std::span<const Cell> cells(q.cells.data() + begin, end - begin);
        out.bands[b].cells = static_cast<std::uint32_t>(cells.size());
        out.bands[b].bytes = encode_cells(cells, out.grid);
    });
    if (report != nullptr) *report = rep;
    return out;
}

PointCloud decode_residual(const ResidualScan& scan, const Eigen::Isometry3d& T_world_sensor) {
    std::vector<std::vector<Cell>> cells(scan.bands.size());
    tbb::parallel_for(std::size_t{0}, scan.bands.size(), [&](std::size_t b) {
        try {
            cells[b] = decode_cells(scan.bands[b].bytes, scan.grid, scan.bands[b].cells);
        } catch (const std::runtime_error& e) {
            throw std::runtime_error("band " + std::to_string(b) + ": " + e.what());
        }
    });
    std::vector<Cell> all;
    all.reserve(scan.cells());
    for (const auto& c : cells) all.insert(all.end(), c.begin(), c.end());
    return cell_positions(all, T_world_sensor, scan.grid);
}

}  // namespace recur3d::codec
