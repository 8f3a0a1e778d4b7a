// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "codec/instance_coder.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

#include "codec/det_math.hpp"
#include "codec/range_coder.hpp"
#include "codec/spherical_coder.hpp"
#include "stages/reconstruction.hpp"

namespace recur3d::codec {
namespace {

constexpr double kMinRotationStep = 1e-6;  // radians
constexpr double kMaxRotationStep = 0.25;

void encode_double(RangeEncoder& enc, double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    enc.encode_direct(static_cast<std::uint32_t>(bits >> 32), 32);
    enc.encode_direct(static_cast<std::uint32_t>(bits), 32);
}
double decode_double(RangeDecoder& dec) {
    const std::uint64_t hi = dec.decode_direct(32);
    return std::bit_cast<double>((hi << 32) | dec.decode_direct(32));
}

// Unsigned 64-bit values: Exp-Golomb below 2^32 − 2, else an escape and 64 direct bits.
void encode_u64(RangeEncoder& enc, UIntModel& m, std::uint64_t v) {
    constexpr std::uint64_t kEscape = 0xFFFFFFFEULL;
    if (v < kEscape) {
        encode_uint(enc, m, static_cast<std::uint32_t>(v));
        return;
    }
    encode_uint(enc, m, static_cast<std::uint32_t>(kEscape));
    enc.encode_direct(static_cast<std::uint32_t>(v >> 32), 32);
    enc.encode_direct(static_cast<std::uint32_t>(v), 32);
}
std::uint64_t decode_u64(RangeDecoder& dec, UIntModel& m) {
    const std::uint32_t v = decode_uint(dec, m);
    if (v < 0xFFFFFFFEU) return v;
    const std::uint64_t hi = dec.decode_direct(32);
    return (hi << 32) | dec.decode_direct(32);
}

std::uint64_t spread_bits(std::uint32_t v) {  // 24 bits → every other bit of 48
    std::uint64_t x = v & 0xFFFFFFU;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFULL;
    x = (x | (x << 8)) & 0x00FF00FF00FF00FFULL;
    x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0FULL;
    x = (x | (x << 2)) & 0x3333333333333333ULL;
    x = (x | (x << 1)) & 0x5555555555555555ULL;
    return x;
}
std::uint32_t compact_bits(std::uint64_t x) {
    x &= 0x5555555555555555ULL;
    x = (x | (x >> 1)) & 0x3333333333333333ULL;
    x = (x | (x >> 2)) & 0x0F0F0F0F0F0F0F0FULL;
    x = (x | (x >> 4)) & 0x00FF00FF00FF00FFULL;
    x = (x | (x >> 8)) & 0x0000FFFF0000FFFFULL;
    x = (x | (x >> 16)) & 0x00000000FFFFFFFFULL;
    return static_cast<std::uint32_t>(x);
}
std::uint64_t morton(std::int32_t row, std::int32_t col) {
    return (spread_bits(static_cast<std::uint32_t>(row)) << 1) |
           spread_bits(static_cast<std::uint32_t>(col));
}

// The word id through a binary tree of adaptive models (depth = bits of |A| − 1).
struct WordModel {
    int depth = 0;
    std::vector<BitModel> tree;
    explicit WordModel(std::uint32_t words) {
        while ((std::uint64_t{1} << depth) < words) ++depth;
        tree.resize(std::size_t{1} << depth);
    }
};
void encode_word(RangeEncoder& enc, WordModel& m, std::uint32_t w) {
    std::size_t node = 1;
    for (int i = m.depth - 1; i >= 0; --i) {
        const int b = static_cast<int>((w >> i) & 1U);
        enc.encode(m.tree[node], b);
        node = 2 * node + static_cast<std::size_t>(b);
    }
}
std::uint32_t decode_word(RangeDecoder& dec, WordModel& m) {
    std::size_t node = 1;
    std::uint32_t w = 0;
    for (int i = 0; i < m.depth; ++i) {
        const int b = dec.decode(m.tree[node]);
        w = (w << 1) | static_cast<std::uint32_t>(b);
        node = 2 * node + static_cast<std::size_t>(b);
    }
    return w;
}

SphericalGrid position_grid(const ScanFrame& scan, const InstanceQuantization& q) {
    return make_grid(scan.alpha_rad, q.position_factor, q.position_factor);
}

// Rotation step at a decoded instance position: rotation_factor · σ(range)/δ, clamped.
double rotation_step(const Eigen::Vector3d& p_sensor,
                     const ScanFrame& scan,
                     double delta_m,
                     const InstanceQuantization& q) {
    const double range = std::sqrt(p_sensor.x() * p_sensor.x() + p_sensor.y() * p_sensor.y() +
                                   p_sensor.z() * p_sensor.z());
    const double step = q.rotation_factor * scan.sigma_factor * range / delta_m;
    return std::clamp(step, kMinRotationStep, kMaxRotationStep);
}

// Rodrigues' formula in fixed-order arithmetic: R = I + (sin θ/θ)[ω]× + ((1 − cos θ)/θ²)[ω]×².
Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& w) {
    const double t2 = (w.x() * w.x() + w.y() * w.y()) + w.z() * w.z();
    const double t = std::sqrt(t2);
    double a = 1.0, b = 0.5;
    if (t > 1e-9) {
        double s, c;
        det_sincos(t, s, c);
        a = s / t;
        b = (1.0 - c) / t2;
    }
    const double x = w.x(), y = w.y(), z = w.z();
    Eigen::Matrix3d R;
    R(0, 0) = 1.0 - b * (y * y + z * z);
    R(1, 1) = 1.0 - b * (x * x + z * z);
    R(2, 2) = 1.0 - b * (x * x + y * y);
    R(0, 1) = b * (x * y) - a * z;
    R(1, 0) = b * (x * y) + a * z;
    R(0, 2) = b * (x * z) + a * y;
    R(2, 0) = b * (x * z) - a * y;
    R(1, 2) = b * (y * z) - a * x;
    R(2, 1) = b * (y * z) + a * x;
    return R;
}

struct InstanceModels {
    UIntModel morton_step;
    SIntModel range_step[2];  // [same angular cell as the previous instance]
    SIntModel rotation[3];
    WordModel word;
    explicit InstanceModels(std::uint32_t words) : word(words) {}
};

}  // namespace

CodedAlphabet encode_alphabet(const Alphabet& alphabet, double step_m, double epsilon_m) {
    if (!(step_m > 0.0)) throw std::invalid_argument("encode_alphabet: word step must be > 0");
    RangeEncoder enc;
    encode_double(enc, alphabet.delta_m);
    encode_double(enc, epsilon_m);
    encode_double(enc, step_m);
    UIntModel count, dx;
    SIntModel dy, dz, first;
    for (const Word& w : alphabet.words) {
        std::vector<std::array<std::int32_t, 3>> q;
        for (const Point3f& p : w.points)
            q.push_back({static_cast<std::int32_t>(std::lround(p.x() / step_m)),
                         static_cast<std::int32_t>(std::lround(p.y() / step_m)),
                         static_cast<std::int32_t>(std::lround(p.z() / step_m))});
        std::sort(q.begin(), q.end());
        q.erase(std::unique(q.begin(), q.end()), q.end());
        encode_uint(enc, count, static_cast<std::uint32_t>(q.size()));
        for (std::size_t i = 0; i < q.size(); ++i) {
            if (i == 0) {
                for (int a = 0; a < 3; ++a)
                    encode_sint(enc, first, q[i][static_cast<std::size_t>(a)]);
                continue;
            }
            encode_uint(enc, dx, static_cast<std::uint32_t>(q[i][0] - q[i - 1][0]));
            encode_sint(enc, dy, q[i][1] - q[i - 1][1]);
            encode_sint(enc, dz, q[i][2] - q[i - 1][2]);
        }
    }
    return {enc.finish(), static_cast<std::uint32_t>(alphabet.words.size())};
}

DecodedAlphabet decode_alphabet(std::span<const std::uint8_t> bytes, std::uint32_t words) {
    RangeDecoder dec(bytes);
    DecodedAlphabet out;
    out.delta_m = decode_double(dec);
    out.epsilon_m = decode_double(dec);
    const double step = decode_double(dec);
    if (!(out.delta_m > 0.0 && out.delta_m < 1e3 && out.epsilon_m > 0.0 && out.epsilon_m < 1e3 &&
          step > 0.0 && step < 1e3))
        throw std::runtime_error("alphabet: δ, ε or the word step is not a positive length");
    UIntModel count, dx;
    SIntModel dy, dz, first;
    out.words.reserve(std::min<std::uint32_t>(words, 1U << 16));
    for (std::uint32_t w = 0; w < words; ++w) {
        const std::uint32_t n = decode_uint(dec, count);
        if (dec.overrun() || n > (1U << 24))
            throw std::runtime_error("alphabet: word " + std::to_string(w) + " has a damaged size");
        PointCloud pts;
        // 64-bit sums: a damaged stream's deltas must not overflow; the encoder's grid
        // coordinates are int32 (lround of a word point over the step), so larger is damage.
        std::array<std::int64_t, 3> c{};
        for (std::uint32_t i = 0; i < n; ++i) {
            if (i == 0) {
                for (auto& v : c) v = decode_sint(dec, first);
            } else {
                c[0] += decode_uint(dec, dx);
                c[1] += decode_sint(dec, dy);
                c[2] += decode_sint(dec, dz);
            }
            for (const std::int64_t v : c)
                if (v > 0x7FFFFFFF || v < -0x7FFFFFFF)
                    throw std::runtime_error("alphabet: word " + std::to_string(w) +
                                             " has a point off the grid");
            // |c| < 2^31: exact in double.
            pts.emplace_back(static_cast<float>(static_cast<double>(c[0]) * step),
                             static_cast<float>(static_cast<double>(c[1]) * step),
                             static_cast<float>(static_cast<double>(c[2]) * step));
            if ((i & 1023) == 0 && dec.overrun())
                throw std::runtime_error("alphabet: the stream ends inside word " +
                                         std::to_string(w));
        }
        out.words.push_back(std::move(pts));
    }
    if (dec.overrun()) throw std::runtime_error("alphabet: the stream ends before its words");
    return out;
}

std::vector<std::uint8_t> encode_instances(std::span<const Instance> instances,
                                           std::uint32_t words,
                                           double delta_m,
                                           const ScanFrame& scan,
                                           const InstanceQuantization& q) {
    const SphericalGrid grid = position_grid(scan, q);
    const Eigen::Isometry3d T_sensor_world = scan.T_world_sensor.inverse();
    struct Item {
        std::uint64_t morton;
        Cell cell;
        std::uint32_t word;
        std::uint32_t index;
    };
    std::vector<Item> items(instances.size());
    for (std::size_t j = 0; j < instances.size(); ++j) {
        if (instances[j].word >= words)
            throw std::invalid_argument("encode_instances: word id " +
                                        std::to_string(instances[j].word) + " of " +
                                        std::to_string(words));
        const Cell c = cell_of(T_sensor_world * instances[j].T_world_word.translation(), grid);
        items[j] = {morton(c.row, c.col), c, instances[j].word, static_cast<std::uint32_t>(j)};
    }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
        if (a.morton != b.morton) return a.morton < b.morton;
        if (a.cell.k != b.cell.k) return a.cell.k < b.cell.k;
        return a.index < b.index;
    });
    RangeEncoder enc;
    InstanceModels m(words);
    std::uint64_t prev_morton = 0;
    std::int32_t prev_k = 0;
    Eigen::Vector3d prev_w = Eigen::Vector3d::Zero();
    for (const Item& it : items) {
        encode_u64(enc, m.morton_step, it.morton - prev_morton);
        const int same = it.morton == prev_morton ? 1 : 0;
        encode_sint(enc, m.range_step[same], it.cell.k - prev_k);
        prev_morton = it.morton;
        prev_k = it.cell.k;
        encode_word(enc, m.word, it.word);
        // The step at the decoded position, so the decoder derives the same one.
        const double step = rotation_step(cell_center(it.cell, grid), scan, delta_m, q);
        const Eigen::AngleAxisd aa(instances[it.index].T_world_word.linear());
        const Eigen::Vector3d w = aa.angle() * aa.axis();
        Eigen::Vector3d decoded;
        for (int a = 0; a < 3; ++a) {
            const auto qa = static_cast<std::int32_t>(std::lround(w[a] / step));
            const auto pred = static_cast<std::int32_t>(std::lround(prev_w[a] / step));
            encode_sint(enc, m.rotation[a], qa - pred);
            decoded[a] = qa * step;
        }
        prev_w = decoded;
    }
    return enc.finish();
}

std::vector<DecodedInstance> decode_instances(std::span<const std::uint8_t> bytes,
                                              std::uint32_t count,
                                              std::uint32_t words,
                                              double delta_m,
                                              const ScanFrame& scan,
                                              const InstanceQuantization& q) {
    const SphericalGrid grid = position_grid(scan, q);
    RangeDecoder dec(bytes);
    InstanceModels m(words);
    std::vector<DecodedInstance> out;
    out.reserve(std::min<std::uint32_t>(count, 1U << 20));  // count is untrusted
    std::uint64_t prev_morton = 0;
    std::int32_t prev_k = 0;
    Eigen::Vector3d prev_w = Eigen::Vector3d::Zero();
    for (std::uint32_t j = 0; j < count; ++j) {
        const std::uint64_t step_m = decode_u64(dec, m.morton_step);
        if (step_m > (std::uint64_t{1} << 48) - 1 - prev_morton)
            throw std::runtime_error("instances: instance " + std::to_string(j) +
                                     " lies outside the grid");
        const std::uint64_t mo = prev_morton + step_m;
        Cell c;
        c.row = static_cast<std::int32_t>(compact_bits(mo >> 1));
        c.col = static_cast<std::int32_t>(compact_bits(mo));
        // In 64 bits first: a damaged stream's range delta must not overflow the sum.
        const std::int64_t k =
            std::int64_t{prev_k} + decode_sint(dec, m.range_step[mo == prev_morton ? 1 : 0]);
        if (c.row >= grid.rows() || c.col >= grid.columns() || k > (1 << 26) || k < -(1 << 26))
            throw std::runtime_error("instances: instance " + std::to_string(j) +
                                     " lies outside the grid");
        c.k = static_cast<std::int32_t>(k);
        prev_morton = mo;
        prev_k = c.k;
        DecodedInstance inst;
        inst.word = decode_word(dec, m.word);
        if (inst.word >= words)
            throw std::runtime_error("instances: instance " + std::to_string(j) + " names word " +
                                     std::to_string(inst.word) + " of " + std::to_string(words));
        const Eigen::Vector3d p_sensor = cell_center(c, grid);
        const double step = rotation_step(p_sensor, scan, delta_m, q);
        Eigen::Vector3d w;
        for (int a = 0; a < 3; ++a) {
            const auto pred = static_cast<std::int32_t>(std::lround(prev_w[a] / step));
            // Summed in double (exact below 2^53, so the same bits as the int sum of a valid
            // stream): a damaged stream's rotation step must not overflow an int.
            w[a] = (static_cast<double>(pred) + decode_sint(dec, m.rotation[a])) * step;
        }
        prev_w = w;
        inst.T_world_word.linear() = rotation_from_vector(w);
        inst.T_world_word.translation() = transform_fixed(scan.T_world_sensor, p_sensor);
        out.push_back(inst);
        if ((j & 1023) == 0 && dec.overrun())
            throw std::runtime_error("instances: the stream ends at instance " + std::to_string(j));
    }
    if (dec.overrun()) throw std::runtime_error("instances: the stream ends before its instances");
    return out;
}

PointCloud place_instances(const DecodedAlphabet& alphabet,
                           std::span<const std::vector<DecodedInstance>> instances,
                           std::vector<std::uint32_t>* scan_of) {
    struct Entry {
        std::uint64_t voxel;
        std::uint32_t scan;
        std::uint32_t instance;
        std::uint32_t point;
        Point3f position;
    };
    std::vector<std::size_t> offset{0};
    std::vector<std::pair<std::uint32_t, std::uint32_t>> where;  // (scan, instance) in order
    for (std::size_t s = 0; s < instances.size(); ++s)
        for (std::size_t j = 0; j < instances[s].size(); ++j) {
            const auto& inst = instances[s][j];
            offset.push_back(offset.back() + alphabet.words.at(inst.word).size());
            where.emplace_back(static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(j));
        }
    std::vector<Entry> entries(offset.back());
    tbb::parallel_for(std::size_t{0}, where.size(), [&](std::size_t n) {
        const auto [s, j] = where[n];
        const DecodedInstance& inst = instances[s][j];
        const PointCloud& pts = alphabet.words[inst.word];
        for (std::size_t p = 0; p < pts.size(); ++p) {
            const Point3f x =
                transform_fixed(inst.T_world_word, pts[p].cast<double>()).cast<float>();
            entries[offset[n] + p] = {voxel_key(x, alphabet.epsilon_m), s, j,
                                      static_cast<std::uint32_t>(p), x};
        }
    });
    tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        if (a.voxel != b.voxel) return a.voxel < b.voxel;
        if (a.scan != b.scan) return a.scan < b.scan;
        if (a.instance != b.instance) return a.instance < b.instance;
        return a.point < b.point;
    });
    PointCloud out;
    if (scan_of != nullptr) scan_of->clear();
    for (std::size_t e = 0; e < entries.size(); ++e) {
        if (e > 0 && entries[e].voxel == entries[e - 1].voxel) continue;
        out.push_back(entries[e].position);
        if (scan_of != nullptr) scan_of->push_back(entries[e].scan);
    }
    return out;
}

}  // namespace recur3d::codec
