// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The compact file from a model: the alphabet's word points and the instances quantised and
// coded, then, scan by scan, the data points that nothing decoded so far explains within σ_i
// (the residual) coded directly; and back. Pure in-memory work: the commands read and write.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "codec/codec_config.hpp"
#include "codec/instance_coder.hpp"
#include "codec/residual_coder.hpp"
#include "io/r3d_file.hpp"
#include "stages/types.hpp"
#include "stages/word_placement.hpp"

namespace recur3d::pipeline {

using codec::CodecConfig;

/// What compress needs: the data, its σ_i (DataCloud order: scan by scan), a model of it.
struct CompactInput {
    const Dataset* data = nullptr;
    std::span<const double> sigmas;                ///< σ_i of every point, scan by scan
    std::span<const double> sigma_alpha;           ///< per scan: the α σ uses
    double lambda = 1.0;                           ///< σ factor λ
    const Alphabet* alphabet = nullptr;            ///< may be empty (no words)
    const Model* model = nullptr;                  ///< instances (may be empty)
    std::span<const std::uint32_t> instance_scan;  ///< scan of each model instance
    double epsilon_m = 0.0;                        ///< ε of R̂ (for the decoded instance points)
    std::string writer;                            ///< "recur3d VERSION"
    std::string config_yaml;                       ///< stored in the file
};

/// Per scan: what the file spends and what it explains.
struct CompactScanReport {
    std::string name;
    std::size_t points = 0;                ///< N_s
    std::size_t instances = 0;             ///< instances of the scan
    std::size_t instance_bytes = 0;        ///< their stream
    std::size_t covered_by_instances = 0;  ///< points within σ_i of a decoded instance point
    std::size_t covered_by_earlier = 0;    ///< points within σ_i of earlier scans' points
    codec::ResidualReport residual;        ///< rate control
    std::size_t residual_bytes = 0;
};

/// The file and what went into it.
struct CompactResult {
    io::R3dFile file;
    std::vector<io::R3dSection> sections;  ///< bytes per section as serialised
    std::vector<std::uint8_t> bytes;       ///< the serialised file
    std::vector<CompactScanReport> scans;
};

struct CodedScan;

/// Builds a compact file scan by scan, so a data set streams through it: the alphabet once,
/// then per scan (in data-set order) its instances and the points nothing decoded so far
/// explains within σ_i — neither the scan's own instance points nor, with codec.cross_scan,
/// any point of an earlier scan — coded directly. Holds one scan's work plus the decoded
/// points kept for the cross-scan test (12 bytes and a kd-tree entry a decoded point).
/// Deterministic whatever the thread count.
class CompactEncoder {
public:
    CompactEncoder(const CodecConfig& config, std::string writer, std::string config_yaml);
    ~CompactEncoder();
    /// Codes the alphabet's word points (before any scan); ε is R̂'s voxel size.
    void set_alphabet(const Alphabet& alphabet, double epsilon_m);
    /// Codes one scan: σ_i of its points, the α σ uses, λ, and its instances (may be empty).
    const CompactScanReport& add_scan(const Scan& scan,
                                      std::span<const double> sigmas,
                                      double alpha_rad,
                                      double lambda,
                                      std::span<const Instance> instances);
    /// The file (serialised); the encoder is spent afterwards.
    CompactResult finish();

    // Coding split across processes (pipeline/distributed_compress.cpp). Every process keeps the
    // file and the cross-scan index; one codes a scan, the others append its coded bytes. A
    // scan's cross-scan test is split in two: against the scans known early (mark_earlier, while
    // another process codes the scan before), then its unmarked points against the scans added
    // since (add_scan_marked). Same file as add_scan, bit for bit. No instances on this path.
    /// Which points of a scan lie within σ_i of a point decoded so far (2) and how many scans
    /// the encoder held when they were tested.
    struct EarlierMarks {
        std::vector<std::uint8_t> covered;
        std::size_t scans = 0;
    };
    /// Tests `scan` against every decoded point so far (consolidates first).
    EarlierMarks mark_earlier(const Scan& scan, std::span<const double> sigmas);
    /// add_scan without instances, given its marks; the unmarked points are tested against the
    /// scans added since mark_earlier (with no consolidate() in between, else logic_error).
    const CompactScanReport& add_scan_marked(const Scan& scan,
                                             std::span<const double> sigmas,
                                             double alpha_rad,
                                             double lambda,
                                             EarlierMarks marks);
    /// Appends a scan another process coded: its record, residual and report as it made them.
    void add_coded_scan(io::R3dScan info, codec::ResidualScan residual, CompactScanReport report);
    /// Appends a scan code_scan_alone coded, its instances too (not with codec.cross_scan:
    /// logic_error, since the cross-scan index would need its instance points).
    void add_coded_scan(CodedScan scan);
    /// The alphabet's words as the decoder sees them (empty before set_alphabet).
    const codec::DecodedAlphabet& alphabet() const;
    /// Moves the scans added by add_scan_marked and add_coded_scan into the cross-scan index
    /// proper (kept apart until then so that add_scan_marked tests against them alone).
    void consolidate();
    /// The file so far (scans, residuals, reports), before finish().
    const CompactResult& so_far() const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// A scan coded on its own: with codec.cross_scan off no scan depends on another, so scans can
/// be coded in parallel (threads, MPI ranks) and appended in order with add_coded_scan. The
/// same record, instances, residual and report as CompactEncoder::add_scan makes.
struct CodedScan {
    io::R3dScan info;
    io::R3dInstances instances;  ///< empty without instances
    codec::ResidualScan residual;
    CompactScanReport report;
};
/// `alphabet`: the words as the decoder sees them (CompactEncoder::alphabet()), needed when
/// `instances` is not empty. `beat_bytes`: a caller that keeps the result only if its instances
/// and residual take fewer bytes than that (compress --alphabet against the direct coding) gives
/// it, and the residual is then not coded when its price shows that it cannot
/// (report.residual.given_up; codec::encode_residual's give_up_bits). `buckets`: the scan's
/// points in place_words' buckets (built from `scan` and `sigmas`), if the caller has them;
/// then the points the instances explain are found from the instances' points through them
/// instead of through a tree of those points (the same answer, in less time). `reuse`: kept by
/// the scan's direct coding (no instances) and used by its coding with instances, which then
/// need not recompute what the two share (codec::ResidualReuse; the same result). `on_priced`:
/// called with the residual's price once it is known (codec::encode_residual's).
CodedScan code_scan_alone(const Scan& scan,
                          std::span<const double> sigmas,
                          double alpha_rad,
                          double lambda,
                          const CodecConfig& config,
                          const codec::DecodedAlphabet* alphabet = nullptr,
                          std::span<const Instance> instances = {},
                          std::optional<std::size_t> beat_bytes = std::nullopt,
                          const SphericalBuckets* buckets = nullptr,
                          codec::ResidualReuse* reuse = nullptr,
                          const std::function<void(double)>& on_priced = {});

/// Builds the compact file of a data set in memory (a CompactEncoder fed scan by scan).
CompactResult compress_model(const CompactInput& input, const CodecConfig& config);

/// The decoded data set: per scan the points (instance points of the scan's instances, then
/// the residual), world frame, with the sensor pose and α from the file.
Dataset decompress(const io::R3dFile& file, const codec::DecodedAlphabet* linked = nullptr);

/// The word points of a file's alphabet (embedded, or `linked` if the file links one).
codec::DecodedAlphabet file_alphabet(const io::R3dFile& file, const codec::DecodedAlphabet* linked);

}  // namespace recur3d::pipeline
