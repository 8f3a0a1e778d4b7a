// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/compress.hpp"

#include <spdlog/spdlog.h>
#include <tbb/flow_graph.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>

#include "io/model_file.hpp"
#include "pipeline/estimate.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/random.hpp"
#include "pipeline/sanity.hpp"
#include "stages/feature_extraction.hpp"
#include "stages/likelihood.hpp"
#include "stages/word_placement.hpp"

namespace recur3d::pipeline {
namespace {

std::size_t section_bytes(const CompactResult& r, const std::string& tag) {
    for (const auto& s : r.sections)
        if (s.tag == tag) return s.bytes;
    return 0;
}

// Bits a point of a file's directly coded points (its RESI section over the n points).
double residual_bits_per_point(const CompactResult& r, std::size_t n) {
    return n > 0 ? 8.0 * static_cast<double>(section_bytes(r, "RESI")) / static_cast<double>(n)
                 : 0.0;
}

void log_scans(const CompressOutcome& out) {
    for (const auto& s : out.compact.scans)
        spdlog::info(
            "scan {}: {} points, {} instances ({} B), {} explained by instances, {} by earlier "
            "scans, {} coded directly ({} B, steps {}·α, {}·tan(α/2)){}",
            s.name, s.points, s.instances, s.instance_bytes, s.covered_by_instances,
            s.covered_by_earlier, s.residual.coded_points, s.residual_bytes,
            s.residual.angle_factor, s.residual.range_factor,
            s.residual.target_met ? "" : " — inlier target NOT met");
}

void count_inliers(CompressOutcome& out) {
    std::size_t inliers = 0;
    out.points = 0;
    for (const auto& s : out.compact.scans) {
        inliers += s.residual.inliers;
        out.points += s.points;
    }
    out.scans = out.compact.scans.size();
    out.inliers_estimate =
        out.points > 0 ? static_cast<double>(inliers) / static_cast<double>(out.points) : 0.0;
}

// Scans drawn without replacement from the seed until they hold `points` points, in data-set
// order.
std::vector<std::size_t> sample_scans(const Dataset& data, std::size_t points, std::uint64_t seed) {
    std::vector<std::size_t> order(data.scans.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    SplitMix64 rng(seed ^ 0x5ca75a3b1e5ULL);
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    std::vector<std::size_t> chosen;
    std::size_t total = 0;
    for (const std::size_t s : order) {
        if (total >= points) break;
        chosen.push_back(s);
        total += data.scans[s].points.size();
    }
    std::sort(chosen.begin(), chosen.end());
    return chosen;
}

// The model file of encoding one scan with the sample's alphabet: X.model.h5 → X.model.scan.h5.
std::filesystem::path scan_model_path(const std::string& model_path) {
    std::filesystem::path p(model_path);
    p.replace_extension(".scan.h5");
    return p;
}

// The steps of `steps` next to `chosen` (itself and its neighbours); all of them if `chosen`
// is not one.
std::vector<double> steps_near(const std::vector<double>& steps, double chosen) {
    const auto it = std::find(steps.begin(), steps.end(), chosen);
    if (it == steps.end()) return steps;
    const auto i = it - steps.begin();
    return {steps.begin() + std::max<std::ptrdiff_t>(i - 1, 0),
            steps.begin() + std::min<std::ptrdiff_t>(i + 2, std::ssize(steps))};
}

// The scan coded with its instances, if that is smaller than its direct coding `direct`
// (instances and residual against the direct residual: the holes instances leave in the
// residual's grid can cost more than they save); nullopt otherwise. Rate control tries the
// angular steps next to the direct coding's choice, all of them only if those miss the target.
// A residual priced at what cannot beat the direct coding is not coded (encode_residual's
// give_up_bits): on the real scans no instance set pays.
std::optional<CodedScan> code_if_smaller(const Scan& scan,
                                         std::span<const double> sigmas,
                                         double sigma_alpha,
                                         double lambda,
                                         const CodecConfig& codec,
                                         const codec::DecodedAlphabet& alphabet,
                                         std::span<const Instance> instances,
                                         const CodedScan& direct,
                                         const SphericalBuckets& buckets,
                                         codec::ResidualReuse& reuse) {
    CodecConfig near = codec;
    near.residual.angle_factors =
        steps_near(codec.residual.angle_factors, direct.report.residual.angle_factor);
    // A residual whose price shows that it cannot beat the direct coding is not coded.
    const std::size_t beat = direct.residual.bytes();
    CodedScan coded = code_scan_alone(scan, sigmas, sigma_alpha, lambda, near, &alphabet, instances,
                                      beat, &buckets, &reuse);
    if (!coded.report.residual.given_up && !coded.report.residual.target_met &&
        near.residual.angle_factors != codec.residual.angle_factors)
        coded = code_scan_alone(scan, sigmas, sigma_alpha, lambda, codec, &alphabet, instances,
                                beat, &buckets, &reuse);
    if (coded.report.residual.given_up) {
        spdlog::debug(
            "scan {}: {} instances {} B + residual priced at {:.0f} B or more at every step "
            "tried, against direct {} B: not coded",
            scan.name, instances.size(), coded.instances.bytes.size(),
            coded.report.residual.price_bits / 8.0, beat);
        return std::nullopt;
    }
    const std::size_t with = coded.instances.bytes.size() + coded.residual.bytes();
    spdlog::debug(
        "scan {}: {} instances {} B + residual {} B ({} points, steps {}·α, {}·tan(α/2)) "
        "against direct {} B ({} points, steps {}·α, {}·tan(α/2))",
        scan.name, instances.size(), coded.instances.bytes.size(), coded.residual.bytes(),
        coded.report.residual.coded_points, coded.report.residual.angle_factor,
        coded.report.residual.range_factor, direct.residual.bytes(),
        direct.report.residual.coded_points, direct.report.residual.angle_factor,
        direct.report.residual.range_factor);
    if (with >= direct.residual.bytes()) return std::nullopt;
    return coded;
}

// compress --alphabet with codec.known_alphabet = place, scan by scan and scans in parallel:
// the scan coded directly first (the file of a scan that keeps no instance, and the price of
// its points), features on a coarser cover cut as the alphabet's words were (none below the
// support an instance needs to pay), every feature's best word kept where it fits and pays
// (place_words), then the scan coded with its instances. With codec.cross_scan a scan's coding
// depends on the scans before it, so the scans with instances are coded in order at the end.
void encode_placing(const Dataset& data,
                    const PipelineConfig& config,
                    const CompressRequest& request,
                    const CompactInput& in,
                    CompressOutcome& out) {
    const io::ModelFile source = io::read_model_alphabet(request.alphabet_path);
    FeatureConfig features = model_config(source, request.alphabet_path).features;
    features.cover.radius_factor = config.codec.place_cover_factor;
    spdlog::info("compress: placing the {} words of {} (delta {} m) on {} scans",
                 source.alphabet.words.size(), request.alphabet_path, source.alphabet.delta_m,
                 data.scans.size());
    // The settings check (α estimated on a sample of scans) only logs: it runs beside the
    // scans' work instead of before it.
    tbb::task_group check;
    check.run([&] { warn_about_settings(data, config); });
    const std::size_t n_scans = data.scans.size();
    std::vector<std::size_t> offset(n_scans + 1, 0);
    for (std::size_t s = 0; s < n_scans; ++s)
        offset[s + 1] = offset[s] + data.scans[s].points.size();
    const auto t0 = std::chrono::steady_clock::now();
    CompactEncoder encoder(config.codec, in.writer, in.config_yaml);
    encoder.set_alphabet(source.alphabet, source.epsilon_m);
    struct Work {
        CodedScan direct;
        CodedScan coded;  // with its instances, when it has some and they can be coded here
        std::vector<Instance> instances;
        std::size_t candidates = 0, fitting = 0, dropped = 0;
    };
    std::vector<Work> work(n_scans);
    std::mutex progress_mutex;  // Progress is not thread-safe
    std::size_t done = 0;
    Progress progress("encode", n_scans, request.show_progress && n_scans > 1);
    tbb::parallel_for(std::size_t{0}, n_scans, [&](std::size_t s) {
        const Scan& scan = data.scans[s];
        const auto sigmas = in.sigmas.subspan(offset[s], scan.points.size());
        Work& w = work[s];
        auto t = std::chrono::steady_clock::now();
        const auto lap = [&t] {
            const double dt = seconds_since(t);
            t = std::chrono::steady_clock::now();
            return dt;
        };
        // The direct coding (the price of a point, hence the support a feature needs to pay)
        // and the features' sites, which need no price, side by side; the features are
        // described once both the sites and the direct coding's price are known, while that
        // coding checks its inliers and codes its bands. The direct coding keeps what the
        // coding with instances can reuse.
        PlacementConfig place;
        place.coverage_sigmas = config.codec.coverage_sigmas;
        place.min_fit = config.codec.place_min_fit;
        place.bits_per_instance = config.codec.place_instance_bits;
        const auto price_points = [&](double bits) {
            place.bits_per_point = std::max(
                bits / static_cast<double>(std::max<std::size_t>(scan.points.size(), 1)), 0.01);
        };
        std::optional<FeatureSites> sites;
        std::vector<Feature> f;
        std::atomic<int> ready{0};   // of the sites and the price
        bool priced = false;         // by the direct coding's price (else by its bytes, below)
        tbb::task_group describing;  // after what it captures: waited for before they go
        const auto describe_when_ready = [&] {
            if (ready.fetch_add(1) != 1) return;  // the second of the two starts it
            describing.run([&] {
                FeatureConfig fc = features;
                fc.cover.min_support =
                    std::max(fc.cover.min_support, static_cast<unsigned>(min_gain(place)));
                f = describe_feature_sites(scan, *sites, static_cast<std::uint32_t>(s), fc)
                        .features;
                sites.reset();
            });
        };
        const auto on_priced = [&](double bits) {
            price_points(bits);
            priced = true;
            describe_when_ready();
        };
        codec::ResidualReuse reuse;
        tbb::parallel_invoke(
            [&] {
                w.direct = code_scan_alone(scan, sigmas, in.sigma_alpha[s], in.lambda, config.codec,
                                           nullptr, {}, std::nullopt, nullptr, &reuse, on_priced);
            },
            [&] {
                sites.emplace(find_feature_sites(scan, features));
                describe_when_ready();
            });
        if (!priced) {  // no grid was priced: the bits of the direct coding's bands
            price_points(8.0 * static_cast<double>(w.direct.residual.bytes()));
            describe_when_ready();
        }
        const double direct_s = lap();
        describing.wait();
        const double features_s = lap();
        // The scan's points in buckets serve the placing and, if instances are kept, finding
        // what their coded points explain.
        std::optional<SphericalBuckets> buckets;
        if (!f.empty() && !source.alphabet.words.empty()) buckets.emplace(scan, sigmas);
        Placement p =
            buckets ? place_words(scan, sigmas, f, source.alphabet, config.model, place, &*buckets)
                    : Placement{};
        const double place_s = lap();
        w.candidates = p.candidates;
        w.fitting = p.fitting;
        w.instances = std::move(p.instances);
        if (w.instances.empty() || config.codec.cross_scan) {
            reuse = {};  // no second coding here
        } else {
            std::optional<CodedScan> coded =
                code_if_smaller(scan, sigmas, in.sigma_alpha[s], in.lambda, config.codec,
                                encoder.alphabet(), w.instances, w.direct, *buckets, reuse);
            if (coded) {
                w.coded = std::move(*coded);
            } else {  // the least rate found: the scan keeps its direct coding
                w.dropped = w.instances.size();
                w.instances.clear();
            }
        }
        spdlog::debug(
            "scan {}: coded directly and features' sites {:.3f} s, features (after that) {:.3f} s, "
            "placing {:.3f} s, coded with instances {:.3f} s",
            scan.name, direct_s, features_s, place_s, lap());
        const std::lock_guard lock(progress_mutex);
        progress.update(++done);
    });
    check.wait();
    progress.finish();
    out.learn_s = seconds_since(t0);  // the whole per-scan work: coding, features, placing

    const auto t1 = std::chrono::steady_clock::now();
    CompactEncoder direct(config.codec, in.writer, in.config_yaml);
    std::size_t candidates = 0, fitting = 0, instances = 0, dropped = 0, dropped_scans = 0;
    for (std::size_t s = 0; s < n_scans; ++s) {
        Work& w = work[s];
        candidates += w.candidates;
        fitting += w.fitting;
        dropped += w.dropped;
        dropped_scans += w.dropped > 0;
        instances += w.instances.size();
        if (config.codec.cross_scan) {
            encoder.add_scan(data.scans[s],
                             in.sigmas.subspan(offset[s], data.scans[s].points.size()),
                             in.sigma_alpha[s], in.lambda, w.instances);
        } else {
            direct.add_coded_scan(w.direct);
            encoder.add_coded_scan(w.instances.empty() ? std::move(w.direct) : std::move(w.coded));
        }
        w = Work{};
    }
    out.compact = encoder.finish();
    out.instances = instances;
    if (!config.codec.cross_scan) {
        CompactResult d = direct.finish();
        out.direct_bytes = d.bytes.size();
        out.bits_per_point_direct = residual_bits_per_point(d, data.total_points());
        // The least rate found: when the instances kept do not pay for the alphabet stored
        // with them (or none was kept), the file is the direct one and holds no alphabet. A
        // linked alphabet is paid once for all the files that link it: each scan's own choice
        // stands.
        const bool direct_smaller =
            request.alphabet_linked ? instances == 0 : d.bytes.size() <= out.compact.bytes.size();
        if (!source.alphabet.words.empty() && direct_smaller) {
            if (instances > 0)
                spdlog::info(
                    "compress: {} instances save less than the alphabet costs ({} bytes against "
                    "{} coded directly); the file holds no alphabet",
                    instances, out.compact.bytes.size(), d.bytes.size());
            else
                spdlog::info("compress: no instance paid on any scan; the file holds no alphabet");
            out.words_dropped = true;
            instances = 0;
            out.instances = 0;
            out.compact = std::move(d);
        }
    }
    out.codec_s = seconds_since(t1);
    if (dropped > 0)
        spdlog::info(
            "compress: {} instances on {} scans did not make their scan smaller: those scans are "
            "coded directly",
            dropped, dropped_scans);
    spdlog::info(
        "compress: {} features took a word, {} of those fit the data, {} instances kept; {} "
        "bytes{}",
        candidates, fitting, instances, out.compact.bytes.size(),
        out.direct_bytes > 0
            ? fmt::format(" (every point coded directly: {} bytes)", out.direct_bytes)
            : std::string());
}

}  // namespace

CompressOutcome compress_streaming(const io::ScanSource& source,
                                   const PipelineConfig& config,
                                   const CompressRequest& request) {
    namespace flow = tbb::flow;
    struct ScanMsg {
        std::size_t index = 0;
        std::shared_ptr<Scan> scan;  // bulky payloads travel as shared_ptr
        std::shared_ptr<std::vector<double>> sigmas;
        double alpha = 0.0;
        std::shared_ptr<CodedScan> coded;  // coded already (codec.cross_scan off)
    };
    // Without the cross-scan test no scan depends on another: scans are coded in parallel as
    // they are read, and only appended in order.
    const bool independent = !config.codec.cross_scan;
    const auto t0 = std::chrono::steady_clock::now();
    CompactEncoder encoder(config.codec, std::string("recur3d ") + RECUR3D_VERSION_STRING,
                           compact_config_text(config));
    const std::size_t n_scans = source.size();
    if (n_scans == 0) throw std::runtime_error(source.name() + ": the data set has no scans");
    Progress progress("compress", n_scans, request.show_progress);
    std::size_t next = 0, done = 0, points = 0, residual_bytes = 0;

    flow::graph g;
    flow::input_node<ScanMsg> read(g, [&](tbb::flow_control& fc) -> ScanMsg {
        if (next == n_scans) {
            fc.stop();
            return {};
        }
        ScanMsg m;
        m.index = next;
        m.scan = std::make_shared<Scan>(source.read(next++));
        if (m.index == 0)  // the first scan stands for the others; refused before any coding
            check_estimate(
                estimate_streaming(n_scans, m.scan->points.size(), config.run.scans_in_flight,
                                   static_cast<unsigned>(tbb::this_task_arena::max_concurrency()),
                                   config.codec.cross_scan),
                "compress", request.input_path.empty() ? source.name() : request.input_path,
                "compress fewer scans at once (--set input.max_scans=N) or set "
                "run.scans_in_flight lower");
        return m;
    });
    // Scans in flight at once (run.scans_in_flight) bound the memory.
    flow::limiter_node<ScanMsg> limiter(g, config.run.scans_in_flight);
    flow::function_node<ScanMsg, ScanMsg> prepare(g, flow::unlimited, [&](ScanMsg m) {
        m.sigmas = std::make_shared<std::vector<double>>();
        m.sigmas->reserve(m.scan->points.size());
        append_scan_sigmas(*m.scan, m.index, config.likelihood, *m.sigmas);
        m.alpha = sigma_alpha_rad(*m.scan, config.likelihood);
        if (independent) {
            m.coded = std::make_shared<CodedScan>(code_scan_alone(
                *m.scan, *m.sigmas, m.alpha, config.likelihood.lambda, config.codec));
            m.scan.reset();
            m.sigmas.reset();
        }
        return m;
    });
    flow::sequencer_node<ScanMsg> in_order(g, [](const ScanMsg& m) { return m.index; });
    // The encoder is sequential across scans (with the cross-scan test, a scan's points are
    // tested against the decoded points of the scans before it); its steps run parallel loops
    // inside.
    flow::function_node<ScanMsg, flow::continue_msg> encode(g, flow::serial, [&](const ScanMsg& m) {
        if (m.coded)
            encoder.add_coded_scan(std::move(m.coded->info), std::move(m.coded->residual),
                                   std::move(m.coded->report));
        else
            encoder.add_scan(*m.scan, *m.sigmas, m.alpha, config.likelihood.lambda, {});
        const CompactScanReport& r = encoder.so_far().scans.back();
        points += r.points;
        residual_bytes += r.residual_bytes;
        progress.update(++done,
                        fmt::format("{} points, {:.2f} bits a point", points,
                                    8.0 * static_cast<double>(residual_bytes) /
                                        static_cast<double>(std::max<std::size_t>(points, 1))));
        return flow::continue_msg{};  // frees a limiter slot; the scan is released here
    });
    flow::make_edge(read, limiter);
    flow::make_edge(limiter, prepare);
    flow::make_edge(prepare, in_order);
    flow::make_edge(in_order, encode);
    flow::make_edge(encode, limiter.decrementer());
    read.activate();
    g.wait_for_all();  // rethrows an exception that escaped a node body
    progress.finish();

    CompressOutcome out;
    out.compact = encoder.finish();
    out.codec_s = seconds_since(t0);
    complete_direct_outcome(out);
    return out;
}

void complete_direct_outcome(CompressOutcome& out) {
    out.direct_bytes = out.compact.bytes.size();
    count_inliers(out);
    out.bits_per_point_direct = residual_bits_per_point(out.compact, out.points);
    log_scans(out);
}

std::string compact_config_text(const PipelineConfig& config) {
    const auto defaults = flatten(PipelineConfig{});
    std::string text;
    for (const auto& [key, value] : flatten(config)) {
        if (key.starts_with("run.")) continue;  // how the run was scheduled, not what it made
        const auto it = std::find_if(defaults.begin(), defaults.end(),
                                     [&key = key](const auto& d) { return d.first == key; });
        if (it == defaults.end() || it->second != value) text += key + ": " + value + "\n";
    }
    return text;
}

CompressOutcome compress_dataset(const Dataset& data,
                                 const PipelineConfig& config,
                                 const CompressRequest& request) {
    CompressOutcome out;
    const std::vector<double> sigmas = compute_sigmas(data, config.likelihood);
    std::vector<double> alpha;
    for (const Scan& s : data.scans) alpha.push_back(sigma_alpha_rad(s, config.likelihood));
    CompactInput in;
    in.data = &data;
    in.sigmas = sigmas;
    in.sigma_alpha = alpha;
    in.lambda = config.likelihood.lambda;
    in.writer = std::string("recur3d ") + RECUR3D_VERSION_STRING;
    in.config_yaml = compact_config_text(config);
    if (!request.alphabet_path.empty() &&
        config.codec.known_alphabet == codec::KnownAlphabet::kPlace) {
        encode_placing(data, config, request, in, out);
        count_inliers(out);
        log_scans(out);
        return out;
    }

    // Every point coded directly: the price of a point for the bytes criterion, and the file
    // any model must beat.
    auto t0 = std::chrono::steady_clock::now();
    CompactResult direct = compress_model(in, config.codec);
    out.codec_s = seconds_since(t0);
    out.direct_bytes = direct.bytes.size();
    const std::size_t n = data.total_points();
    out.bits_per_point_direct = residual_bits_per_point(direct, n);
    const bool use_words =
        !request.alphabet_path.empty() || config.codec.words == codec::WordMode::kLearn;
    if (!use_words) {
        out.compact = std::move(direct);
    } else {
        Experiment e;
        e.name = "compress";
        e.config = config;
        if (config.codec.bytes_criterion) {
            e.config.likelihood.criterion = Criterion::kBytes;
            e.config.likelihood.window_sigmas = config.codec.coverage_sigmas;
            e.config.likelihood.bits_per_point = std::max(out.bits_per_point_direct, 0.01);
        }
        e.input.source = request.input_path;
        e.alphabet_model = request.alphabet_path;
        e.files.model = request.model_path;
        e.resume = request.resume;
        e.serial = request.serial;
        e.show_progress = request.show_progress;
        e.metrics = false;  // the compact file is measured, not the model
        e.evaluate_round = request.evaluate_round;
        e.write_outputs = request.write_outputs;
        t0 = std::chrono::steady_clock::now();
        const std::size_t sample = config.codec.learn_sample_points;
        const bool sampled =
            request.alphabet_path.empty() && sample > 0 && data.total_points() > sample;
        ExperimentResult model;
        CompactResult with_words;
        std::size_t instance_count = 0;  // instances in with_words
        if (!sampled) {
            model = run_experiment(e, data, request.input_path);
            out.learn_s = seconds_since(t0);
            std::vector<std::uint32_t> instance_scan;
            for (const Instance& inst : model.file.model.instances) {
                const auto it = std::upper_bound(model.feature_scan_begin.begin(),
                                                 model.feature_scan_begin.end(), inst.feature);
                instance_scan.push_back(
                    static_cast<std::uint32_t>(it - model.feature_scan_begin.begin() - 1));
            }
            in.alphabet = &model.file.alphabet;
            in.model = &model.file.model;
            in.instance_scan = instance_scan;
            in.epsilon_m = model.file.epsilon_m;
            t0 = std::chrono::steady_clock::now();
            with_words = compress_model(in, config.codec);
            out.codec_s += seconds_since(t0);
            instance_count = model.file.model.instances.size();
        } else {
            // The alphabet from a sample of whole scans, then each scan encoded with it alone.
            Dataset part;
            part.name = data.name;
            for (const std::size_t s : sample_scans(data, sample, config.seed))
                part.scans.push_back(data.scans[s]);
            spdlog::info(
                "compress: learning on {} of {} scans ({} of {} points, "
                "codec.learn_sample_points {})",
                part.scans.size(), data.scans.size(), part.total_points(), data.total_points(),
                sample);
            model = run_experiment(e, part, request.input_path);
            out.learn_s = seconds_since(t0);
            if (model.file.alphabet.words.empty()) {
                // No word paid on the sample: the file is the direct one.
                spdlog::info("compress: no word learned on the sample; every point coded directly");
                out.compact = std::move(direct);
                count_inliers(out);
                log_scans(out);
                return out;
            }
            CompactEncoder encoder(config.codec, in.writer, in.config_yaml);
            encoder.set_alphabet(model.file.alphabet, model.file.epsilon_m);
            Experiment scan_e = e;
            scan_e.alphabet_model = request.model_path;
            scan_e.files = ExperimentFiles{};
            scan_e.files.model = scan_model_path(request.model_path);
            scan_e.resume = ResumePolicy::kRefuse;
            scan_e.show_progress = false;
            scan_e.warn_settings = false;  // the sample's run warned, with the same settings
            Progress progress("encode", data.scans.size(), request.show_progress);
            std::size_t offset = 0;
            std::size_t instances = 0;
            for (std::size_t s = 0; s < data.scans.size(); ++s) {
                Dataset one;
                one.name = data.name;
                one.scans.push_back(data.scans[s]);
                const ExperimentResult r = run_experiment(scan_e, one, request.input_path);
                const Scan& scan = data.scans[s];
                encoder.add_scan(scan, in.sigmas.subspan(offset, scan.points.size()), alpha[s],
                                 in.lambda, r.file.model.instances);
                offset += scan.points.size();
                instances += r.file.model.instances.size();
                progress.update(s + 1, fmt::format("{} instances", instances));
            }
            progress.finish();
            if (request.write_outputs) std::filesystem::remove(scan_e.files.model);
            with_words = encoder.finish();
            instance_count = instances;
            out.codec_s += seconds_since(t0) - out.learn_s;
        }
        spdlog::info(
            "compress: {} words, {} instances: {} bytes; every point coded directly: {} bytes",
            model.file.alphabet.words.size(), instance_count, with_words.bytes.size(),
            direct.bytes.size());
        // The least rate found: a learned model that does not pay for itself is not used; a given
        // alphabet (--alphabet) is, as asked.
        if (!request.alphabet_path.empty() || with_words.bytes.size() < direct.bytes.size()) {
            out.compact = std::move(with_words);
            out.instances = instance_count;
        } else {
            out.words_dropped = instance_count > 0;
            out.compact = std::move(direct);
        }
    }
    count_inliers(out);
    log_scans(out);
    return out;
}

}  // namespace recur3d::pipeline
