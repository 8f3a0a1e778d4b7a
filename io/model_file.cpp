// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/model_file.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "io/hdf5.hpp"

namespace recur3d::io {
namespace {

std::vector<double> pose_rows(const Eigen::Isometry3d& T) {
    std::vector<double> v(16);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) v[static_cast<std::size_t>(4 * r + c)] = T.matrix()(r, c);
    return v;
}

Eigen::Isometry3d pose_from(const double* rowmajor) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) T.matrix()(r, c) = rowmajor[4 * r + c];
    return T;
}

void write_coverage(H5File& f, const std::string& group, const CoverageAt& c) {
    f.create_group(group);
    f.write_attr_double(group, "sigma_factor", c.sigma_factor);
    f.write_attr_uint64(group, "inliers", c.inliers);
    f.write_attr_uint64(group, "outliers", c.outliers);
    f.write_attr_double(group, "inlier_rate", c.inlier_rate);
    f.write_attr_double(group, "outlier_rate", c.outlier_rate);
}

CoverageAt read_coverage(const H5File& f, const std::string& group) {
    CoverageAt c;
    c.sigma_factor = f.read_attr_double(group, "sigma_factor");
    c.inliers = f.read_attr_uint64(group, "inliers");
    c.outliers = f.read_attr_uint64(group, "outliers");
    c.inlier_rate = f.read_attr_double(group, "inlier_rate");
    c.outlier_rate = f.read_attr_double(group, "outlier_rate");
    return c;
}

/// The scalar fields of Metrics and ReductionReport, listed once for the writer and the reader.
template <class F>
void metric_fields(Metrics& x, F&& f) {
    f("alphabet_size", x.alphabet_size);
    f("instances", x.instances);
    f("word_points", x.word_points);
    f("data_points", x.data_points);
    f("sparse_data_points", x.sparse_data_points);
    f("reconstruction_points", x.reconstruction_points);
    f("model_bytes", x.model_bytes);
    f("original_bytes", x.original_bytes);
    f("compression_rate", x.compression_rate);
    f("model_gzip_bytes", x.model_gzip_bytes);
    f("original_gzip_bytes", x.original_gzip_bytes);
    f("gzip_rate", x.gzip_rate);
    f("ceiling_inlier_rate", x.ceiling_inlier_rate);
    f("ceiling_inlier_rate_2sigma", x.ceiling_inlier_rate_2sigma);
}

template <class F>
void reduction_fields(ReductionReport& r, F&& f) {
    f("evaluated", r.evaluated);
    f("removed", r.removed);
    f("instances_before", r.instances_before);
    f("instances_after", r.instances_after);
    f("reconstruction_before", r.reconstruction_before);
    f("reconstruction_after", r.reconstruction_after);
    f("covered_before", r.covered_before);
    f("covered_after", r.covered_after);
    f("explained_before", r.explained_before);
    f("explained_after", r.explained_after);
    f("log_likelihood_before", r.log_likelihood_before);
    f("log_likelihood_after", r.log_likelihood_after);
    f("bic_before", r.bic_before);
    f("bic_after", r.bic_after);
}

struct AttrWriter {
    H5File& f;
    const char* group;
    void operator()(const char* name, double v) const { f.write_attr_double(group, name, v); }
    void operator()(const char* name, std::uint64_t v) const {
        f.write_attr_uint64(group, name, v);
    }
};

struct AttrReader {
    const H5File& f;
    const char* group;
    void operator()(const char* name, double& v) const { v = f.read_attr_double(group, name); }
    void operator()(const char* name, std::uint64_t& v) const {
        v = f.read_attr_uint64(group, name);
    }
};

void write_alphabet(H5File& f, const Alphabet& a) {
    f.create_group("alphabet");
    f.write_attr_double("alphabet", "delta_m", a.delta_m);
    f.write_attr_int64("alphabet", "patch_size", a.patch_size);
    f.write_attr_uint64("alphabet", "words", a.words.size());
    f.write_attr_string("alphabet", "units", "word points in metres, in each word's own frame");
    const std::size_t p2 =
        static_cast<std::size_t>(a.patch_size) * static_cast<std::size_t>(a.patch_size);
    std::vector<float> descriptors;
    std::vector<std::uint64_t> offsets{0};
    std::vector<float> points;
    std::vector<std::uint32_t> source_scan, source_feature;
    for (const Word& w : a.words) {
        if (w.descriptor.size() != p2)
            throw std::runtime_error("model file " + f.path() + ": a word's descriptor has " +
                                     std::to_string(w.descriptor.size()) + " values, expected " +
                                     std::to_string(p2));
        descriptors.insert(descriptors.end(), w.descriptor.begin(), w.descriptor.end());
        for (const Point3f& p : w.points) points.insert(points.end(), {p.x(), p.y(), p.z()});
        offsets.push_back(offsets.back() + w.points.size());
        source_scan.push_back(w.source_scan);
        source_feature.push_back(w.source_feature);
    }
    f.write_2d<float>("alphabet/descriptors", descriptors, a.words.size(), p2);
    f.write_1d("alphabet/point_offsets", offsets);
    f.write_2d<float>("alphabet/points", points, points.size() / 3, 3);
    f.write_1d("alphabet/source_scan", source_scan);
    f.write_1d("alphabet/source_feature", source_feature);
}

// Largest patch side a descriptor may have (features.descriptor.patch_size is in 2..64).
constexpr std::int64_t kMaxPatchSize = 64;

bool finite_pose(const double* rowmajor) {
    for (int i = 0; i < 12; ++i)
        if (!std::isfinite(rowmajor[i])) return false;
    return rowmajor[12] == 0.0 && rowmajor[13] == 0.0 && rowmajor[14] == 0.0 && rowmajor[15] == 1.0;
}

Alphabet read_alphabet_group(const H5File& f) {
    Alphabet a;
    a.delta_m = f.read_attr_double("alphabet", "delta_m");
    const std::int64_t patch = f.read_attr_int64("alphabet", "patch_size");
    const auto n = f.read_attr_uint64("alphabet", "words");
    if (!(a.delta_m > 0.0 && std::isfinite(a.delta_m)))
        throw std::runtime_error(f.path() +
                                 ": alphabet: delta_m must be a finite length > 0, found " +
                                 std::to_string(a.delta_m));
    if (patch < 1 || patch > kMaxPatchSize)
        throw std::runtime_error(f.path() + ": alphabet: patch_size must be in 1.." +
                                 std::to_string(kMaxPatchSize) + ", found " +
                                 std::to_string(patch));
    if (n >= 0xFFFFFFFFULL)
        throw std::runtime_error(f.path() + ": alphabet: words must be below 2^32 - 1, found " +
                                 std::to_string(n));
    a.patch_size = static_cast<int>(patch);
    const std::size_t p2 =
        static_cast<std::size_t>(a.patch_size) * static_cast<std::size_t>(a.patch_size);
    const auto desc = f.read_2d<float>("alphabet/descriptors", n, p2);
    const auto offsets = f.read_1d<std::uint64_t>("alphabet/point_offsets");
    const auto points = f.read_2d<float>("alphabet/points", kAnyExtent, 3);
    const auto scans = f.read_1d<std::uint32_t>("alphabet/source_scan");
    const auto feats = f.read_1d<std::uint32_t>("alphabet/source_feature");
    if (offsets.size() != n + 1 || scans.size() != n || feats.size() != n || offsets.front() != 0 ||
        offsets.back() != points.rows)
        throw std::runtime_error(f.path() + ": alphabet: point_offsets, source_scan or " +
                                 "source_feature do not match " + std::to_string(n) +
                                 " words and " + std::to_string(points.rows) + " points");
    // The whole index array before any of it is used: ascending, so every word's range lies
    // inside the points (the first is 0 and the last the point count, checked above).
    for (std::size_t w = 0; w < n; ++w)
        if (offsets[w + 1] < offsets[w])
            throw std::runtime_error(
                f.path() + ": alphabet/point_offsets is not ascending (entry " +
                std::to_string(w + 1) + " = " + std::to_string(offsets[w + 1]) + " < " +
                std::to_string(offsets[w]) + ")");
    for (const float v : points.values)
        if (!std::isfinite(v))
            throw std::runtime_error(f.path() + ": alphabet/points: expected finite coordinates");
    a.words.resize(n);
    for (std::size_t w = 0; w < n; ++w) {
        Word& word = a.words[w];
        word.descriptor.assign(desc.values.begin() + static_cast<std::ptrdiff_t>(w * p2),
                               desc.values.begin() + static_cast<std::ptrdiff_t>((w + 1) * p2));
        word.points.reserve(static_cast<std::size_t>(offsets[w + 1] - offsets[w]));
        for (auto i = offsets[w]; i < offsets[w + 1]; ++i)
            word.points.emplace_back(points.values[3 * i], points.values[3 * i + 1],
                                     points.values[3 * i + 2]);
        word.source_scan = scans[w];
        word.source_feature = feats[w];
    }
    return a;
}

void write_history(H5File& f, const std::vector<RoundRecord>& history) {
    f.create_group("history");
    std::vector<std::uint64_t> round, cand, asize, k, inst, rsize, fails;
    std::vector<double> bic, lnl;
    std::vector<std::int64_t> acc;
    for (const RoundRecord& r : history) {
        round.push_back(r.round);
        cand.push_back(r.candidates_done);
        asize.push_back(r.alphabet_size);
        bic.push_back(r.bic);
        lnl.push_back(r.log_likelihood);
        k.push_back(r.k);
        inst.push_back(r.instances);
        rsize.push_back(r.reconstruction_size);
        acc.push_back(r.accepted_feature);
        fails.push_back(r.failures_in_a_row);
    }
    f.write_1d("history/round", round);
    f.write_1d("history/candidates_done", cand);
    f.write_1d("history/alphabet_size", asize);
    f.write_1d("history/bic", bic);
    f.write_1d("history/log_likelihood", lnl);
    f.write_1d("history/k", k);
    f.write_1d("history/instances", inst);
    f.write_1d("history/reconstruction_size", rsize);
    f.write_1d("history/accepted_feature", acc);
    f.write_1d("history/failures_in_a_row", fails);
}

std::vector<RoundRecord> read_history(const H5File& f) {
    const auto round = f.read_1d<std::uint64_t>("history/round");
    const auto cand = f.read_1d<std::uint64_t>("history/candidates_done");
    const auto asize = f.read_1d<std::uint64_t>("history/alphabet_size");
    const auto bic = f.read_1d<double>("history/bic");
    const auto lnl = f.read_1d<double>("history/log_likelihood");
    const auto k = f.read_1d<std::uint64_t>("history/k");
    const auto inst = f.read_1d<std::uint64_t>("history/instances");
    const auto rsize = f.read_1d<std::uint64_t>("history/reconstruction_size");
    const auto acc = f.read_1d<std::int64_t>("history/accepted_feature");
    const auto fails = f.read_1d<std::uint64_t>("history/failures_in_a_row");
    const std::size_t rows = round.size();
    for (std::size_t n : {cand.size(), asize.size(), bic.size(), lnl.size(), k.size(), inst.size(),
                          rsize.size(), acc.size(), fails.size()})
        if (n != rows) throw std::runtime_error(f.path() + ": history columns differ in length");
    std::vector<RoundRecord> history;
    for (std::size_t i = 0; i < rows; ++i)
        history.push_back(RoundRecord{round[i], cand[i], asize[i], bic[i], lnl[i], k[i], inst[i],
                                      rsize[i], acc[i], fails[i]});
    return history;
}

}  // namespace

void write_model_file(const std::string& path, const ModelFile& m) {
    H5File f = H5File::create(path);
    write_format(f, kModelFormat, kModelFormatVersion);
    f.write_attr_string("/", "command", m.command);
    f.write_attr_string("/", "config", m.config_yaml);
    f.write_attr_string("/", "input_name", m.input_name);
    f.write_attr_string("/", "input_path", m.input_path);
    f.write_attr_uint64("/", "input_hash", m.input_hash);
    f.write_attr_uint64("/", "input_points", m.input_points);
    f.write_attr_uint64("/", "seed", m.seed);
    f.write_attr_double("/", "bic", m.bic);
    f.write_attr_double("/", "log_likelihood", m.log_likelihood);

    write_alphabet(f, m.alphabet);

    f.create_group("model");
    f.write_attr_double("model", "epsilon_m", m.epsilon_m);
    f.write_attr_string("model", "units", "T_world_word: row-major 4x4, metres");
    std::vector<std::uint32_t> word, feature;
    std::vector<double> poses;
    for (const Instance& inst : m.model.instances) {
        word.push_back(inst.word);
        feature.push_back(inst.feature);
        const auto rows = pose_rows(inst.T_world_word);
        poses.insert(poses.end(), rows.begin(), rows.end());
    }
    f.write_1d("model/word", word);
    f.write_1d("model/feature", feature);
    f.write_2d<double>("model/T_world_word", poses, m.model.instances.size(), 16);

    write_history(f, m.history);
    f.write_1d("history/accepted_features", m.accepted_features);

    if (m.has_metrics) {
        f.create_group("metrics");
        Metrics x = m.metrics;
        metric_fields(x, AttrWriter{f, "metrics"});
        write_coverage(f, "metrics/at_sigma", x.at_sigma);
        write_coverage(f, "metrics/at_2sigma", x.at_2sigma);
    }
    if (m.has_reduction) {
        f.create_group("reduction");
        ReductionReport r = m.reduction;
        reduction_fields(r, AttrWriter{f, "reduction"});
    }
    f.create_group("timings");
    f.write_attr_string("timings", "units", "seconds of wall time per stage");
    for (const auto& [stage, seconds] : m.timings_s) f.write_attr_double("timings", stage, seconds);
    std::string order;
    for (const auto& [stage, seconds] : m.timings_s) order += (order.empty() ? "" : ",") + stage;
    f.write_attr_string("timings", "order", order);
    f.commit();
}

namespace {

// The root attributes, /alphabet and ε: the part of a model file read_model_alphabet reads.
ModelFile read_model_head(const H5File& f, const std::string& path) {
    check_format(f, kModelFormat, kModelFormatVersion);
    ModelFile m;
    m.command = f.read_attr_string("/", "command");
    m.config_yaml = f.read_attr_string("/", "config");
    m.input_name = f.read_attr_string("/", "input_name");
    m.input_path = f.read_attr_string("/", "input_path");
    m.input_hash = f.read_attr_uint64("/", "input_hash");
    m.input_points = f.read_attr_uint64("/", "input_points");
    m.seed = f.read_attr_uint64("/", "seed");
    m.bic = f.read_attr_double("/", "bic");
    m.log_likelihood = f.read_attr_double("/", "log_likelihood");
    m.alphabet = read_alphabet_group(f);

    m.epsilon_m = f.read_attr_double("model", "epsilon_m");
    if (!(m.epsilon_m > 0.0 && std::isfinite(m.epsilon_m)))
        throw std::runtime_error(path + ": model: epsilon_m must be a finite length > 0, found " +
                                 std::to_string(m.epsilon_m));
    return m;
}

}  // namespace

ModelFile read_model_alphabet(const std::string& path) {
    return read_model_head(H5File::open_read(path), path);
}

ModelFile read_model_file(const std::string& path) {
    const H5File f = H5File::open_read(path);
    ModelFile m = read_model_head(f, path);
    const auto word = f.read_1d<std::uint32_t>("model/word");
    const auto feature = f.read_1d<std::uint32_t>("model/feature");
    const auto poses = f.read_2d<double>("model/T_world_word", word.size(), 16);
    if (feature.size() != word.size())
        throw std::runtime_error(path + ": model/feature has " + std::to_string(feature.size()) +
                                 " entries, model/word " + std::to_string(word.size()));
    m.model.instances.resize(word.size());
    for (std::size_t i = 0; i < word.size(); ++i) {
        if (word[i] >= m.alphabet.words.size())
            throw std::runtime_error(path + ": model/word[" + std::to_string(i) +
                                     "] = " + std::to_string(word[i]) + " but the alphabet has " +
                                     std::to_string(m.alphabet.words.size()) + " words");
        if (!finite_pose(&poses.values[16 * i]))
            throw std::runtime_error(path + ": model/T_world_word[" + std::to_string(i) +
                                     "]: expected a finite rigid transform with last row 0 0 0 1");
        m.model.instances[i] = Instance{word[i], pose_from(&poses.values[16 * i]), feature[i]};
    }

    m.history = read_history(f);
    m.accepted_features = f.read_1d<std::uint32_t>("history/accepted_features");

    m.has_metrics = f.has("metrics");
    if (m.has_metrics) {
        metric_fields(m.metrics, AttrReader{f, "metrics"});
        m.metrics.at_sigma = read_coverage(f, "metrics/at_sigma");
        m.metrics.at_2sigma = read_coverage(f, "metrics/at_2sigma");
    }
    m.has_reduction = f.has("reduction");
    if (m.has_reduction) reduction_fields(m.reduction, AttrReader{f, "reduction"});
    const std::string order = f.read_attr_string("timings", "order");
    std::size_t start = 0;
    while (start < order.size()) {
        auto comma = order.find(',', start);
        if (comma == std::string::npos) comma = order.size();
        const std::string stage = order.substr(start, comma - start);
        m.timings_s.emplace_back(stage, f.read_attr_double("timings", stage));
        start = comma + 1;
    }
    return m;
}

Alphabet read_alphabet(const std::string& path) {
    const H5File f = H5File::open_read(path);
    check_format(f, kModelFormat, kModelFormatVersion);
    return read_alphabet_group(f);
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
    H5File f = H5File::create(path);
    write_format(f, kCheckpointFormat, kCheckpointFormatVersion);
    f.write_attr_string("/", "config", c.config_yaml);
    f.write_attr_string("/", "input_path", c.input_path);
    f.write_attr_uint64("/", "input_hash", c.input_hash);
    f.write_attr_uint64("/", "seed", c.seed);
    f.write_attr_uint64("/", "round", c.progress.round);
    f.write_attr_uint64("/", "candidates_done", c.progress.candidates_done);
    f.write_attr_uint64("/", "failures_in_a_row", c.progress.failures_in_a_row);
    write_history(f, c.history);
    f.write_1d("history/accepted_features", c.accepted_features);
    f.commit();
}

Checkpoint read_checkpoint(const std::string& path) {
    const H5File f = H5File::open_read(path);
    check_format(f, kCheckpointFormat, kCheckpointFormatVersion);
    Checkpoint c;
    c.config_yaml = f.read_attr_string("/", "config");
    c.input_path = f.read_attr_string("/", "input_path");
    c.input_hash = f.read_attr_uint64("/", "input_hash");
    c.seed = f.read_attr_uint64("/", "seed");
    c.progress.round = f.read_attr_uint64("/", "round");
    c.progress.candidates_done = f.read_attr_uint64("/", "candidates_done");
    c.progress.failures_in_a_row = f.read_attr_uint64("/", "failures_in_a_row");
    c.history = read_history(f);
    c.accepted_features = f.read_1d<std::uint32_t>("history/accepted_features");
    std::size_t accepted_rounds = 0;
    for (const RoundRecord& r : c.history) accepted_rounds += r.accepted_feature >= 0 ? 1 : 0;
    if (c.history.empty() || c.history.back().round != c.progress.round ||
        accepted_rounds != c.accepted_features.size())
        throw std::runtime_error(
            path + ": checkpoint is inconsistent (history of " + std::to_string(c.history.size()) +
            " rounds, round attribute " + std::to_string(c.progress.round) + ", " +
            std::to_string(c.accepted_features.size()) + " accepted features)");
    // The counters a resumed run continues from: rounds numbered 0, 1, 2, …, candidates counted
    // up to the last record, the accepted features those of the history in order.
    std::size_t k = 0;
    for (std::size_t i = 0; i < c.history.size(); ++i) {
        const RoundRecord& r = c.history[i];
        const std::string row = path + ": history row " + std::to_string(i);
        if (r.round != i)
            throw std::runtime_error(row + ": expected round " + std::to_string(i) + ", found " +
                                     std::to_string(r.round));
        if (i > 0 && r.candidates_done < c.history[i - 1].candidates_done)
            throw std::runtime_error(row + ": candidates_done decreases");
        if (!std::isfinite(r.bic) || !std::isfinite(r.log_likelihood))
            throw std::runtime_error(row + ": expected a finite criterion and ln L");
        if (r.accepted_feature >= 0 &&
            static_cast<std::uint64_t>(r.accepted_feature) != c.accepted_features[k++])
            throw std::runtime_error(row + ": accepted feature " +
                                     std::to_string(r.accepted_feature) +
                                     " differs from history/accepted_features");
    }
    if (c.progress.candidates_done != c.history.back().candidates_done ||
        c.progress.failures_in_a_row != c.history.back().failures_in_a_row)
        throw std::runtime_error(
            path + ": checkpoint claims " + std::to_string(c.progress.candidates_done) +
            " candidates done and " + std::to_string(c.progress.failures_in_a_row) +
            " failures in a row, its last history row " +
            std::to_string(c.history.back().candidates_done) + " and " +
            std::to_string(c.history.back().failures_in_a_row));
    return c;
}

std::uint64_t dataset_hash(const Dataset& data) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    auto mix = [&h](const void* bytes, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(bytes);
        for (std::size_t i = 0; i < n; ++i) {
            h ^= p[i];
            h *= 0x100000001b3ULL;
        }
    };
    for (const Scan& s : data.scans) {
        const std::uint64_t n = s.points.size();
        mix(&n, sizeof n);
        if (!s.points.empty()) mix(s.points.data(), s.points.size() * sizeof(Point3f));
        mix(s.T_world_sensor.matrix().data(), 16 * sizeof(double));
    }
    return h;
}

}  // namespace recur3d::io
