// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/compact.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <stdexcept>

namespace recur3d::pipeline {
namespace {

// "Is some point within r of q?" over a fixed set of points: a kd-tree laid out implicitly in
// the reordered points (the median of [b, e) at (b + e) / 2, split on the widest axis), built
// with both halves in parallel, searched near side first with an early exit. The answer is
// exact: a subtree is skipped only if the distance along the split axis alone exceeds r, and
// that part of the squared distance never exceeds the whole (round-to-nearest is monotonic).
class WithinIndex {
public:
    explicit WithinIndex(PointCloud points) : points_(std::move(points)), axis_(points_.size()) {
        build(0, points_.size());
    }
    bool within(const Point3f& q, double radius) const {
        return search(0, points_.size(), q.cast<double>(), radius * radius);
    }
    std::size_t size() const { return points_.size(); }
    /// The points (in the tree's order); the index is empty afterwards.
    PointCloud release() {
        axis_.clear();
        return std::move(points_);
    }

private:
    static constexpr std::size_t kLeaf = 12;
    static constexpr std::size_t kParallel = 8192;

    void build(std::size_t b, std::size_t e) {
        if (e - b <= kLeaf) return;
        Eigen::AlignedBox3f box;
        for (std::size_t i = b; i < e; ++i) box.extend(points_[i]);
        Eigen::Index axis = 0;
        box.sizes().maxCoeff(&axis);
        const std::size_t m = b + (e - b) / 2;
        const auto a = static_cast<int>(axis);
        std::nth_element(points_.begin() + static_cast<std::ptrdiff_t>(b),
                         points_.begin() + static_cast<std::ptrdiff_t>(m),
                         points_.begin() + static_cast<std::ptrdiff_t>(e),
                         [a](const Point3f& x, const Point3f& y) { return x[a] < y[a]; });
        axis_[m] = static_cast<std::uint8_t>(a);
        if (e - b >= kParallel)
            tbb::parallel_invoke([&] { build(b, m); }, [&] { build(m + 1, e); });
        else {
            build(b, m);
            build(m + 1, e);
        }
    }
    bool search(std::size_t b, std::size_t e, const Eigen::Vector3d& q, double r2) const {
        while (e - b > kLeaf) {
            const std::size_t m = b + (e - b) / 2;
            const Eigen::Vector3d p = points_[m].cast<double>();
            if ((p - q).squaredNorm() <= r2) return true;
            const int a = axis_[m];
            const double d = q[a] - p[a];
            const bool left_first = d < 0.0;
            // The far side, only if the split plane is within r.
            if (d * d <= r2 && (left_first ? search(m + 1, e, q, r2) : search(b, m, q, r2)))
                return true;
            if (left_first)
                e = m;
            else
                b = m + 1;
        }
        for (std::size_t i = b; i < e; ++i)
            if ((points_[i].cast<double>() - q).squaredNorm() <= r2) return true;
        return false;
    }

    PointCloud points_;
    std::vector<std::uint8_t> axis_;  // split axis of the node whose median is at index i
};

// Decoded points so far, for "is data point i within σ_i of something decoded?": the
// logarithmic method (Bentley & Saxe) over WithinIndex trees. Each scan's points enter as a new
// block; while the block before is not larger, the two merge and are indexed anew. So a point
// is indexed O(log S) times over S scans and a query visits O(log S) trees. The answer does
// not depend on how the points are split into blocks.
class DecodedIndex {
public:
    void add(const PointCloud& points) {
        if (points.empty()) return;
        PointCloud merged = points;
        while (!blocks_.empty() && blocks_.back()->size() <= merged.size()) {
            PointCloud older = blocks_.back()->release();
            older.insert(older.end(), merged.begin(), merged.end());
            merged = std::move(older);
            blocks_.pop_back();
        }
        blocks_.push_back(std::make_unique<WithinIndex>(std::move(merged)));
    }
    bool empty() const { return blocks_.empty(); }
    /// Whether some decoded point lies within radius of p (as stages/metrics.cpp decides: the
    /// distance in double).
    bool within(const Point3f& p, double radius) const {
        for (const auto& b : blocks_)
            if (b->within(p, radius)) return true;
        return false;
    }

private:
    std::vector<std::unique_ptr<WithinIndex>> blocks_;  // sizes strictly decreasing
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

// A scan's instances coded, their points as the decoder will place them, and per data point
// what explains it before the residual: 1 = within σ_i of one of those points, 2 = of an
// earlier scan's decoded point (`earlier`, may be null) and of no instance point, 0 = nothing.
struct InstancePart {
    io::R3dInstances record;
    PointCloud placed;
    std::vector<std::uint8_t> covered;
};

InstancePart code_instances(const Scan& scan,
                            std::span<const double> sigma,
                            const codec::ScanFrame& frame,
                            const codec::DecodedAlphabet& alphabet,
                            const codec::InstanceQuantization& quantization,
                            std::span<const Instance> instances,
                            const DecodedIndex* earlier,
                            const SphericalBuckets* buckets = nullptr) {
    InstancePart part;
    DecodedIndex own;
    if (!instances.empty()) {
        if (alphabet.words.empty())
            throw std::invalid_argument("coding a scan: instances without an alphabet");
        const auto words = static_cast<std::uint32_t>(alphabet.words.size());
        part.record.count = static_cast<std::uint32_t>(instances.size());
        part.record.bytes =
            codec::encode_instances(instances, words, alphabet.delta_m, frame, quantization);
        const std::vector<std::vector<codec::DecodedInstance>> decoded{codec::decode_instances(
            part.record.bytes, part.record.count, words, alphabet.delta_m, frame, quantization)};
        part.placed = codec::place_instances(alphabet, decoded, nullptr);
    }
    part.covered.assign(scan.points.size(), 0);
    const bool with_earlier = earlier != nullptr && !earlier->empty();
    if (buckets != nullptr && !with_earlier) {
        // From each instance point to the data points within their σ of it: the same test as
        // DecodedIndex::within's (the squared distance in double against σ_i²), the other way
        // round, without a tree of the instance points.
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, part.placed.size(), 256),
            [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t k = r.begin(); k != r.end(); ++k) {
                    const Eigen::Vector3d d = part.placed[k].cast<double>();
                    buckets->for_each_near(
                        part.placed[k], 1.0, [&](const SphericalBuckets::Entry& e) {
                            if ((d - e.point.cast<double>()).squaredNorm() <= e.sigma * e.sigma)
                                std::atomic_ref<std::uint8_t>(part.covered[e.index])
                                    .store(1, std::memory_order_relaxed);
                        });
                }
            });
        return part;
    }
    own.add(part.placed);
    if (!own.empty() || with_earlier) {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, part.covered.size(), 1024),
            [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i)
                    part.covered[i] =
                        own.within(scan.points[i], sigma[i])
                            ? 1
                            : (with_earlier && earlier->within(scan.points[i], sigma[i]) ? 2 : 0);
            });
    }
    return part;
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

struct CompactEncoder::State {
    CodecConfig config;
    CompactResult out;
    codec::DecodedAlphabet alphabet;  // as the decoder sees it
    DecodedIndex earlier;             // decoded points of the scans coded so far
    // The last scan's decoded points (its residual's, then its instances'), kept until a next
    // scan needs them: the last scan of a file is never indexed for nothing, and a distributed
    // coder indexes them after the coded bytes went out, off the chain between scans.
    bool pending = false;
    PointCloud pending_decoded;
    // Decoded points of the scans appended by add_scan_marked / add_coded_scan since the last
    // consolidate(), one cloud a scan, also indexed on their own (distributed coding).
    std::vector<PointCloud> recent_points;
    DecodedIndex recent;
    void add_recent(PointCloud points) {
        recent.add(points);
        recent_points.push_back(std::move(points));
    }
    // Codes the scan's points whose `covered` flag is 0 as its residual, and keeps its decoded
    // points (the residual's, then `placed`) pending for the next scan's cross-scan test.
    void code_residual(const Scan& scan,
                       std::span<const std::uint8_t> covered,
                       std::span<const double> sigma,
                       double alpha_rad,
                       CompactScanReport& rep,
                       std::span<const Point3f> placed) {
        PointCloud decoded;
        out.file.residual.push_back(codec::encode_residual(
            scan.points, covered, sigma, scan.T_world_sensor, alpha_rad, config.residual,
            &rep.residual, config.cross_scan ? &decoded : nullptr));
        rep.residual_bytes = out.file.residual.back().bytes();
        if (!config.cross_scan) return;
        decoded.insert(decoded.end(), placed.begin(), placed.end());
        pending = true;
        pending_decoded = std::move(decoded);
    }
    // The pending scan's points among the recent ones (distributed coding).
    void flush_pending() {
        if (!pending) return;
        pending = false;
        add_recent(std::move(pending_decoded));
        pending_decoded = {};
    }
};

CompactEncoder::CompactEncoder(const CodecConfig& config,
                               std::string writer,
                               std::string config_yaml)
    : state_(std::make_unique<State>()) {
    state_->config = config;
    io::R3dFile& f = state_->out.file;
    f.writer = std::move(writer);
    f.config_yaml = std::move(config_yaml);
    f.quantization = config.quantization;
    f.alphabet.hash = io::content_hash(f.alphabet.bytes);
}

CompactEncoder::~CompactEncoder() = default;

void CompactEncoder::set_alphabet(const Alphabet& alphabet, double epsilon_m) {
    State& st = *state_;
    if (!st.out.file.scans.empty())
        throw std::logic_error("CompactEncoder: the alphabet goes before the scans");
    if (alphabet.words.empty()) return;
    const double step = st.config.quantization.word_step_m > 0.0
                            ? st.config.quantization.word_step_m
                            : 0.5 * epsilon_m;
    const codec::CodedAlphabet coded = codec::encode_alphabet(alphabet, step, epsilon_m);
    st.out.file.alphabet.words = coded.words;
    st.out.file.alphabet.bytes = coded.bytes;
    st.out.file.alphabet.hash = io::content_hash(coded.bytes);
    st.alphabet = codec::decode_alphabet(coded.bytes, coded.words);
}

const CompactScanReport& CompactEncoder::add_scan(const Scan& scan,
                                                  std::span<const double> sigma,
                                                  double alpha_rad,
                                                  double lambda,
                                                  std::span<const Instance> instances) {
    State& st = *state_;
    io::R3dFile& f = st.out.file;
    if (sigma.size() != scan.points.size())
        throw std::invalid_argument("CompactEncoder::add_scan: one σ per point expected");
    consolidate();
    f.scans.push_back(scan_info(scan, alpha_rad, lambda));
    const codec::ScanFrame frame = frame_of(f.scans.back());
    CompactScanReport& rep = st.out.scans.emplace_back();
    rep.name = scan.name;
    rep.points = scan.points.size();

    InstancePart part = code_instances(scan, sigma, frame, st.alphabet, st.config.quantization,
                                       instances, &st.earlier);
    rep.instances = part.record.count;
    rep.instance_bytes = part.record.bytes.size();
    f.instances.push_back(std::move(part.record));
    const std::vector<std::uint8_t>& covered = part.covered;
    rep.covered_by_instances =
        static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 1));
    rep.covered_by_earlier =
        static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 2));
    const PointCloud& placed = part.placed;
    st.code_residual(scan, covered, sigma, alpha_rad, rep, placed);
    return rep;
}

CompactEncoder::EarlierMarks CompactEncoder::mark_earlier(const Scan& scan,
                                                          std::span<const double> sigma) {
    consolidate();
    State& st = *state_;
    if (sigma.size() != scan.points.size())
        throw std::invalid_argument("CompactEncoder::mark_earlier: one σ per point expected");
    EarlierMarks m;
    m.scans = st.out.file.scans.size();
    m.covered.assign(scan.points.size(), 0);
    if (!st.earlier.empty())
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.covered.size(), 1024),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                  m.covered[i] =
                                      st.earlier.within(scan.points[i], sigma[i]) ? 2 : 0;
                          });
    return m;
}

// Keep in step with add_scan (the no-instance case): the MPI identity tests compare the files.
const CompactScanReport& CompactEncoder::add_scan_marked(const Scan& scan,
                                                         std::span<const double> sigma,
                                                         double alpha_rad,
                                                         double lambda,
                                                         EarlierMarks marks) {
    State& st = *state_;
    io::R3dFile& f = st.out.file;
    st.flush_pending();
    if (sigma.size() != scan.points.size() || marks.covered.size() != scan.points.size())
        throw std::invalid_argument("CompactEncoder::add_scan_marked: one σ and mark per point");
    if (marks.scans + st.recent_points.size() != f.scans.size() && st.config.cross_scan)
        throw std::logic_error("CompactEncoder::add_scan_marked: consolidated since the marks");
    f.scans.push_back(scan_info(scan, alpha_rad, lambda));
    CompactScanReport& rep = st.out.scans.emplace_back();
    rep.name = scan.name;
    rep.points = scan.points.size();
    f.instances.emplace_back();
    std::vector<std::uint8_t> covered = std::move(marks.covered);
    // A point is within σ_i of the decoded points if it is of the part tested before or of the
    // part added since: the same answer as one test against all of them.
    if (!st.recent.empty())
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, covered.size(), 1024),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                  if (covered[i] == 0 && st.recent.within(scan.points[i], sigma[i]))
                                      covered[i] = 2;
                          });
    rep.covered_by_earlier =
        static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 2));
    st.code_residual(scan, covered, sigma, alpha_rad, rep, {});
    return rep;
}

void CompactEncoder::add_coded_scan(io::R3dScan info,
                                    codec::ResidualScan residual,
                                    CompactScanReport report) {
    State& st = *state_;
    io::R3dFile& f = st.out.file;
    st.flush_pending();
    f.scans.push_back(std::move(info));
    f.instances.emplace_back();
    f.residual.push_back(std::move(residual));
    st.out.scans.push_back(std::move(report));
    if (st.config.cross_scan)
        st.add_recent(codec::decode_residual(f.residual.back(), f.scans.back().T_world_sensor));
}

CodedScan code_scan_alone(const Scan& scan,
                          std::span<const double> sigmas,
                          double alpha_rad,
                          double lambda,
                          const CodecConfig& config,
                          const codec::DecodedAlphabet* alphabet,
                          std::span<const Instance> instances,
                          std::optional<std::size_t> beat_bytes,
                          const SphericalBuckets* buckets,
                          codec::ResidualReuse* reuse,
                          const std::function<void(double)>& on_priced) {
    if (sigmas.size() != scan.points.size())
        throw std::invalid_argument("code_scan_alone: one σ per point expected");
    CodedScan c;
    c.info = scan_info(scan, alpha_rad, lambda);
    c.report.name = scan.name;
    c.report.points = scan.points.size();
    std::vector<std::uint8_t> covered;
    if (instances.empty()) {
        covered.assign(scan.points.size(), 0);
    } else {
        if (alphabet == nullptr)
            throw std::invalid_argument("code_scan_alone: instances without an alphabet");
        InstancePart part = code_instances(scan, sigmas, frame_of(c.info), *alphabet,
                                           config.quantization, instances, nullptr, buckets);
        c.instances = std::move(part.record);
        c.report.instances = c.instances.count;
        c.report.instance_bytes = c.instances.bytes.size();
        covered = std::move(part.covered);
        c.report.covered_by_instances =
            static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 1));
    }
    const double give_up_bits = beat_bytes ? 8.0 * (static_cast<double>(*beat_bytes) -
                                                    static_cast<double>(c.instances.bytes.size()))
                                           : std::numeric_limits<double>::infinity();
    c.residual = codec::encode_residual(scan.points, covered, sigmas, scan.T_world_sensor,
                                        alpha_rad, config.residual, &c.report.residual, nullptr,
                                        give_up_bits, reuse, on_priced);
    c.report.residual_bytes = c.residual.bytes();
    return c;
}

void CompactEncoder::add_coded_scan(CodedScan scan) {
    State& st = *state_;
    if (scan.instances.count > 0 && st.alphabet.words.empty())
        throw std::invalid_argument(
            "CompactEncoder::add_coded_scan: instances without an alphabet");
    if (scan.instances.count > 0 && st.config.cross_scan)
        throw std::logic_error(
            "CompactEncoder::add_coded_scan: a scan with instances cannot join a file with the "
            "cross-scan test (its instance points would be needed)");
    add_coded_scan(std::move(scan.info), std::move(scan.residual), std::move(scan.report));
    st.out.file.instances.back() = std::move(scan.instances);
}

const codec::DecodedAlphabet& CompactEncoder::alphabet() const { return state_->alphabet; }

void CompactEncoder::consolidate() {
    State& st = *state_;
    for (const PointCloud& p : st.recent_points) st.earlier.add(p);
    if (st.pending) st.earlier.add(st.pending_decoded);
    st.pending = false;
    st.pending_decoded = {};
    st.recent_points.clear();
    st.recent = DecodedIndex{};
}

const CompactResult& CompactEncoder::so_far() const { return state_->out; }

CompactResult CompactEncoder::finish() {
    CompactResult out = std::move(state_->out);
    out.bytes = io::serialize_r3d(out.file, &out.sections);
    return out;
}

CompactResult compress_model(const CompactInput& in, const CodecConfig& config) {
    const Dataset& data = *in.data;
    if (in.sigmas.size() != data.total_points() || in.sigma_alpha.size() != data.scans.size())
        throw std::invalid_argument("compress_model: σ per point and α per scan expected");
    CompactEncoder encoder(config, in.writer, in.config_yaml);
    const bool words = in.alphabet != nullptr && !in.alphabet->words.empty() &&
                       in.model != nullptr && !in.model->instances.empty();
    std::vector<std::vector<Instance>> per_scan(data.scans.size());
    if (words) {
        encoder.set_alphabet(*in.alphabet, in.epsilon_m);
        for (std::size_t j = 0; j < in.model->instances.size(); ++j)
            per_scan.at(in.instance_scan[j]).push_back(in.model->instances[j]);
    }
    std::size_t offset = 0;
    for (std::size_t s = 0; s < data.scans.size(); ++s) {
        const Scan& scan = data.scans[s];
        encoder.add_scan(scan, in.sigmas.subspan(offset, scan.points.size()), in.sigma_alpha[s],
                         in.lambda, per_scan[s]);
        offset += scan.points.size();
    }
    return encoder.finish();
}

Dataset decompress(const io::R3dFile& file, const codec::DecodedAlphabet* linked) {
    const codec::DecodedAlphabet alphabet = file_alphabet(file, linked);
    const std::size_t n_scans = file.scans.size();
    Dataset out;
    out.scans.resize(n_scans);
    // Scans decode independently (each its instances, placed and thinned by themselves, then its
    // residual): in parallel, each into its own slot.
    tbb::parallel_for(std::size_t{0}, n_scans, [&](std::size_t s) {
        const io::R3dScan& info = file.scans[s];
        Scan& scan = out.scans[s];
        scan.name = info.name;
        scan.T_world_sensor = info.T_world_sensor;
        scan.alpha_h_rad = scan.alpha_v_rad = info.alpha_rad;
        scan.alpha_source = "file";
        const auto& fi = file.instances[s];
        if (fi.count > 0) {
            if (alphabet.words.empty())
                throw std::runtime_error("scan " + info.name +
                                         " has instances but the file has no words");
            const std::vector<std::vector<codec::DecodedInstance>> decoded{codec::decode_instances(
                fi.bytes, fi.count, static_cast<std::uint32_t>(alphabet.words.size()),
                alphabet.delta_m, frame_of(info), file.quantization)};
            scan.points = codec::place_instances(alphabet, decoded, nullptr);
        }
        const PointCloud residual = codec::decode_residual(file.residual[s], info.T_world_sensor);
        scan.points.insert(scan.points.end(), residual.begin(), residual.end());
        scan.raw_points = scan.points.size();
    });
    return out;
}

}  // namespace recur3d::pipeline
