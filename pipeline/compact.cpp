// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/compact.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "stages/knn.hpp"

namespace recur3d::pipeline {
namespace {

// Decoded points so far, for "is data point i within σ_i of something decoded?". A kd-tree over
// most of them, rebuilt when the points added since outgrow half of it, and one over the rest:
// amortised O(N log N) builds whatever the number of scans.
class DecodedIndex {
public:
    void add(const PointCloud& points) {
        recent_points_.insert(recent_points_.end(), points.begin(), points.end());
        if (recent_points_.size() * 2 > main_points_.size()) {
            main_points_.insert(main_points_.end(), recent_points_.begin(), recent_points_.end());
            recent_points_.clear();
            main_ = std::make_unique<KdTree>(main_points_);
            recent_.reset();
        } else {
            recent_ = std::make_unique<KdTree>(recent_points_);
        }
    }
    bool empty() const { return main_points_.empty() && recent_points_.empty(); }
    /// Whether some decoded point lies within radius of p.
    bool within(const Point3f& p, double radius) const {
        return within(main_.get(), main_points_, p, radius) ||
               within(recent_.get(), recent_points_, p, radius);
    }

private:
    // As the metric decides (stages/metrics.cpp): the nearest point, its distance in double.
    static bool within(const KdTree* tree, const PointCloud& pts, const Point3f& p, double radius) {
        Neighbor n;
        if (tree == nullptr || !tree->nearest(p, n)) return false;
        return (p.cast<double>() - pts[n.index].cast<double>()).squaredNorm() <= radius * radius;
    }
    PointCloud main_points_, recent_points_;
    std::unique_ptr<KdTree> main_, recent_;
};

io::R3dScan scan_info(const Scan& s, double alpha, double lambda) {
    io::R3dScan r;
    r.name = s.name;
    r.T_world_sensor = s.T_world_sensor;
    r.alpha_rad = alpha;
    r.sigma_factor = lambda * std::tan(0.5 * alpha);
    r.points = s.points.size();
    return r;
}

codec::ScanFrame frame_of(const io::R3dScan& s) {
    return {s.T_world_sensor, s.alpha_rad, s.sigma_factor};
}

}  // namespace

codec::DecodedAlphabet file_alphabet(const io::R3dFile& file,
                                     const codec::DecodedAlphabet* linked) {
    if (!file.alphabet.link.empty()) {
        if (linked == nullptr)
            throw std::runtime_error("the file links its alphabet " + file.alphabet.link +
                                     ": give it with --alphabet");
        return *linked;
    }
    if (file.alphabet.words == 0) return {};
    return codec::decode_alphabet(file.alphabet.bytes, file.alphabet.words);
}

CompactResult compress_model(const CompactInput& in, const CodecConfig& config) {
    const Dataset& data = *in.data;
    if (in.sigmas.size() != data.total_points() || in.sigma_alpha.size() != data.scans.size())
        throw std::invalid_argument("compress_model: σ per point and α per scan expected");
    CompactResult out;
    io::R3dFile& f = out.file;
    f.writer = in.writer;
    f.config_yaml = in.config_yaml;
    f.quantization = config.quantization;
    f.alphabet.hash = io::content_hash(f.alphabet.bytes);
    for (std::size_t s = 0; s < data.scans.size(); ++s)
        f.scans.push_back(scan_info(data.scans[s], in.sigma_alpha[s], in.lambda));

    // 1. Alphabet and instances, then their decoded R̂ exactly as the decoder will see it.
    const bool words = in.alphabet != nullptr && !in.alphabet->words.empty() &&
                       in.model != nullptr && !in.model->instances.empty();
    codec::DecodedAlphabet alphabet;
    std::vector<std::vector<codec::DecodedInstance>> decoded(data.scans.size());
    f.instances.resize(data.scans.size());
    out.scans.resize(data.scans.size());
    if (words) {
        const double step = config.quantization.word_step_m > 0.0 ? config.quantization.word_step_m
                                                                  : 0.5 * in.epsilon_m;
        const codec::CodedAlphabet coded = codec::encode_alphabet(*in.alphabet, step, in.epsilon_m);
        f.alphabet.words = coded.words;
        f.alphabet.bytes = coded.bytes;
        f.alphabet.hash = io::content_hash(coded.bytes);
        alphabet = codec::decode_alphabet(coded.bytes, coded.words);
        std::vector<std::vector<Instance>> per_scan(data.scans.size());
        for (std::size_t j = 0; j < in.model->instances.size(); ++j)
            per_scan.at(in.instance_scan[j]).push_back(in.model->instances[j]);
        tbb::parallel_for(std::size_t{0}, data.scans.size(), [&](std::size_t s) {
            const auto frame = frame_of(f.scans[s]);
            auto& fi = f.instances[s];
            fi.count = static_cast<std::uint32_t>(per_scan[s].size());
            fi.bytes = codec::encode_instances(per_scan[s], coded.words, alphabet.delta_m, frame,
                                               config.quantization);
            decoded[s] = codec::decode_instances(fi.bytes, fi.count, coded.words, alphabet.delta_m,
                                                 frame, config.quantization);
            out.scans[s].instances = fi.count;
            out.scans[s].instance_bytes = fi.bytes.size();
        });
    }
    std::vector<std::uint32_t> instance_point_scan;
    const PointCloud instance_points =
        codec::place_instances(alphabet, decoded, &instance_point_scan);
    DecodedIndex by_instances, by_earlier_scans;
    if (!instance_points.empty()) by_instances.add(instance_points);

    // 2. Scan by scan, the points nothing decoded explains yet, coded directly.
    f.residual.resize(data.scans.size());
    std::size_t offset = 0;
    for (std::size_t s = 0; s < data.scans.size(); ++s) {
        const Scan& scan = data.scans[s];
        const std::span<const double> sigma = in.sigmas.subspan(offset, scan.points.size());
        offset += scan.points.size();
        std::vector<std::uint8_t> covered(scan.points.size(), 0);
        CompactScanReport& rep = out.scans[s];
        rep.name = scan.name;
        rep.points = scan.points.size();
        // 1 = within σ_i of an instance point, 2 = of an earlier scan's point (and no instance's).
        if (!by_instances.empty() || !by_earlier_scans.empty()) {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, covered.size(), 1024),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t i = r.begin(); i != r.end(); ++i)
                        covered[i] =
                            by_instances.within(scan.points[i], sigma[i])
                                ? 1
                                : (by_earlier_scans.within(scan.points[i], sigma[i]) ? 2 : 0);
                });
        }
        rep.covered_by_instances =
            static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 1));
        rep.covered_by_earlier =
            static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 2));
        f.residual[s] =
            codec::encode_residual(scan.points, covered, sigma, scan.T_world_sensor,
                                   f.scans[s].alpha_rad, config.residual, &rep.residual);
        rep.residual_bytes = f.residual[s].bytes();
        if (config.cross_scan && s + 1 < data.scans.size())
            by_earlier_scans.add(codec::decode_residual(f.residual[s], scan.T_world_sensor));
    }
    out.bytes = io::serialize_r3d(f, &out.sections);
    return out;
}

Dataset decompress(const io::R3dFile& file, const codec::DecodedAlphabet* linked) {
    const codec::DecodedAlphabet alphabet = file_alphabet(file, linked);
    const std::size_t n_scans = file.scans.size();
    std::vector<std::vector<codec::DecodedInstance>> instances(n_scans);
    std::vector<PointCloud> residual(n_scans);
    tbb::parallel_for(std::size_t{0}, n_scans, [&](std::size_t s) {
        const auto frame = frame_of(file.scans[s]);
        const auto& fi = file.instances[s];
        if (fi.count > 0) {
            if (alphabet.words.empty())
                throw std::runtime_error("scan " + file.scans[s].name +
                                         " has instances but the file has no words");
            instances[s] = codec::decode_instances(
                fi.bytes, fi.count, static_cast<std::uint32_t>(alphabet.words.size()),
                alphabet.delta_m, frame, file.quantization);
        }
        residual[s] = codec::decode_residual(file.residual[s], file.scans[s].T_world_sensor);
    });
    std::vector<std::uint32_t> scan_of;
    const PointCloud placed = codec::place_instances(alphabet, instances, &scan_of);
    Dataset out;
    out.scans.resize(n_scans);
    for (std::size_t s = 0; s < n_scans; ++s) {
        Scan& scan = out.scans[s];
        scan.name = file.scans[s].name;
        scan.T_world_sensor = file.scans[s].T_world_sensor;
        scan.alpha_h_rad = scan.alpha_v_rad = file.scans[s].alpha_rad;
        scan.alpha_source = "file";
    }
    for (std::size_t i = 0; i < placed.size(); ++i)
        out.scans[scan_of[i]].points.push_back(placed[i]);
    for (std::size_t s = 0; s < n_scans; ++s) {
        auto& pts = out.scans[s].points;
        pts.insert(pts.end(), residual[s].begin(), residual[s].end());
        out.scans[s].raw_points = pts.size();
    }
    return out;
}

}  // namespace recur3d::pipeline
