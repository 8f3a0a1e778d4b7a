// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/likelihood.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <numbers>
#include <stdexcept>

#include "stages/cell_key.hpp"
#include "stages/hash.hpp"

namespace recur3d {
namespace {

constexpr std::size_t kReduceGrain =
    2048;  // fixed grain: the reduction tree, hence the bits, never changes
constexpr double kBandRatio = 1.5;  // σ_max/σ_min within one SigmaBands band

// A kd-tree radius slightly above window·σ, so that float rounding inside the tree never drops
// a pair that the exact double test in quantized_weight keeps.
float search_radius(double radius_m) { return static_cast<float>(radius_m * (1.0 + 1e-5) + 1e-6); }

template <class F>
double deterministic_sum(std::size_t n, F&& term) {
    return tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::size_t>(0, n, kReduceGrain), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double acc) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) acc += term(i);
            return acc;
        },
        [](double a, double b) { return a + b; }, tbb::simple_partitioner());
}

double scan_alpha(const Scan& scan, const std::string& mode) {
    const double h = scan.alpha_h_rad;
    const double v = scan.alpha_v_rad;
    if (h <= 0.0 && v <= 0.0) return 0.0;
    if (h <= 0.0) return v;  // one axis unknown: the known one is the only spacing we have
    if (v <= 0.0) return h;
    if (mode == "finer") return std::min(h, v);
    if (mode == "mean") return 0.5 * (h + v);
    return std::max(h, v);
}

}  // namespace

void LikelihoodConfig::validate() const {
    if (!(lambda > 0.0 && std::isfinite(lambda))) throw std::invalid_argument("lambda must be > 0");
    if (sigma_alpha != "coarser" && sigma_alpha != "finer" && sigma_alpha != "mean")
        throw std::invalid_argument("sigma_alpha must be \"coarser\", \"finer\" or \"mean\"");
    if (!(window_sigmas >= 1.0 && window_sigmas <= 10.0))
        throw std::invalid_argument("window_sigmas must be in [1, 10]");
    if (!std::isfinite(floor_shift_nats))
        throw std::invalid_argument("floor_shift_nats must be finite");
    if (criterion != "bic" && criterion != "mdl")
        throw std::invalid_argument("criterion must be \"bic\" or \"mdl\"");
}

std::vector<double> compute_sigmas(const Dataset& data, const LikelihoodConfig& config) {
    std::vector<double> sigmas;
    sigmas.reserve(data.total_points());
    for (std::size_t s = 0; s < data.scans.size(); ++s) {
        const Scan& scan = data.scans[s];
        const double alpha = scan_alpha(scan, config.sigma_alpha);
        if (!(alpha > 0.0) && !scan.points.empty())
            throw std::invalid_argument("scan " + std::to_string(s) + " (" + scan.name +
                                        ") has unknown angular resolution (alpha = 0)");
        const double factor = config.lambda * std::tan(0.5 * alpha);  // Eq. (13)
        const Eigen::Vector3d origin = sensor_origin(scan);
        for (std::size_t i = 0; i < scan.points.size(); ++i) {
            const double range = (scan.points[i].cast<double>() - origin).norm();
            const double sigma = factor * range;
            if (!(sigma > 0.0 && std::isfinite(sigma)))
                throw std::invalid_argument("scan " + std::to_string(s) + " (" + scan.name +
                                            ") point " + std::to_string(i) +
                                            ": sigma is not positive (zero range?)");
            sigmas.push_back(sigma);
        }
    }
    return sigmas;
}

// ln f_i = ln g(wσ_i; σ_i) − ln N + shift = −w²/2 − ln(√(2π)σ_i) − ln N + shift.
// With S_i = Q_i·2^−40/(√(2π)σ_i), ln(S_i/(M f_i)) = ln Q_i − 40 ln 2 + w²/2 + ln N − shift − ln M,
// so σ_i cancels and ln max(S_i/M, f_i) = ln f_i + max(ln Q_i + c0 − ln M, 0).
LikelihoodConstants likelihood_constants(std::span<const double> sigmas,
                                         const LikelihoodConfig& config) {
    LikelihoodConstants c;
    c.n = sigmas.size();
    if (c.n == 0) return c;
    const double w2 = config.window_sigmas * config.window_sigmas;
    const double log_n = std::log(static_cast<double>(c.n));
    const double per_point =
        -0.5 * w2 - 0.5 * std::log(2.0 * std::numbers::pi) - log_n + config.floor_shift_nats;
    c.floor_log_sum =
        deterministic_sum(c.n, [&](std::size_t i) { return per_point - std::log(sigmas[i]); });
    c.c0 = -kWeightFractionBits * std::numbers::ln2 + 0.5 * w2 + log_n - config.floor_shift_nats;
    return c;
}

// Cell keys (cell_key.hpp): the data's cells, and the coarse cells around them, always fit, since
// no cell edge is below extent / 2^19 (the SigmaBands constructor). A query box may reach beyond
// the data (a far representative), so its cell ranges are clamped to the key range: that drops
// only cells that cannot hold data, so the points found are the same. (Coordinates used to be
// clamped one by one to ±(2^20 − 1): a range beyond the data then visited an empty edge cell.)

SigmaBands::CellMap::CellMap(std::size_t expected) {
    std::size_t n = 64;
    while (n < 2 * expected) n *= 2;
    keys_.assign(n, kEmpty);
    values_.assign(n, 0);
    filter_.assign(n / 8, 0);  // 8 filter bits per key at full load (false positives ≈ 12 %)
}

std::uint64_t& SigmaBands::CellMap::operator[](std::uint64_t key) {
    if (2 * (size_ + 1) > keys_.size()) {  // grow: rare, the constructors size the maps
        CellMap bigger(2 * keys_.size());
        for (std::size_t i = 0; i < keys_.size(); ++i)
            if (keys_[i] != kEmpty) bigger[keys_[i]] = values_[i];
        *this = std::move(bigger);
    }
    const std::size_t mask = keys_.size() - 1;
    std::size_t i = mix64(key) & mask;
    while (keys_[i] != kEmpty && keys_[i] != key) i = (i + 1) & mask;
    if (keys_[i] == kEmpty) {
        keys_[i] = key;
        ++size_;
        const std::uint64_t bit = (mix64(key) >> 32) & (64 * filter_.size() - 1);
        filter_[bit >> 6] |= std::uint64_t{1} << (bit & 63);
    }
    return values_[i];
}

const std::uint64_t* SigmaBands::CellMap::find(std::uint64_t key) const {
    const std::uint64_t h = mix64(key);
    const std::uint64_t bit = (h >> 32) & (64 * filter_.size() - 1);
    if (!(filter_[bit >> 6] & (std::uint64_t{1} << (bit & 63)))) return nullptr;
    const std::size_t mask = keys_.size() - 1;
    for (std::size_t i = h & mask;; i = (i + 1) & mask) {
        if (keys_[i] == key) return &values_[i];
        if (keys_[i] == kEmpty) return nullptr;
    }
}

SigmaBands::SigmaBands(const PointCloud& points, std::span<const double> sigmas, double window)
    : window_(window) {
    if (points.empty()) return;
    std::vector<double> sorted(sigmas.begin(), sigmas.end());
    std::sort(sorted.begin(), sorted.end());
    std::vector<double> lower;  // lower σ bound of each band
    for (double s : sorted)
        if (lower.empty() || s > lower.back() * kBandRatio) lower.push_back(s);
    std::vector<std::vector<std::uint32_t>> members(lower.size());
    double extent = 0.0;  // largest |coordinate|
    for (std::size_t i = 0; i < points.size(); ++i) {
        const auto it = std::upper_bound(lower.begin(), lower.end(), sigmas[i]);
        members[static_cast<std::size_t>(it - lower.begin()) - 1].push_back(
            static_cast<std::uint32_t>(i));
        extent = std::max(extent, static_cast<double>(points[i].cwiseAbs().maxCoeff()));
    }
    bands_.resize(lower.size());
    double max_sigma = 0.0;
    for (std::size_t b = 0; b < bands_.size(); ++b) {
        Band& band = bands_[b];
        for (std::uint32_t i : members[b]) band.max_sigma = std::max(band.max_sigma, sigmas[i]);
        max_sigma = std::max(max_sigma, band.max_sigma);
        // Cells as large as the search radius, so a ball overlaps at most two per axis; slightly
        // larger than window·σ so that float rounding never drops a pair that the exact double
        // test in quantized_weight keeps; never so small that a data cell leaves the key range.
        band.radius = std::max(window_ * band.max_sigma * (1.0 + 1e-5) + 1e-6, extent / 524288.0);
        std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
        order.reserve(members[b].size());
        for (std::uint32_t i : members[b]) order.emplace_back(cell_key(points[i], band.radius), i);
        std::sort(order.begin(), order.end());
        std::size_t distinct_cells = 0;
        for (std::size_t k = 0; k < order.size(); ++k)
            distinct_cells += k == 0 || order[k - 1].first != order[k].first ? 1 : 0;
        band.cells = CellMap(distinct_cells);
        for (std::size_t k = 0; k < order.size(); ++k) {
            const auto [key, i] = order[k];
            band.points.push_back(points[i]);
            band.index.push_back(i);
            band.sigma.push_back(sigmas[i]);
            if (k == 0 || order[k - 1].first != key) band.cells[key] = std::uint64_t{k} << 32;
            band.cells[key] = (band.cells[key] & ~std::uint64_t{0xffffffffU}) | (k + 1);
        }
    }
    // Coarse cells no smaller than the largest search radius, so the 27 cells around a query
    // hold every point it can reach. More than 64 bands (a σ range of 1.5^64) share bit 63.
    coarse_size_ = std::max(window_ * max_sigma * (1.0 + 1e-5) + 1e-6, extent / 524288.0);
    std::vector<std::uint64_t> coarse;
    for (const Band& band : bands_)
        for (const Point3f& p : band.points) coarse.push_back(cell_key(p, coarse_size_));
    std::vector<std::uint64_t> distinct = coarse;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    band_mask_ = CellMap(27 * distinct.size());
    std::size_t k = 0;
    for (std::size_t b = 0; b < bands_.size(); ++b) {
        const std::uint64_t bit = std::uint64_t{1} << std::min<std::size_t>(b, 63);
        for (std::size_t e = 0; e < bands_[b].points.size(); ++e, ++k) {
            if (e > 0 && coarse[k] == coarse[k - 1]) continue;  // same cell as the last point
            const CellIndex c = unpack_cell_key(coarse[k]);
            for (std::int64_t dx = -1; dx <= 1; ++dx)
                for (std::int64_t dy = -1; dy <= 1; ++dy)
                    for (std::int64_t dz = -1; dz <= 1; ++dz)
                        band_mask_[pack_cell_key(c.x + dx, c.y + dy, c.z + dz)] |= bit;
        }
    }
}

template <class F>
void SigmaBands::for_each_near(const Point3f& a, const Point3f& b, F&& f) const {
    const Point3f lo_f = a.cwiseMin(b);
    const Point3f hi_f = a.cwiseMax(b);
    // The bands within reach of any coarse cell the box touches (one cell for a point query).
    std::int64_t m0[3], m1[3];
    for (int d = 0; d < 3; ++d) {
        m0[d] = cell_coordinate(lo_f[d], coarse_size_);
        m1[d] = cell_coordinate(hi_f[d], coarse_size_);
        clamp_cell_range(m0[d], m1[d]);
    }
    std::uint64_t mask = 0;
    for (std::int64_t x = m0[0]; x <= m1[0]; ++x)
        for (std::int64_t y = m0[1]; y <= m1[1]; ++y)
            for (std::int64_t z = m0[2]; z <= m1[2]; ++z)
                if (const std::uint64_t* m = band_mask_.find(pack_cell_key(x, y, z))) mask |= *m;
    if (mask == 0) return;
    const Eigen::Vector3d lo = lo_f.cast<double>();
    const Eigen::Vector3d hi = hi_f.cast<double>();
    for (std::size_t bi = 0; bi < bands_.size(); ++bi) {
        if (!(mask & (std::uint64_t{1} << std::min<std::size_t>(bi, 63)))) continue;
        const Band& band = bands_[bi];
        const double r = band.radius;
        std::int64_t c0[3], c1[3];
        for (int d = 0; d < 3; ++d) {
            c0[d] = cell_coordinate(lo[d] - r, r);
            c1[d] = cell_coordinate(hi[d] + r, r);
            clamp_cell_range(c0[d], c1[d]);
        }
        for (std::int64_t x = c0[0]; x <= c1[0]; ++x)
            for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
                for (std::int64_t z = c0[2]; z <= c1[2]; ++z) {
                    const std::uint64_t* range = band.cells.find(pack_cell_key(x, y, z));
                    if (range == nullptr) continue;
                    const std::size_t end = *range & 0xffffffffU;
                    for (std::size_t k = *range >> 32; k < end; ++k) f(band, k);
                }
    }
}

void SigmaBands::gather(const Point3f& r,
                        std::int64_t sign,
                        std::vector<std::pair<std::uint32_t, std::int64_t>>& out) const {
    for_each_near(r, r, [&](const Band& band, std::size_t k) {
        const std::int64_t q = quantized_weight(band.points[k], r, band.sigma[k], window_);
        if (q != 0) out.emplace_back(band.index[k], sign * q);
    });
}

void SigmaBands::gather_move(const Point3f* from,
                             const Point3f* to,
                             std::vector<std::pair<std::uint32_t, std::int64_t>>& out) const {
    if (from == nullptr && to == nullptr) return;
    if (from == nullptr || to == nullptr) {
        gather(from != nullptr ? *from : *to, from != nullptr ? -1 : 1, out);
        return;
    }
    // One scan of the cells around both ends (a representative moves within its ε-voxel).
    for_each_near(*from, *to, [&](const Band& band, std::size_t k) {
        const Point3f& d = band.points[k];
        const double s = band.sigma[k];
        const std::int64_t w =
            quantized_weight(d, *to, s, window_) - quantized_weight(d, *from, s, window_);
        if (w != 0) out.emplace_back(band.index[k], w);
    });
}

void SigmaBands::gather_moves(std::span<const RepresentativeMove> moves,
                              std::vector<std::pair<std::uint32_t, std::int64_t>>& out) const {
    // The moves' end points as flat float arrays (structure of arrays, so that the distance
    // pre-test below vectorises), each with the sign its weight enters ΔQ with.
    std::vector<float> px, py, pz;
    std::vector<Point3f> ends;
    std::vector<std::int64_t> sign;
    for (const RepresentativeMove& m : moves)
        for (int e = 0; e < 2; ++e) {
            if (!(e == 0 ? m.has_from : m.has_to)) continue;
            const Point3f& p = e == 0 ? m.from : m.to;
            px.push_back(p.x());
            py.push_back(p.y());
            pz.push_back(p.z());
            ends.push_back(p);
            sign.push_back(e == 0 ? -1 : 1);
        }
    if (ends.empty()) return;
    Point3f lo = ends.front();
    Point3f hi = ends.front();
    for (const Point3f& p : ends) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const std::size_t n = ends.size();
    std::vector<std::uint8_t> near(n);
    for_each_near(lo, hi, [&](const Band& band, std::size_t k) {
        const Point3f& d = band.points[k];
        const double s = band.sigma[k];
        // A float pre-test with an enlarged radius: float differences are correctly rounded
        // (relative error 2^−24 ≪ the 1e−5 margin), so it never drops a pair that the exact
        // double test in quantized_weight keeps.
        const float r = static_cast<float>(window_ * s * (1.0 + 1e-5) + 1e-6);
        const float r2 = r * r;
        const float dx = d.x(), dy = d.y(), dz = d.z();
        unsigned any = 0;
        for (std::size_t j = 0; j < n; ++j) {
            const float ex = px[j] - dx, ey = py[j] - dy, ez = pz[j] - dz;
            near[j] = ex * ex + ey * ey + ez * ez <= r2 ? 1 : 0;
            any |= near[j];
        }
        if (any == 0) return;
        std::int64_t w = 0;
        for (std::size_t j = 0; j < n; ++j)
            if (near[j]) w += sign[j] * quantized_weight(d, ends[j], s, window_);
        if (w != 0) out.emplace_back(band.index[k], w);
    });
}

std::vector<std::int64_t> neighbour_weights(const PointCloud& data,
                                            std::span<const double> sigmas,
                                            const PointCloud& reconstruction,
                                            double window) {
    std::vector<std::int64_t> q(data.size(), 0);
    if (reconstruction.empty() || data.empty()) return q;
    const KdTree tree(reconstruction);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, data.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          std::vector<Neighbor> hits;
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              tree.radius_search(data[i], search_radius(window * sigmas[i]), hits);
                              std::int64_t sum = 0;
                              for (const Neighbor& h : hits)
                                  sum += quantized_weight(data[i], reconstruction[h.index],
                                                          sigmas[i], window);
                              q[i] = sum;
                          }
                      });
    return q;
}

double log_likelihood_from_weights(std::span<const std::int64_t> weights,
                                   std::size_t reconstruction_size,
                                   const LikelihoodConstants& constants) {
    if (reconstruction_size == 0) return constants.floor_log_sum;
    const double log_m = std::log(static_cast<double>(reconstruction_size));
    const double excess = deterministic_sum(weights.size(), [&](std::size_t i) {
        return std::max(point_excess(weights[i], constants.c0) - log_m, 0.0);
    });
    return constants.floor_log_sum + excess;
}

std::size_t parameter_count(std::size_t word_points,
                            std::size_t instances,
                            const LikelihoodConfig& config) {
    std::size_t k = 3 * word_points;                    // Eq. (5)
    if (config.criterion == "mdl") k += 7 * instances;  // word id + 6DOF pose per instance
    return k;
}

BicTerms make_bic_terms(double log_likelihood,
                        std::size_t word_points,
                        std::size_t instances,
                        std::size_t reconstruction_size,
                        std::size_t n,
                        const LikelihoodConfig& config,
                        std::int64_t candidate_index) {
    BicTerms t;
    t.log_likelihood = log_likelihood;
    t.word_points = word_points;
    t.instances = instances;
    t.reconstruction_size = reconstruction_size;
    t.k = parameter_count(word_points, instances, config);
    t.bic = -2.0 * log_likelihood +
            static_cast<double>(t.k) * std::log(static_cast<double>(n));  // Eq. (4)
    if (!std::isfinite(t.bic))
        throw std::runtime_error(
            "BIC is not finite for " +
            (candidate_index < 0 ? std::string("the current alphabet")
                                 : "candidate " + std::to_string(candidate_index)) +
            " (ln L = " + std::to_string(log_likelihood) + ", N = " + std::to_string(n) + ")");
    return t;
}

BicTerms evaluate_bic(const PointCloud& data,
                      std::span<const double> sigmas,
                      const PointCloud& reconstruction,
                      std::size_t word_points,
                      std::size_t instances,
                      const LikelihoodConfig& config) {
    const auto constants = likelihood_constants(sigmas, config);
    const auto q = neighbour_weights(data, sigmas, reconstruction, config.window_sigmas);
    const double ll = log_likelihood_from_weights(q, reconstruction.size(), constants);
    return make_bic_terms(ll, word_points, instances, reconstruction.size(), data.size(), config);
}

double brute_force_log_likelihood(const PointCloud& data,
                                  std::span<const double> sigmas,
                                  const PointCloud& reconstruction,
                                  const LikelihoodConfig& config) {
    const double w = config.window_sigmas;
    const double n = static_cast<double>(data.size());
    const double m = static_cast<double>(reconstruction.size());
    double ll = 0.0;
    for (std::size_t i = 0; i < data.size(); ++i) {
        const double s = sigmas[i];
        const double norm = 1.0 / (std::sqrt(2.0 * std::numbers::pi) * s);
        double sum = 0.0;
        for (const Point3f& r : reconstruction) {
            const double d2 = (data[i].cast<double>() - r.cast<double>()).squaredNorm();
            if (d2 <= w * w * s * s) sum += norm * std::exp(-d2 / (2.0 * s * s));  // Eq. (12)
        }
        const double p = m > 0.0 ? sum / m : 0.0;  // Eq. (11)
        const double floor = norm * std::exp(-0.5 * w * w) / n * std::exp(config.floor_shift_nats);
        ll += std::log(std::max(p, floor));  // Eq. (7)
    }
    return ll;
}

}  // namespace recur3d
