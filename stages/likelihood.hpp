// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "stages/enum_names.hpp"
#include "stages/types.hpp"

namespace recur3d {

/// Which of a scan's two angular resolutions (α_h, α_v) Eq. (13) uses.
enum class SigmaAlpha { kCoarser, kFiner, kMean };
inline constexpr EnumName<SigmaAlpha> kSigmaAlphaNames[] = {
    {SigmaAlpha::kCoarser, "coarser"}, {SigmaAlpha::kFiner, "finer"}, {SigmaAlpha::kMean, "mean"}};
constexpr std::span<const EnumName<SigmaAlpha>> enum_names(SigmaAlpha) { return kSigmaAlphaNames; }

/// The model-selection criterion: what the parameter count k counts.
enum class Criterion { kBic, kMdl, kBytes };
inline constexpr EnumName<Criterion> kCriterionNames[] = {
    {Criterion::kBic, "bic"}, {Criterion::kMdl, "mdl"}, {Criterion::kBytes, "bytes"}};
constexpr std::span<const EnumName<Criterion>> enum_names(Criterion) { return kCriterionNames; }

/// Likelihood of the data given R̂ and the model-selection criterion (Eqs. 4–13).
struct LikelihoodConfig {
    double lambda = 1.0;  ///< σ factor in σ_i = λ·range·tan(α/2), Eq. (13); > 0
    /// α used in Eq. (13): coarser | finer | mean of (α_h, α_v).
    SigmaAlpha sigma_alpha = SigmaAlpha::kCoarser;
    /// R̂ points farther than this many σ_i are ignored, Eq. (10); with the bytes criterion,
    /// the radius within which an R̂ point explains a data point. 0.5..10
    double window_sigmas = 3.0;
    /// Floor of P(d_i|R̂) = g(window·σ_i; σ_i)/N · exp(floor_shift_nats); any finite value.
    double floor_shift_nats = 0.0;
    /// bic: k = 3·Σ|s_w| (Eq. 5, the paper); mdl: k also counts 7 parameters per instance;
    /// bytes: the bits of the compact file, bits_per_word_point·Σ|s_w| + bits_per_instance·|M|
    /// + bits_per_point·(data points no R̂ point explains within window·σ_i, coded directly),
    /// and an instance is placed only where it explains more than bits_per_instance /
    /// bits_per_point data points.
    Criterion criterion = Criterion::kBic;
    double bits_per_word_point = 16.0;  ///< bytes: code length of a word point; > 0
    double bits_per_instance = 40.0;    ///< bytes: code length of an instance; > 0
    double bits_per_point = 3.0;        ///< bytes: code length of a data point coded directly; > 0

    template <class V>
    void visit(V& v) {
        v("lambda", lambda);
        v("sigma_alpha", sigma_alpha);
        v("window_sigmas", window_sigmas);
        v("floor_shift_nats", floor_shift_nats);
        v("criterion", criterion);
        v("bits_per_word_point", bits_per_word_point);
        v("bits_per_instance", bits_per_instance);
        v("bits_per_point", bits_per_point);
    }
    void validate() const;
};

/// The α of Eq. (13) for a scan: the coarser, finer or mean of (α_h, α_v) as configured; the
/// known axis if one is 0; 0 if both are.
double sigma_alpha_rad(const Scan& scan, const LikelihoodConfig& config);

/// σ_i = λ·range_i·tan(α/2) (Eq. 13) for every point in DataCloud order (scan by scan), range
/// from the point's own scan origin. Throws std::invalid_argument naming the scan if its α is
/// unknown (0) or a σ_i is not positive and finite.
std::vector<double> compute_sigmas(const Dataset& data, const LikelihoodConfig& config);

/// The σ_i of one scan (scan `index` of its data set, for messages) appended to `sigmas`.
void append_scan_sigmas(const Scan& scan,
                        std::size_t index,
                        const LikelihoodConfig& config,
                        std::vector<double>& sigmas);

/// Fraction bits of the fixed-point neighbour weights: each Gaussian term is stored as
/// round(exp(−d²/2σ²)·2^40) in an int64, so sums are exact and order-free (incremental
/// updates reproduce a full recomputation bit for bit; relative error per term < 5e-11).
inline constexpr int kWeightFractionBits = 40;

/// round(2^40 · exp(−||d − r||²/2σ²)) if ||d − r|| ≤ window·σ, else 0: the fixed-point
/// Gaussian of Eq. (12) without its 1/(√(2π)σ) factor. The one place the pair weight is computed.
inline std::int64_t quantized_weight(const Point3f& d,
                                     const Point3f& r,
                                     double sigma,
                                     double window) {
    const double dx = static_cast<double>(d.x()) - static_cast<double>(r.x());
    const double dy = static_cast<double>(d.y()) - static_cast<double>(r.y());
    const double dz = static_cast<double>(d.z()) - static_cast<double>(r.z());
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double s2 = sigma * sigma;
    if (d2 > window * window * s2) return 0;
    return std::llround(std::ldexp(std::exp(-d2 / (2.0 * s2)), kWeightFractionBits));
}

/// The per-point constants of ln L: with Q_i the fixed-point weight sum of point i,
/// ln max(P_i, f_i) = ln f_i + max(ln Q_i + c0 − ln M, 0) (derivation in likelihood.cpp).
struct LikelihoodConstants {
    double floor_log_sum = 0.0;  ///< Σ_i ln f_i, the ln L of the empty reconstruction
    double c0 = 0.0;             ///< −40 ln 2 + window²/2 + ln N − floor_shift_nats
    std::size_t n = 0;           ///< N, points in the data
};

/// The constants for these σ_i (deterministic reduction).
LikelihoodConstants likelihood_constants(std::span<const double> sigmas,
                                         const LikelihoodConfig& config);

/// u_i = ln Q_i + c0, or −∞ for Q_i = 0 (no R̂ point within the window).
inline double point_excess(std::int64_t q, double c0) {
    return q > 0 ? std::log(static_cast<double>(q)) + c0 : -std::numeric_limits<double>::infinity();
}

/// Q_i = Σ_{r ∈ R̂} quantized_weight(d_i, r, σ_i) for every data point (parallel over points,
/// exact integer sums: independent of thread count).
std::vector<std::int64_t> neighbour_weights(const PointCloud& data,
                                            std::span<const double> sigmas,
                                            const PointCloud& reconstruction,
                                            double window);

/// ln L = Σ_i ln max(P(d_i|R̂), f_i) (Eqs. 6, 7, 11) from the weights, M = |R̂|; a
/// deterministic reduction.
double log_likelihood_from_weights(std::span<const std::int64_t> weights,
                                   std::size_t reconstruction_size,
                                   const LikelihoodConstants& constants);

/// The terms of the criterion for one alphabet (and optionally one candidate).
struct BicTerms {
    double log_likelihood = 0.0;          ///< ln L, finite by construction (floor)
    std::size_t k = 0;                    ///< parameters: 3·Σ|s_w| (+ 7·|M| for "mdl")
    std::size_t word_points = 0;          ///< Σ|s_w| over the alphabet
    std::size_t instances = 0;            ///< |M|, model entries
    std::size_t reconstruction_size = 0;  ///< M = |R̂|
    std::size_t covered = 0;              ///< data points with an R̂ point within window·σ_i
    /// The criterion, lower is better: −2 ln L + k ln N (Eq. 4), or bits for "bytes".
    double bic = 0.0;
};

/// k for an alphabet of `word_points` points in total and `instances` model entries (Eq. 5).
std::size_t parameter_count(std::size_t word_points,
                            std::size_t instances,
                            const LikelihoodConfig& config);

/// Fills k and the BIC (Eq. 4); throws std::runtime_error naming `candidate_index` (−1 = the
/// current alphabet) if the BIC is not finite.
BicTerms make_bic_terms(double log_likelihood,
                        std::size_t word_points,
                        std::size_t instances,
                        std::size_t reconstruction_size,
                        std::size_t n,
                        std::size_t covered,
                        const LikelihoodConfig& config,
                        std::int64_t candidate_index = -1);

/// The full fast path: weights by kd-tree over R̂, then ln L and the BIC.
BicTerms evaluate_bic(const PointCloud& data,
                      std::span<const double> sigmas,
                      const PointCloud& reconstruction,
                      std::size_t word_points,
                      std::size_t instances,
                      const LikelihoodConfig& config);

/// Reference for tests: ln L by the O(N·M) double sum of Eqs. (7), (11), (12) with the floor,
/// no fixed point, no index.
double brute_force_log_likelihood(const PointCloud& data,
                                  std::span<const double> sigmas,
                                  const PointCloud& reconstruction,
                                  const LikelihoodConfig& config);

}  // namespace recur3d
