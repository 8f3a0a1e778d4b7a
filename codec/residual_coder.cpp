// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/residual_coder.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <numbers>
#include <string>

#include "codec/det_math.hpp"
#include "stages/radix_sort.hpp"

namespace recur3d::codec {
namespace {

constexpr double kPi = std::numbers::pi;

using Polar = PolarPoint;

Polar polar_of(const Eigen::Vector3d& p) {
    const double range = std::max(p.norm(), 1e-3);  // as cell_of
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    return {range, std::log(range), std::atan2(p.y(), p.x()), el, std::cos(el), std::sin(el)};
}

// ⌊x⌋ for 0 ≤ x < 2^31 (the angles' cell coordinates: azimuth + π and elevation + π/2 are never
// negative): the truncating conversion, without a library call.
std::int32_t floor_nonnegative(double x) { return static_cast<std::int32_t>(x); }

// std::lround(x) for |x| < 2^31, without a library call: x − trunc(x) is exact, so the halfway
// cases round away from zero as lround does.
std::int32_t round_half_away(double x) {
    auto t = static_cast<std::int32_t>(x);
    const double frac = x - t;
    if (frac >= 0.5) ++t;
    if (frac <= -0.5) --t;
    return t;
}

// The cell of a polar point: the same formulas as cell_of on the same values, so the cells
// equal quantize_scan's.
Cell polar_cell(const Polar& p, const SphericalGrid& g, std::int32_t columns, std::int32_t rows) {
    Cell c;
    c.col = std::clamp(floor_nonnegative((p.azimuth + kPi) / g.azimuth_step_rad), 0, columns - 1);
    c.row = std::clamp(floor_nonnegative((p.elevation + 0.5 * kPi) / g.elevation_step_rad), 0,
                       rows - 1);
    c.k = round_half_away(p.log_range / g.log_range_step);
    return c;
}

// Cells of polar points, unique and sorted, and each point's cell: quantize_scan without the
// trigonometry. Sorted by 64-bit keys (row, column and range bin packed, order-preserving).
QuantizedScan quantize_polar(std::span<const Polar> pts, const SphericalGrid& g) {
    const std::int32_t columns = g.columns(), rows = g.rows();
    std::vector<Cell> cell(pts.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              cell[i] = polar_cell(pts[i], g, columns, rows);
                      });
    // Range bins clamped to ±2^16 (1e-3 m .. beyond 1e6 m), as the packed key always did.
    const auto bin = [](const Cell& c) { return std::clamp(c.k + (1 << 16), 0, (1 << 17) - 1); };
    std::int32_t row_lo = rows, k_lo = 1 << 17, k_hi = 0;
    for (const Cell& c : cell) {
        row_lo = std::min(row_lo, c.row);
        k_lo = std::min(k_lo, bin(c));
        k_hi = std::max(k_hi, bin(c));
    }
    // The order of (row, column, bin) as one number: (row − row_lo)·columns + column, times the
    // bins' span, plus the bin; rows < 2^23, columns < 2^24, bins < 2^17: below 2^64.
    const auto k_span = static_cast<std::uint64_t>(k_hi - k_lo + 1);
    std::vector<std::uint64_t> keys(pts.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const Cell& c = cell[i];
                              const auto pixel = static_cast<std::uint64_t>(c.row - row_lo) *
                                                     static_cast<std::uint64_t>(columns) +
                                                 static_cast<std::uint64_t>(c.col);
                              keys[i] = pixel * k_span + static_cast<std::uint64_t>(bin(c) - k_lo);
                          }
                      });
    const std::vector<std::uint32_t> order = order_by_key(keys);
    QuantizedScan q;
    q.cell_of_point.resize(pts.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        const std::uint32_t j = order[i];
        if (i == 0 || keys[j] != keys[order[i - 1]]) q.cells.push_back(cell[j]);
        q.cell_of_point[j] = static_cast<std::uint32_t>(q.cells.size() - 1);
    }
    return q;
}

// Two doubles, and two counts, in one vector register (SSE2, NEON): GCC's and Clang's vector
// extensions, whose operations are the scalar IEEE ones lane by lane (with -ffp-contract=off),
// so two points at a time give the bits of one at a time. A comparison gives −1 where it holds.
using Pair = double __attribute__((vector_size(16)));
using Lanes = std::int64_t __attribute__((vector_size(16)));

constexpr double kTwo52 = 4503599627370496.0;  // x + 2^52 − 2^52 rounds x ∈ [0, 2^52) to even

Pair select(Lanes where, Pair a, Pair b) {
    return reinterpret_cast<Pair>((reinterpret_cast<Lanes>(a) & where) |
                                  (reinterpret_cast<Lanes>(b) & ~where));
}

// round_even of both lanes.
Pair round_even(Pair x) {
    const Lanes sign = {std::numeric_limits<std::int64_t>::min(),
                        std::numeric_limits<std::int64_t>::min()};
    const Pair a = reinterpret_cast<Pair>(reinterpret_cast<Lanes>(x) & ~sign);
    const Pair rounded = reinterpret_cast<Pair>(reinterpret_cast<Lanes>((a + kTwo52) - kTwo52) |
                                                (reinterpret_cast<Lanes>(x) & sign));
    return select(a < kTwo52, rounded, x);
}

// std::clamp(floor_nonnegative(x), 0, last) for x < 2^31, as doubles: x rounded to an integer
// and stepped down where that rounded up is ⌊x⌋ (the truncation for x ≥ 0; below 0 both give 0
// after the clamp).
Pair floor_clamped(Pair x, Pair last) {
    Pair t = (x + kTwo52) - kTwo52;
    t = select(t > x, t - 1.0, t);
    t = select(t < 0.0, Pair{0.0, 0.0}, t);
    return select(t > last, last, t);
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

// d² = (r − r̂)² + 2·r·r̂·(1 − cos γ), with 1 − cos γ from the small angle differences (series to
// the fourth order: the steps are below 0.03 rad) and r̂ = r·e^δ, δ = k·Δρ − ln r. The range
// terms depend on the range step only and the angular gap on the angular step only, so one pass
// over the points computes each once, two points at a time (Pair).
std::vector<std::size_t> inliers_per_step(std::span<const PolarPoint> pts,
                                          std::span<const double> sigmas,
                                          double alpha_rad,
                                          std::span<const double> angle_factors,
                                          std::span<const double> range_factors) {
    struct Angular {
        double az_step, el_step;
        std::int32_t columns, rows;
    };
    std::vector<Angular> grids;
    for (double f : angle_factors) {
        const SphericalGrid g = make_grid(alpha_rad, f, 1.0);
        grids.push_back({g.azimuth_step_rad, g.elevation_step_rad, g.columns(), g.rows()});
    }
    std::vector<double> steps;
    for (double f : range_factors) steps.push_back(f * std::tan(0.5 * alpha_rad));
    const std::size_t na = grids.size(), ns = steps.size();
    const auto one_minus_cos = [](Pair x) {
        const Pair x2 = x * x;
        return x2 * (0.5 - x2 / 24.0);
    };
    using Counts = std::vector<Lanes>;
    const Counts lane_counts = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, pts.size(), 2048), Counts(na * ns, Lanes{}),
        [&](const tbb::blocked_range<std::size_t>& r, Counts acc) {
            // A block of points in pairs, field by field; a missing last point never counts.
            constexpr std::size_t kPairs = 32;
            Pair range[kPairs], log_range[kPairs], az[kPairs], el[kPairs], cos_el[kPairs],
                sin_el[kPairs], s2[kPairs], gap[kPairs];
            std::vector<Pair> dr2(ns * kPairs), scale(ns * kPairs);
            for (std::size_t b = r.begin(); b < r.end(); b += 2 * kPairs) {
                const std::size_t n = std::min(r.end() - b, 2 * kPairs), pairs = (n + 1) / 2;
                for (std::size_t j = 0; j < pairs; ++j)
                    for (std::size_t l = 0; l < 2; ++l) {
                        const std::size_t i = b + 2 * j + l;
                        const bool real = i < b + n;
                        const Polar p = real ? pts[i] : Polar{1.0, 0.0, 0.0, 0.0, 1.0, 0.0};
                        range[j][l] = p.range;
                        log_range[j][l] = p.log_range;
                        az[j][l] = p.azimuth;
                        el[j][l] = p.elevation;
                        cos_el[j][l] = p.cos_elevation;
                        sin_el[j][l] = p.sin_elevation;
                        s2[j][l] =
                            real ? sigmas[i] * sigmas[i] : -std::numeric_limits<double>::infinity();
                    }
                for (std::size_t s = 0; s < ns; ++s) {
                    const Pair step = {steps[s], steps[s]};
                    for (std::size_t j = 0; j < pairs; ++j) {
                        const Pair delta = round_even(log_range[j] / step) * step - log_range[j];
                        const Pair ratio =
                            1.0 + delta * (1.0 + delta * (0.5 + delta / 6.0));  // e^δ
                        const Pair dr = range[j] * (ratio - 1.0);
                        dr2[s * kPairs + j] = dr * dr;
                        scale[s * kPairs + j] = 2.0 * range[j] * range[j] * ratio;
                    }
                }
                for (std::size_t a = 0; a < na; ++a) {
                    const Angular& g = grids[a];
                    const Pair az_step = {g.az_step, g.az_step}, el_step = {g.el_step, g.el_step};
                    const Pair last_col = {g.columns - 1.0, g.columns - 1.0};
                    const Pair last_row = {g.rows - 1.0, g.rows - 1.0};
                    for (std::size_t j = 0; j < pairs; ++j) {
                        const Pair col = floor_clamped((az[j] + kPi) / az_step, last_col);
                        const Pair row = floor_clamped((el[j] + 0.5 * kPi) / el_step, last_row);
                        const Pair d_az = az[j] - (-kPi + (col + 0.5) * az_step);
                        const Pair d_el = el[j] - (-0.5 * kPi + (row + 0.5) * el_step);
                        // cos(el_c) = cos(el − Δel) = cos el·cos Δel + sin el·sin Δel
                        //           ≈ cos el + sin el·Δel
                        const Pair cos_el_c =
                            cos_el[j] * (1.0 - 0.5 * d_el * d_el) + sin_el[j] * d_el;
                        gap[j] = one_minus_cos(d_el) + cos_el[j] * cos_el_c * one_minus_cos(d_az);
                    }
                    for (std::size_t s = 0; s < ns; ++s) {
                        const Pair* d = dr2.data() + s * kPairs;
                        const Pair* sc = scale.data() + s * kPairs;
                        Lanes c = {};
                        for (std::size_t j = 0; j < pairs; ++j)  // a lane that holds is −1
                            c -= d[j] + sc[j] * gap[j] <= s2[j];
                        acc[a * ns + s] += c;
                    }
                }
            }
            return acc;
        },
        [](Counts a, const Counts& b) {
            for (std::size_t k = 0; k < a.size(); ++k) a[k] += b[k];
            return a;
        });
    std::vector<std::size_t> counts(na * ns);
    for (std::size_t k = 0; k < counts.size(); ++k)
        counts[k] = static_cast<std::size_t>(lane_counts[k][0] + lane_counts[k][1]);
    return counts;
}

ResidualScan encode_residual(const PointCloud& world_points,
                             std::span<const std::uint8_t> covered,
                             std::span<const double> sigmas,
                             const Eigen::Isometry3d& T_world_sensor,
                             double alpha_rad,
                             const ResidualConfig& config,
                             ResidualReport* report,
                             PointCloud* decoded,
                             double give_up_bits,
                             ResidualReuse* reuse,
                             const std::function<void(double)>& on_priced) {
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
        if (decoded != nullptr) decoded->clear();
        return out;
    }

    const auto& af = config.angle_factors;
    const auto& rf = config.range_factors;
    // The angular steps' places in the reused counts, if `reuse` was made for this scan.
    std::vector<std::size_t> reused_step;
    if (reuse != nullptr && reuse->points == world_points.data() &&
        reuse->size == world_points.size() && reuse->sigmas == sigmas.data() &&
        reuse->T_world_sensor == T_world_sensor.matrix() && reuse->alpha_rad == alpha_rad &&
        reuse->range_factors == rf) {
        for (const double f : af) {
            const auto it = std::find(reuse->angle_factors.begin(), reuse->angle_factors.end(), f);
            if (it == reuse->angle_factors.end()) break;
            reused_step.push_back(static_cast<std::size_t>(it - reuse->angle_factors.begin()));
        }
        if (reused_step.size() != af.size()) reused_step.clear();
    }
    std::vector<Polar> polar;
    std::vector<std::size_t> counts;
    if (!reused_step.empty()) {
        // The whole scan's counts less the covered points' own: the uncovered points' counts.
        std::vector<Polar> covered_polar;
        std::vector<double> covered_sigma;
        polar.reserve(todo.size());
        for (std::size_t i = 0; i < world_points.size(); ++i) {
            if (covered[i]) {
                covered_polar.push_back(reuse->polar[i]);
                covered_sigma.push_back(sigmas[i]);
            } else {
                polar.push_back(reuse->polar[i]);
            }
        }
        counts = inliers_per_step(covered_polar, covered_sigma, alpha_rad, af, rf);
        for (std::size_t a = 0; a < af.size(); ++a)
            for (std::size_t s = 0; s < rf.size(); ++s)
                counts[a * rf.size() + s] =
                    reuse->counts[reused_step[a] * rf.size() + s] - counts[a * rf.size() + s];
    } else {
        const Eigen::Isometry3d T_sensor_world = T_world_sensor.inverse();
        polar.resize(todo.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo.size(), 4096),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                  polar[i] = polar_of(T_sensor_world * todo[i].cast<double>());
                          });
        counts = inliers_per_step(polar, todo_sigma, alpha_rad, af, rf);
        if (reuse != nullptr && rep.already_covered == 0) {
            *reuse = {world_points.data(),
                      world_points.size(),
                      sigmas.data(),
                      T_world_sensor.matrix(),
                      alpha_rad,
                      af,
                      rf,
                      polar,
                      counts};
        }
    }

    // For each angular step the coarsest range step that meets the target, then the cheapest of
    // those by the coder's own price.
    struct Option {
        std::size_t range_index = 0;
        bool meets = false;
        double bits = 0.0;
    };
    std::vector<Option> options(af.size());
    std::vector<std::size_t> meeting;  // the steps that meet the target, coarsest first
    for (std::size_t a = af.size(); a-- > 0;) {
        Option& o = options[a];
        for (std::size_t s = 0; s < rf.size(); ++s)
            if (rep.already_covered + counts[a * rf.size() + s] >= needed) {
                o.range_index = s;
                o.meets = true;
            }
        if (o.meets) meeting.push_back(a);
    }
    // The cheapest step (least bits, then the lowest index, so the choice does not depend on
    // the order the steps finish in) and its quantisation, kept for the exact count below; the
    // others are dropped as soon as they are beaten (at most one more alive than the pricing
    // needs). A count stops once it passes the least full price so far (or give_up_bits): it
    // can then be neither the cheapest nor tied with it. Steps are taken in the order of
    // `meeting` by as many workers as run at once: the coarser grids, cheaper to count and
    // often the cheapest, set the bound early.
    std::mutex best_mutex;
    std::size_t best = af.size();
    QuantizedScan best_q;
    std::atomic<double> bound{give_up_bits};
    std::atomic<std::size_t> next_step{0};
    const auto workers = std::min<std::size_t>(
        meeting.size(), static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
    tbb::parallel_for(std::size_t{0}, workers, [&](std::size_t) {
        for (std::size_t m; (m = next_step.fetch_add(1)) < meeting.size();) {
            const std::size_t a = meeting[m];
            Option& o = options[a];
            const SphericalGrid g = make_grid(alpha_rad, af[a], rf[o.range_index]);
            QuantizedScan q = quantize_polar(polar, g);
            o.bits = cells_cost_bits(q.cells, g, bound);
            const std::lock_guard lock(best_mutex);
            if (o.bits <= bound.load()) bound.store(o.bits);  // a full count: a new bound
            if (best == af.size() || o.bits < options[best].bits ||
                (o.bits == options[best].bits && a < best)) {
                best = a;
                best_q = std::move(q);
            }
        }
    });

    if (best != af.size()) {
        if (options[best].bits >= give_up_bits) {
            // Every price reached the bound (a count may have stopped there): that bound is
            // all the report says.
            rep.price_bits = give_up_bits;
            rep.given_up = true;
            if (report != nullptr) *report = rep;
            if (decoded != nullptr) decoded->clear();
            return out;
        }
        rep.price_bits = options[best].bits;
        if (on_priced) on_priced(rep.price_bits);
    }

    // The exact count on the decoded positions decides; a borderline estimate steps finer.
    std::size_t a = best == af.size() ? 0 : best;
    std::size_t s = best == af.size() ? 0 : options[best].range_index;
    QuantizedScan q;
    PointCloud positions;
    std::size_t inliers = 0;
    while (true) {
        out.grid = make_grid(alpha_rad, af[a], rf[s]);
        if (a == best && s == options[best].range_index)
            q = std::move(best_q);  // priced above
        else
            q = quantize_polar(polar, out.grid);
        positions = cell_positions(q.cells, T_world_sensor, out.grid);
        inliers = tbb::parallel_reduce(
            tbb::blocked_range<std::size_t>(0, todo.size(), 4096), std::size_t{0},
            [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
                for (std::size_t i = r.begin(); i != r.end(); ++i)
                    if ((positions[q.cell_of_point[i]] - todo[i]).cast<double>().norm() <=
                        todo_sigma[i])
                        ++n;
                return n;
            },
            std::plus<>());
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
    if (decoded != nullptr) *decoded = std::move(positions);  // decode_residual's points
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
