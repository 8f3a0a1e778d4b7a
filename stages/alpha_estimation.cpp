// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/alpha_estimation.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "stages/knn.hpp"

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

// Longitude about the pole and latitude from its equator, in radians.
void lon_lat(const Pole& pole, const Eigen::Vector3d& u, double& lon, double& lat) {
    const double a = u.dot(pole.axis), x = u.dot(pole.b1), y = u.dot(pole.b2);
    lon = std::atan2(y, x);
    lat = std::atan2(a, std::hypot(x, y));
}

double median_of(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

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
    const KdTree tree(unit);

    // Candidate scanner axes: the sensor's z (rotating scanners: Velodyne, yawing 2D lasers)
    // and its y and x (pitching or rolling 2D lasers). Steps are measured in longitude and
    // latitude about the axis, i.e. in the scanner's own angles, so the foreshortening of
    // azimuth steps away from the equator (cos of the latitude) does not bias the median.
    const Eigen::Matrix3d r = scan.T_world_sensor.linear();
    const std::array<Pole, 3> poles = {Pole{r.col(2), r.col(0), r.col(1), false},
                                       Pole{r.col(1), r.col(2), r.col(0), true},
                                       Pole{r.col(0), r.col(1), r.col(2), true}};

    const std::size_t m = std::min(n, max_samples);
    const std::size_t k = std::min(kNeighbours + 1, n);
    // steps[pole][axis][2·sample + side]: nearest step on each side; NaN where none.
    std::vector<double> steps(poles.size() * 2 * 2 * m, kNaN);
    auto slot = [&](std::size_t p, std::size_t axis, std::size_t j, std::size_t side) -> double& {
        return steps[((p * 2 + axis) * m + j) * 2 + side];
    };
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m), [&](const auto& range) {
        for (std::size_t j = range.begin(); j != range.end(); ++j) {
            const std::size_t i = j * n / m;  // evenly strided: deterministic
            const auto hits = tree.knn(unit[i], k);
            for (std::size_t p = 0; p < poles.size(); ++p) {
                double lon0, lat0;
                lon_lat(poles[p], dirs[i], lon0, lat0);
                const double coslat = std::cos(lat0);
                for (const Neighbor& h : hits) {
                    const Eigen::Vector3d& u = dirs[h.index];
                    if (std::atan2(dirs[i].cross(u).norm(), dirs[i].dot(u)) < kSameDirectionRad)
                        continue;
                    double lon, lat;
                    lon_lat(poles[p], u, lon, lat);
                    double dlon = lon - lon0;
                    if (dlon > kPi) dlon -= 2.0 * kPi;
                    if (dlon < -kPi) dlon += 2.0 * kPi;
                    const double dlat = lat - lat0;
                    // Axis 0 = longitude, 1 = latitude, by the larger tangential component.
                    const bool along_lon = std::abs(dlon) * coslat >= std::abs(dlat);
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
