// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/alpha_estimation.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "stages/knn.hpp"  // Neighbor
#include "stages/radix_sort.hpp"

namespace recur3d {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Neighbours in (almost) the same direction are repeated beams, not the grid: the PCL room
// scanner sweeps every azimuth twice, and multiple returns share a beam. 1e-5 rad is far
// below any real scanner's step (a terrestrial scanner's 0.001° is 1.7e-5 rad).
constexpr double kSameDirectionRad = 1e-5;
constexpr std::size_t kNeighbours = 32;
constexpr std::size_t kMinSteps = 5;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Pole {
    Eigen::Vector3d axis, b1, b2;
    bool horizontal;  // the scanner tilts about a horizontal axis (pitching 2D laser)
};

// A point's coordinates about a pole: along the axis (sine of the latitude), and in the
// equator's plane.
struct PoleCoords {
    double a, x, y, h;  // h = √(x² + y²), the cosine of the latitude
};

PoleCoords pole_coords(const Pole& pole, const Eigen::Vector3d& u) {
    const double x = u.dot(pole.b1), y = u.dot(pole.b2);
    return {u.dot(pole.axis), x, y, std::sqrt(x * x + y * y)};
}

// atan2(num, den): a series where the angle is small (|num| ≤ den / 8: the error is below
// 1e-8 of the angle), the library call elsewhere. Neighbours' steps are small angles, and
// the series keeps the settings check from spending most of its time in atan2.
double small_atan2(double num, double den) {
    if (den > 0.0 && 8.0 * std::abs(num) <= den) {
        const double t = num / den, t2 = t * t;
        return t * (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 / 9.0))));
    }
    return std::atan2(num, den);
}

double median_of(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

// The k nearest directions of a query, exactly, from a uniform grid over the unit directions
// (cells of edge h in [−1, 1]³, sorted by key): a kd-tree over every direction cost more to
// build than the settings check's queries cost to answer. A query looks at the
// cells within r of its own and widens r until the k-th nearest lies within r·h, the least
// distance of any point outside those cells.
class DirectionGrid {
public:
    DirectionGrid(const PointCloud& unit, std::size_t k) : unit_(unit) {
        // Cells of about k/8 points where the directions lie, so that the k nearest are mostly
        // within two cells: the edge from the share of the cells at a first guess that every
        // 8th direction occupies (a scan covers a band of the sphere, not all of it).
        const std::size_t n = unit.size();
        const double guess = 8.0 * std::sqrt(4.0 * kPi / static_cast<double>(n));
        std::vector<std::uint64_t> sub;
        const std::int64_t guess_lim = limit(guess);
        for (std::size_t i = 0; i < n; i += 8) sub.push_back(key_of(unit[i], guess, guess_lim));
        std::sort(sub.begin(), sub.end());
        const auto occupied =
            static_cast<double>(std::unique(sub.begin(), sub.end()) - sub.begin());
        const double per_cell = static_cast<double>(n) / occupied;  // at the edge `guess`
        // At least 1e-5 (about 2″): the dense keys below stay far below 2^64.
        build(std::max(guess * std::sqrt(static_cast<double>(k) / 8.0 / per_cell), 1e-5));
    }

    /// The k nearest of unit[q] (itself included), sorted by (squared distance, index).
    void knn(std::size_t q, std::size_t k, std::vector<Neighbor>& out) const {
        const Point3f& p = unit_[q];
        const std::int64_t cx = coord(p.x(), h_), cy = coord(p.y(), h_), cz = coord(p.z(), h_);
        const std::size_t want = std::min(k, unit_.size());
        // The `want` nearest of `out`, unsorted but with the farthest of them last.
        const auto keep_nearest = [&] {
            const auto kth = out.begin() + static_cast<std::ptrdiff_t>(want) - 1;
            std::nth_element(out.begin(), kth, out.end(), nearer);
            out.resize(want);
        };
        for (std::int64_t r = 2;; r *= 2) {
            out.clear();
            if (static_cast<std::size_t>((2 * r + 1) * (2 * r + 1)) > cells_.size()) {
                // A query far from the others (a stray direction): every point, once.
                for (std::size_t j = 0; j < sorted_.size(); ++j)
                    out.push_back({order_[j], (sorted_[j] - p).squaredNorm()});
                keep_nearest();
                std::sort(out.begin(), out.end(), nearer);
                return;
            }
            // Only the grid's columns (x, y): beyond them the clamped keys would repeat one.
            for (std::int64_t x = std::max(cx - r, -lim_); x <= std::min(cx + r, lim_); ++x)
                for (std::int64_t y = std::max(cy - r, -lim_); y <= std::min(cy + r, lim_); ++y) {
                    // One run of keys per (x, y): z is the key's lowest field.
                    const std::uint64_t lo = pack(x, y, cz - r), hi = pack(x, y, cz + r);
                    auto it = std::lower_bound(cells_.begin(), cells_.end(), lo);
                    for (; it != cells_.end() && *it <= hi; ++it) {
                        const auto c = static_cast<std::size_t>(it - cells_.begin());
                        for (std::uint32_t j = start_[c]; j != start_[c + 1]; ++j)
                            out.push_back({order_[j], (sorted_[j] - p).squaredNorm()});
                    }
                }
            const double reach = static_cast<double>(r) * h_;
            const bool everything = reach > 2.0;  // every direction is within 2 of every other
            if (out.size() >= want) {
                keep_nearest();
                if (static_cast<double>(out.back().squared_dist) <= reach * reach || everything) {
                    std::sort(out.begin(), out.end(), nearer);
                    return;
                }
            } else if (everything) {
                std::sort(out.begin(), out.end(), nearer);
                return;
            }
        }
    }

private:
    static std::int64_t coord(float v, double h) {
        return static_cast<std::int64_t>(std::floor(v / h));
    }
    // Cells packed densely, (x, y, z) in lexicographic order, z lowest: coordinates clamp to
    // the grid's few cells (|c| ≤ 1/h + 2), nothing lies beyond.
    static std::int64_t limit(double h) {
        return static_cast<std::int64_t>(std::ceil(1.0 / h)) + 2;
    }
    static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t lim) {
        const auto side = static_cast<std::uint64_t>(2 * lim + 1);
        const auto at = [lim](std::int64_t c) {
            return static_cast<std::uint64_t>(std::clamp(c, -lim, lim) + lim);
        };
        return (at(x) * side + at(y)) * side + at(z);
    }
    std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) const {
        return pack(x, y, z, lim_);
    }
    static std::uint64_t key_of(const Point3f& u, double h, std::int64_t lim) {
        return pack(coord(u.x(), h), coord(u.y(), h), coord(u.z(), h), lim);
    }

    void build(double h) {
        h_ = h;
        lim_ = limit(h);
        const std::size_t n = unit_.size();
        std::vector<std::uint64_t> key(n);
        for (std::size_t i = 0; i < n; ++i) key[i] = key_of(unit_[i], h_, lim_);
        order_ = order_by_key(key);
        sorted_.resize(n);
        for (std::size_t j = 0; j < n; ++j) {
            const std::uint64_t kj = key[order_[j]];
            sorted_[j] = unit_[order_[j]];
            if (j == 0 || kj != key[order_[j - 1]]) {
                cells_.push_back(kj);
                start_.push_back(static_cast<std::uint32_t>(j));
            }
        }
        start_.push_back(static_cast<std::uint32_t>(n));
    }

    const PointCloud& unit_;
    double h_ = 1.0;
    std::int64_t lim_ = 3;              // limit(h_)
    std::vector<std::uint32_t> order_;  // point indices by cell key
    PointCloud sorted_;                 // unit_[order_[j]]: a cell's points side by side
    std::vector<std::uint64_t> cells_;  // the occupied cells' keys, ascending
    std::vector<std::uint32_t> start_;  // cell c's points: order_[start_[c] .. start_[c + 1])
};

// Share of steps within ±10 % of the median: 1 for a perfect grid in that parameterisation.
double regularity(const std::vector<double>& v, double median) {
    if (v.empty() || median <= 0.0) return 0.0;
    std::size_t close = 0;
    for (const double s : v) close += std::abs(s - median) <= 0.1 * median ? 1 : 0;
    return static_cast<double>(close) / static_cast<double>(v.size());
}

}  // namespace

AlphaEstimate estimate_alpha(const Scan& scan, std::size_t max_samples) {
    AlphaEstimate out;
    const std::size_t n = scan.points.size();
    if (n < 3 || max_samples == 0) return out;
    const Eigen::Vector3d origin = sensor_origin(scan);

    // Directions on the unit sphere: nearest neighbours there are angular neighbours.
    std::vector<Eigen::Vector3d> dirs(n);
    PointCloud unit(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d d = scan.points[i].cast<double>() - origin;
        const double r = d.norm();
        dirs[i] = r > 0.0 ? Eigen::Vector3d(d / r) : Eigen::Vector3d::UnitX();
        unit[i] = dirs[i].cast<float>();
    }
    const std::size_t k = std::min(kNeighbours + 1, n);
    const DirectionGrid grid(unit, k);

    // Candidate scanner axes: the sensor's z (rotating scanners: Velodyne, yawing 2D lasers)
    // and its y and x (pitching or rolling 2D lasers). Steps are measured in longitude and
    // latitude about the axis, i.e. in the scanner's own angles, so the foreshortening of
    // azimuth steps away from the equator (cos of the latitude) does not bias the median.
    const Eigen::Matrix3d r = scan.T_world_sensor.linear();
    const std::array<Pole, 3> poles = {Pole{r.col(2), r.col(0), r.col(1), false},
                                       Pole{r.col(1), r.col(2), r.col(0), true},
                                       Pole{r.col(0), r.col(1), r.col(2), true}};

    const std::size_t m = std::min(n, max_samples);
    // steps[pole][axis][2·sample + side]: nearest step on each side; NaN where none.
    std::vector<double> steps(poles.size() * 2 * 2 * m, kNaN);
    auto slot = [&](std::size_t p, std::size_t axis, std::size_t j, std::size_t side) -> double& {
        return steps[((p * 2 + axis) * m + j) * 2 + side];
    };
    const double tan_same = std::tan(kSameDirectionRad);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m), [&](const auto& range) {
        std::vector<Neighbor> hits;
        for (std::size_t j = range.begin(); j != range.end(); ++j) {
            const std::size_t i = j * n / m;  // evenly strided: deterministic
            grid.knn(i, k, hits);
            // Repeated beams are no step about any axis: dropped once, before the poles. The
            // angle between u and dirs[i] is below kSameDirectionRad iff the sine's ratio to
            // the cosine is below its tangent.
            std::erase_if(hits, [&](const Neighbor& h) {
                const Eigen::Vector3d& u = dirs[h.index];
                const double sin_ = dirs[i].cross(u).norm(), cos_ = dirs[i].dot(u);
                return cos_ > 0.0 ? sin_ < tan_same * cos_ : sin_ == 0.0 && cos_ == 0.0;
            });
            for (std::size_t p = 0; p < poles.size(); ++p) {
                const PoleCoords q = pole_coords(poles[p], dirs[i]);
                for (const Neighbor& h : hits) {
                    const PoleCoords c = pole_coords(poles[p], dirs[h.index]);
                    // The differences of longitude and latitude, from the angle-difference
                    // formulas (no wrap-around: atan2 of the cross and dot products).
                    const double dlon = small_atan2(q.x * c.y - q.y * c.x, q.x * c.x + q.y * c.y);
                    const double dlat = small_atan2(c.a * q.h - q.a * c.h, c.h * q.h + c.a * q.a);
                    // Axis 0 = longitude, 1 = latitude, by the larger tangential component.
                    const bool along_lon = std::abs(dlon) * q.h >= std::abs(dlat);
                    const double step = along_lon ? std::abs(dlon) : std::abs(dlat);
                    if (step <= 0.0) continue;
                    const std::size_t side = (along_lon ? dlon : dlat) > 0.0 ? 1 : 0;
                    double& s = slot(p, along_lon ? 0 : 1, j, side);
                    if (!(s <= step)) s = step;  // NaN compares false: first value wins
                }
            }
        }
    });

    double best_score = -1.0;
    for (std::size_t p = 0; p < poles.size(); ++p) {
        std::array<std::vector<double>, 2> values;
        std::size_t used = 0;
        for (std::size_t j = 0; j < m; ++j) {
            bool any = false;
            for (std::size_t axis = 0; axis < 2; ++axis)
                for (std::size_t side = 0; side < 2; ++side) {
                    const double s = slot(p, axis, j, side);
                    if (std::isfinite(s)) {
                        values[axis].push_back(s);
                        any = true;
                    }
                }
            used += any ? 1 : 0;
        }
        if (values[0].size() < kMinSteps && values[1].size() < kMinSteps) continue;
        std::array<double, 2> med = {0.0, 0.0};
        double score = 0.0;
        for (std::size_t axis = 0; axis < 2; ++axis) {
            if (values[axis].size() < kMinSteps) continue;
            med[axis] = median_of(values[axis]);
            score += regularity(values[axis], med[axis]);
        }
        // A missing axis (a single scan line) takes the other one's value.
        if (med[0] == 0.0) med[0] = med[1];
        if (med[1] == 0.0) med[1] = med[0];
        if (score > best_score) {  // ties keep the earlier axis (z first)
            best_score = score;
            // About z, longitude is azimuth (h); about a horizontal axis, longitude is the
            // tilt (v) and latitude runs along the scan line (h).
            out.alpha_h_rad = poles[p].horizontal ? med[1] : med[0];
            out.alpha_v_rad = poles[p].horizontal ? med[0] : med[1];
            out.samples = used;
            out.valid = true;
        }
    }
    return out;
}

}  // namespace recur3d
