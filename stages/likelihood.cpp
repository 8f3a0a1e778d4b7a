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

#include "stages/knn.hpp"

namespace recur3d {
namespace {

constexpr std::size_t kReduceGrain =
    2048;  // fixed grain: the reduction tree, hence the bits, never changes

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

}  // namespace

void LikelihoodConfig::validate() const {
    if (!(lambda > 0.0 && std::isfinite(lambda))) throw std::invalid_argument("lambda must be > 0");
    if (!(window_sigmas >= 0.5 && window_sigmas <= 10.0))
        throw std::invalid_argument("window_sigmas must be in [0.5, 10]");
    for (const double b : {bits_per_word_point, bits_per_instance, bits_per_point})
        if (!(b > 0.0 && std::isfinite(b)))
            throw std::invalid_argument(
                "bits_per_word_point, bits_per_instance and bits_per_point must be > 0");
    if (!std::isfinite(floor_shift_nats))
        throw std::invalid_argument("floor_shift_nats must be finite");
}

double sigma_alpha_rad(const Scan& scan, const LikelihoodConfig& config) {
    const SigmaAlpha mode = config.sigma_alpha;
    const double h = scan.alpha_h_rad;
    const double v = scan.alpha_v_rad;
    if (h <= 0.0 && v <= 0.0) return 0.0;
    if (h <= 0.0) return v;  // one axis unknown: the known one is the only spacing we have
    if (v <= 0.0) return h;
    if (mode == SigmaAlpha::kFiner) return std::min(h, v);
    if (mode == SigmaAlpha::kMean) return 0.5 * (h + v);
    return std::max(h, v);
}

void append_scan_sigmas(const Scan& scan,
                        std::size_t index,
                        const LikelihoodConfig& config,
                        std::vector<double>& sigmas) {
    const double alpha = sigma_alpha_rad(scan, config);
    if (!(alpha > 0.0) && !scan.points.empty())
        throw std::invalid_argument("scan " + std::to_string(index) + " (" + scan.name +
                                    ") has unknown angular resolution (alpha = 0)");
    const double factor = config.lambda * std::tan(0.5 * alpha);  // Eq. (13)
    const Eigen::Vector3d origin = sensor_origin(scan);
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
        const double range = (scan.points[i].cast<double>() - origin).norm();
        const double sigma = factor * range;
        if (!(sigma > 0.0 && std::isfinite(sigma)))
            throw std::invalid_argument("scan " + std::to_string(index) + " (" + scan.name +
                                        ") point " + std::to_string(i) +
                                        ": sigma is not positive (zero range?)");
        sigmas.push_back(sigma);
    }
}

std::vector<double> compute_sigmas(const Dataset& data, const LikelihoodConfig& config) {
    std::vector<double> sigmas;
    sigmas.reserve(data.total_points());
    for (std::size_t s = 0; s < data.scans.size(); ++s)
        append_scan_sigmas(data.scans[s], s, config, sigmas);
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
    std::size_t k = 3 * word_points;  // Eq. (5)
    if (config.criterion == Criterion::kMdl)
        k += 7 * instances;  // word id + 6DOF pose per instance
    return k;
}

BicTerms make_bic_terms(double log_likelihood,
                        std::size_t word_points,
                        std::size_t instances,
                        std::size_t reconstruction_size,
                        std::size_t n,
                        std::size_t covered,
                        const LikelihoodConfig& config,
                        std::int64_t candidate_index) {
    BicTerms t;
    t.log_likelihood = log_likelihood;
    t.word_points = word_points;
    t.instances = instances;
    t.reconstruction_size = reconstruction_size;
    t.covered = covered;
    t.k = parameter_count(word_points, instances, config);
    if (config.criterion == Criterion::kBytes)
        t.bic = config.bits_per_word_point * static_cast<double>(word_points) +
                config.bits_per_instance * static_cast<double>(instances) +
                config.bits_per_point * static_cast<double>(n - std::min(n, covered));
    else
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
    const auto covered = static_cast<std::size_t>(
        std::count_if(q.begin(), q.end(), [](std::int64_t w) { return w > 0; }));
    return make_bic_terms(ll, word_points, instances, reconstruction.size(), data.size(), covered,
                          config);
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
