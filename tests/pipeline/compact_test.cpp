// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The compact file end to end in memory: round trip through bytes, thread independence, the
// quantisation bounds of instance poses, and what quantisation costs in inliers.
#include "pipeline/compact.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "io/dataset_reader.hpp"
#include "io/hdf5_dataset.hpp"
#include "pipeline/compress.hpp"
#include "pipeline/run.hpp"
#include "sim/simulator.hpp"
#include "stages/data_cloud.hpp"
#include "stages/likelihood.hpp"
#include "stages/metrics.hpp"
#include "stages/reconstruction.hpp"
#include "tests/support/io_fixtures.hpp"

namespace recur3d::pipeline {
namespace {

const Dataset& scene() {
    static const Dataset d = simulate_preset("tiny_multi", 3, SimulatorConfig{});
    return d;
}

// A model learned on the scene with a small budget (the paper's criterion: many instances,
// which is what exercises the instance coder).
const RunResult& learned() {
    static const RunResult r = [] {
        PipelineConfig c;
        c.learning.max_candidates = 30;
        c.learning.candidates_per_round = 5;
        RunOptions o;
        o.show_progress = false;
        return run_serial(scene(), c, o);
    }();
    return r;
}

struct Prepared {
    std::vector<double> sigmas;
    std::vector<double> alpha;
    std::vector<std::uint32_t> instance_scan;
};

Prepared prepare(const Dataset& data, const RunResult& r) {
    Prepared p;
    p.sigmas = compute_sigmas(data, LikelihoodConfig{});
    for (const Scan& s : data.scans) p.alpha.push_back(coarser_alpha_rad(s));
    for (const Instance& inst : r.file.model.instances)
        p.instance_scan.push_back(
            static_cast<std::uint32_t>(std::upper_bound(r.feature_scan_begin.begin(),
                                                        r.feature_scan_begin.end(), inst.feature) -
                                       r.feature_scan_begin.begin() - 1));
    return p;
}

CompactResult compress_scene(const Prepared& p, const CodecConfig& config) {
    CompactInput in;
    in.data = &scene();
    in.sigmas = p.sigmas;
    in.sigma_alpha = p.alpha;
    in.alphabet = &learned().file.alphabet;
    in.model = &learned().file.model;
    in.instance_scan = p.instance_scan;
    in.epsilon_m = learned().file.epsilon_m;
    in.writer = "test";
    in.config_yaml = "a: 1\n";
    return compress_model(in, config);
}

PointCloud all_points(const Dataset& d) {
    PointCloud out;
    for (const Scan& s : d.scans) out.insert(out.end(), s.points.begin(), s.points.end());
    return out;
}

TEST(Compact, RoundTripThroughBytesIsBitExactAndThreadIndependent) {
    const Prepared p = prepare(scene(), learned());
    ASSERT_GT(learned().file.model.instances.size(), 100U);
    CompactResult one, four;
    tbb::task_arena(1).execute([&] { one = compress_scene(p, CodecConfig{}); });
    tbb::task_arena(4).execute([&] { four = compress_scene(p, CodecConfig{}); });
    EXPECT_EQ(one.bytes, four.bytes);  // the same file whatever the thread count

    const io::R3dFile parsed = io::parse_r3d(one.bytes, "mem");
    Dataset a, b;
    tbb::task_arena(1).execute([&] { a = decompress(parsed); });
    tbb::task_arena(4).execute([&] { b = decompress(one.file); });
    ASSERT_EQ(a.scans.size(), scene().scans.size());
    for (std::size_t s = 0; s < a.scans.size(); ++s) {
        EXPECT_EQ(a.scans[s].points, b.scans[s].points) << s;
        EXPECT_EQ(a.scans[s].name, scene().scans[s].name);
        EXPECT_TRUE(a.scans[s].T_world_sensor.matrix() == scene().scans[s].T_world_sensor.matrix());
        // Decoded: the scan's instance points and its residual cells.
        EXPECT_GE(a.scans[s].points.size(), one.file.residual[s].cells());
    }
}

// A scan with instances coded on its own (code_scan_alone, as compress --alphabet does in
// parallel) and appended is the file CompactEncoder::add_scan makes, bit for bit.
TEST(Compact, ScansWithInstancesCodedAloneEqualTheEncodersOwn) {
    const Prepared p = prepare(scene(), learned());
    const RunResult& r = learned();
    ASSERT_GT(r.file.model.instances.size(), 100U);
    const CodecConfig config;  // cross_scan off
    CompactEncoder direct(config, "test", "a: 1\n"), alone(config, "test", "a: 1\n");
    direct.set_alphabet(r.file.alphabet, r.file.epsilon_m);
    alone.set_alphabet(r.file.alphabet, r.file.epsilon_m);
    std::size_t offset = 0, with_instances = 0;
    for (std::size_t s = 0; s < scene().scans.size(); ++s) {
        const Scan& scan = scene().scans[s];
        std::vector<Instance> mine;
        for (std::size_t k = 0; k < r.file.model.instances.size(); ++k)
            if (p.instance_scan[k] == s) mine.push_back(r.file.model.instances[k]);
        with_instances += !mine.empty();
        const auto sig = std::span<const double>(p.sigmas).subspan(offset, scan.points.size());
        direct.add_scan(scan, sig, p.alpha[s], 1.0, mine);
        CodedScan coded =
            code_scan_alone(scan, sig, p.alpha[s], 1.0, config, &alone.alphabet(), mine);
        if (!mine.empty()) {
            // Asked to beat the instances and the residual's price (whole bytes, rounded
            // down), the scan is given up; asked to beat one byte more, it is coded as without
            // the bound. The price is at most the coded residual.
            const double price = coded.report.residual.price_bits;
            EXPECT_GT(price, 0.0);
            EXPECT_LE(price, 8.0 * static_cast<double>(coded.residual.bytes()));
            const std::size_t at_price =
                coded.instances.bytes.size() + static_cast<std::size_t>(std::floor(price / 8.0));
            const CodedScan at = code_scan_alone(scan, sig, p.alpha[s], 1.0, config,
                                                 &alone.alphabet(), mine, at_price);
            EXPECT_TRUE(at.report.residual.given_up);
            EXPECT_EQ(at.instances.bytes, coded.instances.bytes);
            const CodedScan above = code_scan_alone(scan, sig, p.alpha[s], 1.0, config,
                                                    &alone.alphabet(), mine, at_price + 1);
            EXPECT_FALSE(above.report.residual.given_up);
            EXPECT_EQ(above.residual.bands.size(), coded.residual.bands.size());
            for (std::size_t b = 0; b < coded.residual.bands.size(); ++b)
                EXPECT_EQ(above.residual.bands[b].bytes, coded.residual.bands[b].bytes);
            // What the instances explain found through the scan's buckets (compress
            // --alphabet's way) instead of a tree of the instance points: the same coding.
            const SphericalBuckets buckets(scan, sig);
            const CodedScan through =
                code_scan_alone(scan, sig, p.alpha[s], 1.0, config, &alone.alphabet(), mine,
                                std::nullopt, &buckets);
            EXPECT_GT(through.report.covered_by_instances, 0U);
            EXPECT_EQ(through.report.covered_by_instances, coded.report.covered_by_instances);
            EXPECT_EQ(through.report.residual.coded_points, coded.report.residual.coded_points);
            EXPECT_EQ(through.instances.bytes, coded.instances.bytes);
            ASSERT_EQ(through.residual.bands.size(), coded.residual.bands.size());
            for (std::size_t b = 0; b < coded.residual.bands.size(); ++b)
                EXPECT_EQ(through.residual.bands[b].bytes, coded.residual.bands[b].bytes);
        }
        alone.add_coded_scan(std::move(coded));
        EXPECT_EQ(direct.so_far().scans.back().covered_by_instances,
                  alone.so_far().scans.back().covered_by_instances);
        offset += scan.points.size();
    }
    EXPECT_GE(with_instances, 2U);
    EXPECT_EQ(direct.finish().bytes, alone.finish().bytes);
    // With the cross-scan test a coded scan's instance points would be missing from the index.
    CodecConfig cross = config;
    cross.cross_scan = true;
    CompactEncoder refused(cross, "test", "");
    refused.set_alphabet(r.file.alphabet, r.file.epsilon_m);
    CodedScan c = code_scan_alone(
        scene().scans[0], std::span<const double>(p.sigmas).first(scene().scans[0].points.size()),
        p.alpha[0], 1.0, cross, &refused.alphabet(),
        std::span<const Instance>(r.file.model.instances).first(1));
    EXPECT_THROW(refused.add_coded_scan(std::move(c)), std::logic_error);
}

// The streamed compress (scans read one by one from the file, a window of them in flight)
// writes the file that coding the whole data set in memory writes, whatever the window and
// the thread count: with the cross-scan test (scan by scan, in order) and without it (scans
// coded in parallel, appended in order).
TEST(Compact, StreamingFromAFileEqualsTheWholeDataSetInMemory) {
    std::vector<std::vector<std::uint8_t>> files;  // per mode
    for (const bool cross_scan : {false, true}) {
        SCOPED_TRACE(cross_scan ? "cross_scan" : "scans alone");
        const auto dir = test::fresh_temp_dir("compact_stream");
        const std::string path = (dir / "scene.h5").string();
        io::write_dataset_h5(path, scene(), "");
        const io::ScanSource source(path);
        ASSERT_EQ(source.size(), scene().scans.size());

        PipelineConfig config;
        config.codec.cross_scan = cross_scan;
        const Dataset data = io::read_dataset(path, config.input);
        const std::vector<double> sigmas = compute_sigmas(data, config.likelihood);
        std::vector<double> alpha;
        for (const Scan& s : data.scans) alpha.push_back(sigma_alpha_rad(s, config.likelihood));
        CompactInput in;
        in.data = &data;
        in.sigmas = sigmas;
        in.sigma_alpha = alpha;
        in.lambda = config.likelihood.lambda;
        CompressRequest request;
        request.show_progress = false;
        in.writer = compress_streaming(source, config, request).compact.file.writer;
        in.config_yaml = compact_config_text(config);
        const CompactResult whole = compress_model(in, config.codec);
        files.push_back(whole.bytes);
        for (const std::size_t window : {1, 3}) {
            for (const int threads : {1, 2}) {
                config.run.scans_in_flight = window;
                CompressOutcome streamed;
                tbb::task_arena(threads).execute(
                    [&] { streamed = compress_streaming(source, config, request); });
                EXPECT_EQ(streamed.compact.bytes, whole.bytes) << window << " " << threads;
                EXPECT_EQ(streamed.points, data.total_points());
                EXPECT_EQ(streamed.scans, data.scans.size());
            }
        }
        std::filesystem::remove_all(dir);
    }
    EXPECT_NE(files[0], files[1]) << "the scene's scans overlap: the cross-scan test skips points";
}

TEST(Compact, DecodedInstancePosesLieWithinTheQuantisationSteps) {
    const Prepared p = prepare(scene(), learned());
    const CodecConfig config;
    const CompactResult r = compress_scene(p, config);
    const auto alphabet = file_alphabet(r.file, nullptr);
    const auto& q = config.quantization;
    std::size_t checked = 0;
    for (std::size_t s = 0; s < scene().scans.size(); ++s) {
        const auto& info = r.file.scans[s];
        const codec::ScanFrame frame{info.T_world_sensor, info.alpha_rad, info.sigma_factor};
        const auto decoded =
            codec::decode_instances(r.file.instances[s].bytes, r.file.instances[s].count,
                                    r.file.alphabet.words, alphabet.delta_m, frame, q);
        // Match each original instance of the scan to a decoded one of the same word within
        // the bound (the stream reorders them).
        std::vector<std::uint8_t> used(decoded.size(), 0);
        for (std::size_t j = 0; j < learned().file.model.instances.size(); ++j) {
            if (p.instance_scan[j] != s) continue;
            const Instance& inst = learned().file.model.instances[j];
            const Eigen::Vector3d t = inst.T_world_word.translation();
            const double range = (t - info.T_world_sensor.translation()).norm();
            const double a = q.position_factor * info.alpha_rad;
            // Half the pixel diagonal in angle, half a bin in log range, as metres.
            const double bound =
                range * (std::exp(0.5 * q.position_factor * std::tan(0.5 * info.alpha_rad)) - 1.0) +
                range * 1.001 * 0.5 * std::hypot(a, a) + 1e-6;
            const double rot_step =
                std::clamp(q.rotation_factor * info.sigma_factor * range * 1.01 / alphabet.delta_m,
                           1e-6, 0.25);
            bool found = false;
            for (std::size_t k = 0; k < decoded.size() && !found; ++k) {
                if (used[k] || decoded[k].word != inst.word) continue;
                if ((decoded[k].T_world_word.translation() - t).norm() > bound) continue;
                const Eigen::AngleAxisd d(decoded[k].T_world_word.linear() *
                                          inst.T_world_word.linear().transpose());
                if (d.angle() > 0.5 * std::sqrt(3.0) * rot_step * 1.01 + 1e-9) continue;
                used[k] = 1;
                found = true;
            }
            EXPECT_TRUE(found) << "instance " << j;
            ++checked;
        }
    }
    EXPECT_EQ(checked, learned().file.model.instances.size());
}

// Quantising the instances costs at most 0.5 percentage points of inliers at σ (issue 12).
TEST(Compact, QuantisationCostsAtMostHalfAPointOfInliers) {
    const Prepared p = prepare(scene(), learned());
    const CompactResult r = compress_scene(p, CodecConfig{});
    const auto alphabet = file_alphabet(r.file, nullptr);
    std::vector<std::vector<codec::DecodedInstance>> decoded(scene().scans.size());
    for (std::size_t s = 0; s < decoded.size(); ++s) {
        const auto& info = r.file.scans[s];
        decoded[s] = codec::decode_instances(
            r.file.instances[s].bytes, r.file.instances[s].count, r.file.alphabet.words,
            alphabet.delta_m, {info.T_world_sensor, info.alpha_rad, info.sigma_factor},
            r.file.quantization);
    }
    const PointCloud quantised = codec::place_instances(alphabet, decoded, nullptr);
    const Reconstruction exact =
        reconstruct(learned().file.alphabet, learned().file.model, learned().file.epsilon_m);
    const PointCloud data = all_points(scene());
    const double before = coverage(data, p.sigmas, exact.points, 1.0).inlier_rate;
    const double after = coverage(data, p.sigmas, quantised, 1.0).inlier_rate;
    EXPECT_GT(before, 0.3);
    EXPECT_GE(after, before - 0.005) << "before " << before << ", after " << after;
}

// With no words the file codes every point directly and still meets the target.
TEST(Compact, ResidualAloneMeetsTheInlierTarget) {
    const Prepared p = prepare(scene(), learned());
    CompactInput in;
    in.data = &scene();
    in.sigmas = p.sigmas;
    in.sigma_alpha = p.alpha;
    for (double target : {0.9, 0.95, 0.99}) {
        CodecConfig config;
        config.residual.target_inliers = target;
        const CompactResult r = compress_model(in, config);
        const Dataset d = decompress(io::parse_r3d(r.bytes, "mem"));
        const double inliers =
            coverage(all_points(scene()), p.sigmas, all_points(d), 1.0).inlier_rate;
        EXPECT_GE(inliers, target);
        EXPECT_EQ(r.file.alphabet.words, 0U);
    }
}

}  // namespace
}  // namespace recur3d::pipeline
