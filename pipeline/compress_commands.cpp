// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// `compress`, `decompress` and `measure`.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "io/dataset_reader.hpp"
#include "io/hdf5_dataset.hpp"
#include "io/model_file.hpp"
#include "io/pcd.hpp"
#include "io/ply.hpp"
#include "io/r3d_file.hpp"
#include "pipeline/cli.hpp"
#include "pipeline/compact.hpp"
#include "pipeline/compress.hpp"
#include "pipeline/distributed.hpp"
#include "pipeline/mpi.hpp"
#include "pipeline/paths.hpp"
#include "pipeline/progress.hpp"
#include "stages/data_cloud.hpp"
#include "stages/likelihood.hpp"
#include "stages/metrics.hpp"

namespace recur3d::pipeline {
namespace {

struct CompressOptions {
    ConfigOptions config;
    std::string input;
    std::string out;
    std::string alphabet;
    std::string link_alphabet;
    double target_inliers = 0.0;  // 0 = the config's
    bool json = false;
    bool serial = false;
    bool resume = false;
};

struct DecompressOptions {
    std::string in;
    std::string out;
    std::string alphabet;
};

struct MeasureOptions {
    ConfigOptions config;
    std::string input;
    std::string decoded;
    std::uint64_t bytes = 0;
    bool json = false;
};

// The learning run's model file next to the compact file: X.r3d → X.model.h5.
std::string model_path_for(const std::string& out) {
    std::filesystem::path p(out);
    p.replace_extension(".model.h5");
    return p.string();
}

int run_compress(const CompressOptions& o, const GlobalOptions& global) {
    PipelineConfig config = o.config.resolve();
    if (o.target_inliers > 0.0) {
        config.codec.residual.target_inliers = o.target_inliers;
        validate(config, "--target-inliers");
    }
    check_output_path(o.out);
    // In an MPI job rank 0 writes (and claims) the outputs; every rank computes the same file.
    const mpi::Communicator& comm = mpi::world();
    std::optional<OutputLock> lock;
    if (comm.rank() == 0) lock.emplace(o.out);
    const auto t0 = std::chrono::steady_clock::now();
    CompressRequest request;
    request.input_path = o.input;
    request.alphabet_path = o.alphabet;
    request.model_path = model_path_for(o.out);
    request.resume = o.resume ? ResumePolicy::kRequire : ResumePolicy::kRefuse;
    request.show_progress = !global.quiet;
    request.serial = o.serial;
    request.write_outputs = comm.rank() == 0;
    request.alphabet_linked = !o.link_alphabet.empty();
    request.show_progress = request.show_progress && comm.rank() == 0;
    if (comm.distributed()) request.evaluate_round = distributed_round_evaluator(comm);
    // Without words every scan is coded on its own (against the decoded earlier ones): the data
    // set streams through, a few scans in memory. Learning needs the data set (or its sample).
    const bool words = !o.alphabet.empty() || config.codec.words == codec::WordMode::kLearn;
    CompressOutcome outcome;
    if (!words) {
        const io::ScanSource source(o.input, config.input);
        if (comm.distributed()) {
            spdlog::info(
                "compress {}: {} scans, streamed over {} MPI ranks (scan s on rank s mod {})",
                o.input, source.size(), comm.size(), comm.size());
            outcome = compress_distributed(source, config, request, comm);
        } else {
            spdlog::info("compress {}: {} scans, streamed ({} in flight)", o.input, source.size(),
                         config.run.scans_in_flight);
            outcome = compress_streaming(source, config, request);
        }
    } else {
        const Dataset data = io::read_dataset(o.input, config.input);
        spdlog::info("read {}: {} scans, {} points", o.input, data.scans.size(),
                     data.total_points());
        outcome = compress_dataset(data, config, request);  // run_experiment warns of settings
    }
    if (comm.rank() != 0) return 0;  // rank 0 writes the file
    std::uint64_t alphabet_file_bytes = 0;
    io::R3dFile file = outcome.compact.file;
    std::vector<std::uint8_t> bytes = outcome.compact.bytes;
    if (!o.link_alphabet.empty() && file.alphabet.words == 0) {
        spdlog::warn("--link-alphabet: the file uses no words, so there is no alphabet to link");
    } else if (!o.link_alphabet.empty()) {
        // The alphabet in its own file, referenced by content hash: shared by many .r3d files.
        alphabet_file_bytes = io::write_r3a(o.link_alphabet, file.alphabet);
        file.alphabet.link = std::filesystem::path(o.link_alphabet).filename().string();
        file.alphabet.bytes.clear();
        bytes = io::serialize_r3d(file);
    }
    const std::uint64_t written = io::write_r3d(o.out, file);
    const double total_s = seconds_since(t0);
    const std::size_t n = outcome.points;
    const double rate = static_cast<double>(written) / (12.0 * static_cast<double>(n));
    spdlog::info(
        "wrote {}: {} bytes for {} points ({:.2f} % of 12 B a point, {:.2f} bits a point) in "
        "{:.2f} s",
        o.out, written, n, 100.0 * rate,
        8.0 * static_cast<double>(written) / static_cast<double>(n), total_s);
    if (alphabet_file_bytes > 0)
        spdlog::info("wrote {}: the alphabet, {} bytes (count it once for all files that link it)",
                     o.link_alphabet, alphabet_file_bytes);
    if (o.json) {
        std::ostringstream js;
        js.precision(17);
        js << "{\"file\": \"" << o.out << "\", \"bytes\": " << written << ", \"points\": " << n
           << ", \"rate\": " << rate << ", \"alphabet_file_bytes\": " << alphabet_file_bytes
           << ", \"words\": " << outcome.compact.file.alphabet.words
           << ", \"instances\": " << outcome.instances << ", \"encode_s\": " << total_s
           << ", \"learn_s\": " << outcome.learn_s << ", \"codec_s\": " << outcome.codec_s
           << ", \"sections\": {";
        std::vector<io::R3dSection> sections;
        io::parse_r3d(bytes, o.out, &sections);
        for (std::size_t i = 0; i < sections.size(); ++i)
            js << (i ? ", " : "") << "\"" << sections[i].tag << "\": " << sections[i].bytes;
        js << "}, \"inliers_own_cell\": " << outcome.inliers_estimate << "}\n";
        std::cout << js.str();
    }
    return 0;
}

void write_decoded(const std::string& path, const Dataset& d, const std::string& config_yaml) {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".h5") {
        io::write_dataset_h5(path, d, config_yaml);
        return;
    }
    if (ext == ".pcd") {
        Scan merged;
        if (d.scans.size() == 1) {
            merged = d.scans.front();
        } else {
            // PCD holds one viewpoint: the points of every scan in the world frame, at identity.
            for (const Scan& s : d.scans)
                merged.points.insert(merged.points.end(), s.points.begin(), s.points.end());
            spdlog::warn(
                "{}: {} scans merged in the world frame (PCD has one VIEWPOINT); use .h5 to keep "
                "the poses",
                path, d.scans.size());
        }
        io::write_pcd(path, merged, io::PcdEncoding::kBinary);
        return;
    }
    if (ext == ".ply") {
        PointCloud all;
        std::vector<std::string> comments;
        for (const Scan& s : d.scans) {
            all.insert(all.end(), s.points.begin(), s.points.end());
            std::ostringstream c;
            c.precision(17);
            c << "recur3d scan " << s.name << " points " << s.points.size() << " T_world_sensor";
            for (int r = 0; r < 3; ++r)
                for (int k = 0; k < 4; ++k) c << ' ' << s.T_world_sensor.matrix()(r, k);
            comments.push_back(c.str());
        }
        io::write_ply(path, all, nullptr, io::PlyEncoding::kBinaryLittleEndian, &comments);
        return;
    }
    throw UsageError(path + ": unknown output format '" + ext + "' (use .ply, .pcd or .h5)");
}

int run_decompress(const DecompressOptions& o) {
    check_output_path(o.out);
    const OutputLock lock(o.out);
    const auto t0 = std::chrono::steady_clock::now();
    const io::R3dFile file = io::read_r3d(o.in);
    std::unique_ptr<codec::DecodedAlphabet> linked;
    if (!file.alphabet.link.empty()) {
        const std::string path =
            !o.alphabet.empty()
                ? o.alphabet
                : (std::filesystem::path(o.in).parent_path() / file.alphabet.link).string();
        const io::R3dAlphabet a = io::read_r3a(path);
        if (a.hash != file.alphabet.hash)
            throw std::runtime_error(path + ": not the alphabet " + o.in +
                                     " was made with (content hash differs)");
        linked = std::make_unique<codec::DecodedAlphabet>(codec::decode_alphabet(a.bytes, a.words));
    }
    const Dataset d = decompress(file, linked.get());
    const double decode_s = seconds_since(t0);
    write_decoded(o.out, d, file.config_yaml);
    spdlog::info("wrote {}: {} scans, {} points (decoded in {:.3f} s)", o.out, d.scans.size(),
                 d.total_points(), decode_s);
    return 0;
}

// The metric of the compact-files issue for any decoded cloud: inliers (original points with a
// decoded point within σ_i), outliers (decoded points whose nearest original point j is farther
// than σ_j), at σ and 2σ, and the rate for a given size. One implementation for every codec.
int run_measure(const MeasureOptions& o) {
    const PipelineConfig config = o.config.resolve();
    const Dataset data = io::read_dataset(o.input, config.input);
    const DataCloud cloud(data);
    const auto sigmas = compute_sigmas(data, config.likelihood);
    io::InputConfig plain;  // the decoded file as it is: no range gates, no α needed
    plain.drop_duplicates = false;
    const Dataset decoded_set = io::read_dataset(o.decoded, plain);
    PointCloud decoded;
    for (const Scan& s : decoded_set.scans)
        decoded.insert(decoded.end(), s.points.begin(), s.points.end());
    const CoverageAt c1 = coverage(cloud.points(), sigmas, decoded, 1.0);
    const CoverageAt c2 = coverage(cloud.points(), sigmas, decoded, 2.0);
    const double n = static_cast<double>(cloud.size());
    const double rate = static_cast<double>(o.bytes) / (12.0 * n);
    std::ostringstream out;
    out.precision(17);
    if (o.json) {
        out << "{\"points\": " << cloud.size() << ", \"decoded_points\": " << decoded.size()
            << ", \"bytes\": " << o.bytes << ", \"rate\": " << rate
            << ", \"inliers\": " << c1.inlier_rate << ", \"outliers\": " << c1.outlier_rate
            << ", \"inliers_2sigma\": " << c2.inlier_rate
            << ", \"outliers_2sigma\": " << c2.outlier_rate << "}\n";
    } else {
        out.precision(4);
        out << "original points   " << cloud.size() << "\ndecoded points    " << decoded.size()
            << "\nrate              " << 100.0 * rate << " % (" << o.bytes
            << " bytes / 12 B a point)"
            << "\ninliers/outliers  " << 100.0 * c1.inlier_rate << " % / "
            << 100.0 * c1.outlier_rate << " % at sigma\n                  "
            << 100.0 * c2.inlier_rate << " % / " << 100.0 * c2.outlier_rate << " % at 2 sigma\n";
    }
    std::cout << out.str();
    return 0;
}

}  // namespace

void register_compress_commands(CLI::App& app, const GlobalOptions& global, Action& action) {
    auto c = std::make_shared<CompressOptions>();
    auto* compress = app.add_subcommand(
        "compress",
        "learn (or use a known alphabet) and write one compact .r3d file; the learned model goes "
        "to X.model.h5 (its alphabet can encode other scans with --alphabet)");
    compress->add_option("--input,-i", c->input, "data set (any supported format)")->required();
    compress->add_option("--out,-o", c->out, "compact file to write (.r3d)")->required();
    compress
        ->add_option("--alphabet,-a", c->alphabet,
                     "encode with the alphabet of this model file (.h5) instead of learning")
        ->check(CLI::ExistingFile);
    compress->add_option("--link-alphabet", c->link_alphabet,
                         "write the alphabet to this .r3a file and reference it by content hash");
    compress->add_option("--target-inliers", c->target_inliers,
                         "share of points within sigma of a decoded point (default: the config's "
                         "codec.target_inliers, 0.95)");
    compress->add_flag("--json", c->json, "print sizes and times as one JSON object");
    compress->add_flag("--serial", c->serial, "run the serial driver instead of the flow graph");
    compress->add_flag(
        "--resume", c->resume,
        "continue an interrupted learning run from its checkpoint (X.model.h5.ckpt)");
    c->config.add_to(*compress);
    compress->callback(
        [c, &global, &action] { action = [c, &global] { return run_compress(*c, global); }; });

    auto d = std::make_shared<DecompressOptions>();
    auto* decompress_cmd = app.add_subcommand(
        "decompress", "decode a .r3d file to points (world frame) with the sensor poses");
    decompress_cmd->add_option("file", d->in, "compact file (.r3d)")
        ->required()
        ->check(CLI::ExistingFile);
    decompress_cmd->add_option("--out,-o", d->out, "output: .ply (poses as comments), .pcd, .h5")
        ->required();
    decompress_cmd->add_option("--alphabet,-a", d->alphabet,
                               "the .r3a file of a linked alphabet (default: next to the .r3d)");
    decompress_cmd->callback([d, &action] { action = [d] { return run_decompress(*d); }; });

    auto m = std::make_shared<MeasureOptions>();
    auto* measure = app.add_subcommand(
        "measure",
        "inliers, outliers (sigma, 2 sigma) and rate of any decoded cloud against the original");
    measure->add_option("--input,-i", m->input, "the original data set")->required();
    measure->add_option("--decoded,-d", m->decoded, "the decoded points (any supported format)")
        ->required();
    measure->add_option("--bytes", m->bytes, "size of the compressed stream, for the rate");
    measure->add_flag("--json", m->json, "one JSON object");
    m->config.add_to(*measure);
    measure->callback([m, &action] { action = [m] { return run_measure(*m); }; });
}

}  // namespace recur3d::pipeline
