// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "stages/sigma_bands.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

#include "stages/cell_key.hpp"
#include "stages/likelihood.hpp"

namespace recur3d {
namespace {

constexpr double kBandRatio = 1.5;  // σ_max/σ_min within one band
// Cells per axis the data may span either side of the origin: 2^19, half the key range, so the
// data's cells and their neighbours always fit (cell_key.hpp).
constexpr double kDataCells = 524288.0;

}  // namespace

// Cell keys (cell_key.hpp): the data's cells, and the coarse cells around them, always fit, since
// no cell edge is below extent / kDataCells (the constructor). A query box may reach beyond the
// data (a far representative), so its cell ranges are clamped to the key range: that drops only
// cells that cannot hold data, so the points found are the same. (Coordinates used to be clamped
// one by one to ±(2^20 − 1): a range beyond the data then visited an empty edge cell instead.)

SigmaBands::SigmaBands(const PointCloud& points, std::span<const double> sigmas, double window)
    : window_(window), n_points_(points.size()) {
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
        band.radius = std::max(window_ * band.max_sigma * (1.0 + 1e-5) + 1e-6, extent / kDataCells);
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
    coarse_size_ = std::max(window_ * max_sigma * (1.0 + 1e-5) + 1e-6, extent / kDataCells);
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

std::vector<std::pair<std::uint32_t, std::int64_t>> SigmaBands::weight_changes(
    std::span<const RepresentativeMove> moves, std::span<const std::size_t> block_starts) const {
    std::vector<std::pair<std::uint32_t, std::int64_t>> dq;
    const std::size_t n_blocks = block_starts.empty() ? 0 : block_starts.size() - 1;
    const std::size_t per_chunk = 16;
    const std::size_t n_gather = (n_blocks + per_chunk - 1) / per_chunk;
    const auto gather_chunk = [&](std::size_t ci,
                                  std::vector<std::pair<std::uint32_t, std::int64_t>>& pairs) {
        const std::size_t end = std::min(n_blocks, (ci + 1) * per_chunk);
        for (std::size_t b = ci * per_chunk; b < end; ++b)
            gather_moves(moves.subspan(block_starts[b], block_starts[b + 1] - block_starts[b]),
                         pairs);
    };
    // Integer sums: any grouping and order of the additions gives the same ΔQ.
    if (moves.size() * 64 < n_points_) {
        // Few moves (instance reduction, most later candidates): the pairs, sorted by point and
        // summed, instead of a pass over all N points.
        std::vector<std::vector<std::pair<std::uint32_t, std::int64_t>>> chunk_pairs(n_gather);
        tbb::parallel_for(std::size_t{0}, n_gather,
                          [&](std::size_t ci) { gather_chunk(ci, chunk_pairs[ci]); });
        std::vector<std::pair<std::uint32_t, std::int64_t>> pairs;
        for (const auto& c : chunk_pairs) pairs.insert(pairs.end(), c.begin(), c.end());
        std::sort(pairs.begin(), pairs.end(),
                  [](const auto& x, const auto& y) { return x.first < y.first; });
        for (std::size_t k = 0; k < pairs.size();) {
            std::int64_t sum = 0;
            std::size_t e = k;
            while (e < pairs.size() && pairs[e].first == pairs[k].first) sum += pairs[e++].second;
            if (sum != 0) dq.emplace_back(pairs[k].first, sum);
            k = e;
        }
        return dq;
    }
    // Many moves: each chunk folds its pairs into acc as soon as it has them, so memory stays
    // bounded by the chunks in flight even when a candidate moves every representative (the
    // first words of a large data set): keeping all pairs until the end took tens of GB on the
    // 31-scan corridor.
    std::vector<std::int64_t> acc(n_points_, 0);
    tbb::parallel_for(std::size_t{0}, n_gather, [&](std::size_t ci) {
        std::vector<std::pair<std::uint32_t, std::int64_t>> pairs;
        gather_chunk(ci, pairs);
        for (const auto& [i, w] : pairs)
            std::atomic_ref<std::int64_t>(acc[i]).fetch_add(w, std::memory_order_relaxed);
    });
    for (std::size_t i = 0; i < acc.size(); ++i)
        if (acc[i] != 0) dq.emplace_back(static_cast<std::uint32_t>(i), acc[i]);
    return dq;
}

}  // namespace recur3d
