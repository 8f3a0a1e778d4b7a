// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "io/r3d_file.hpp"
#include "pipeline/distributed.hpp"
#include "pipeline/estimate.hpp"
#include "pipeline/progress.hpp"
#include "stages/likelihood.hpp"

namespace recur3d::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kScanTag = 15;  // scans between a pair of ranks arrive in order (MPI's rule)

// A coded scan as it travels: its record and residual as a one-scan .r3d (the file's own
// layout, CRCs and all), then the numbers of its report.
class Writer {
public:
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void f64(double v) {
        std::uint64_t b = 0;
        std::memcpy(&b, &v, 8);
        u64(b);
    }
    std::vector<std::uint8_t> bytes;
};

class Reader {
public:
    Reader(std::span<const std::uint8_t> b, std::string what) : b_(b), what_(std::move(what)) {}
    std::uint64_t u64() {
        if (at_ + 8 > b_.size()) throw std::runtime_error(what_ + ": message too short");
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i)
            v |= std::uint64_t{b_[at_ + static_cast<std::size_t>(i)]} << (8 * i);
        at_ += 8;
        return v;
    }
    double f64() {
        const std::uint64_t b = u64();
        double v = 0.0;
        std::memcpy(&v, &b, 8);
        return v;
    }
    std::span<const std::uint8_t> take(std::size_t n) {
        if (at_ + n > b_.size()) throw std::runtime_error(what_ + ": message too short");
        const auto s = b_.subspan(at_, n);
        at_ += n;
        return s;
    }
    const std::string& what() const { return what_; }

private:
    std::span<const std::uint8_t> b_;
    std::string what_;
    std::size_t at_ = 0;
};

std::vector<std::uint8_t> pack_last_scan(const CompactResult& so_far) {
    io::R3dFile one;
    one.scans.push_back(so_far.file.scans.back());
    one.instances.push_back(so_far.file.instances.back());
    one.residual.push_back(so_far.file.residual.back());
    const std::vector<std::uint8_t> file = io::serialize_r3d(one);
    const CompactScanReport& r = so_far.scans.back();
    Writer w;
    w.u64(file.size());
    w.bytes.insert(w.bytes.end(), file.begin(), file.end());
    for (const std::size_t v :
         {r.points, r.covered_by_earlier, r.residual.points, r.residual.already_covered,
          r.residual.coded_points, r.residual.inliers, r.residual_bytes})
        w.u64(v);
    w.f64(r.residual.angle_factor);
    w.f64(r.residual.range_factor);
    w.u64(r.residual.target_met ? 1 : 0);
    return std::move(w.bytes);
}

void unpack_scan(std::span<const std::uint8_t> bytes,
                 const std::string& what,
                 CompactEncoder& enc) {
    Reader rd(bytes, what);
    const std::uint64_t n = rd.u64();
    io::R3dFile one = io::parse_r3d(rd.take(static_cast<std::size_t>(n)), what);
    if (one.scans.size() != 1 || one.residual.size() != 1)
        throw std::runtime_error(what + ": not one coded scan");
    CompactScanReport r;
    r.name = one.scans[0].name;
    r.points = static_cast<std::size_t>(rd.u64());
    r.covered_by_earlier = static_cast<std::size_t>(rd.u64());
    r.residual.points = static_cast<std::size_t>(rd.u64());
    r.residual.already_covered = static_cast<std::size_t>(rd.u64());
    r.residual.coded_points = static_cast<std::size_t>(rd.u64());
    r.residual.inliers = static_cast<std::size_t>(rd.u64());
    r.residual_bytes = static_cast<std::size_t>(rd.u64());
    r.residual.angle_factor = rd.f64();
    r.residual.range_factor = rd.f64();
    r.residual.target_met = rd.u64() != 0;
    enc.add_coded_scan(std::move(one.scans[0]), std::move(one.residual[0]), std::move(r));
}

std::size_t env_size(const char* name, std::size_t fallback) {
    const char* v = std::getenv(name);
    return v != nullptr && *v != '\0' ? static_cast<std::size_t>(std::strtoull(v, nullptr, 10))
                                      : fallback;
}

// Where a rank's time went (seconds), for the log and the cost model in docs/performance.md.
struct RankTimes {
    double read = 0.0;    // read a scan and its σ_i
    double mark = 0.0;    // the test against the scans known early
    double code = 0.0;    // the rest of the test, the coding, decoding into the index
    double send = 0.0;    // sending the coded scan
    double wait = 0.0;    // waiting for the scan before (receive)
    double append = 0.0;  // decoding a received scan into the index
    double merge = 0.0;   // consolidating the index
    std::uint64_t bytes_sent = 0;
    std::uint64_t bytes_received = 0;
    std::uint64_t own_scans = 0;
};

}  // namespace

CompressOutcome compress_distributed(const io::ScanSource& source,
                                     const PipelineConfig& config,
                                     const CompressRequest& request,
                                     const mpi::Communicator& comm) {
    const auto t0 = Clock::now();
    const std::size_t n_scans = source.size();
    if (n_scans == 0) throw std::runtime_error(source.name() + ": the data set has no scans");
    const auto ranks = static_cast<std::size_t>(comm.size());
    const auto me = static_cast<std::size_t>(comm.rank());
    const auto owner = [&](std::size_t s) { return static_cast<int>(s % ranks); };
    CompactEncoder encoder(config.codec, std::string("recur3d ") + RECUR3D_VERSION_STRING,
                           compact_config_text(config));
    Progress progress("compress", n_scans, request.show_progress && me == 0);
    // For the killed-rank test only: this rank dies (SIGKILL) once it has handled k scans.
    const std::size_t fail_rank = env_size("RECUR3D_TEST_FAIL_RANK", ranks);
    const std::size_t fail_after = env_size("RECUR3D_TEST_FAIL_AFTER_SCANS", n_scans);

    struct Own {
        std::size_t index = 0;
        Scan scan;
        std::vector<double> sigmas;
        double alpha = 0.0;
        std::optional<CompactEncoder::EarlierMarks> marks;
    };
    RankTimes times;
    const auto timed = [](double& acc, auto&& f) {
        const auto t = Clock::now();
        f();
        acc += std::chrono::duration<double>(Clock::now() - t).count();
    };
    const auto load = [&](std::size_t s) {
        Own o;
        timed(times.read, [&] {
            o.index = s;
            o.scan = source.read(s);
            o.sigmas.reserve(o.scan.points.size());
            append_scan_sigmas(o.scan, s, config.likelihood, o.sigmas);
            o.alpha = sigma_alpha_rad(o.scan, config.likelihood);
        });
        return o;
    };
    std::optional<Own> own;
    if (me < n_scans) {
        own = load(me);
        // This rank holds one scan in flight, the decoded index and the coded bytes.
        check_estimate(
            estimate_streaming(n_scans, own->scan.points.size(), 1,
                               static_cast<unsigned>(tbb::this_task_arena::max_concurrency()),
                               config.codec.cross_scan),
            "compress", request.input_path.empty() ? source.name() : request.input_path,
            "compress fewer scans at once (--set input.max_scans=N)");
    }
    std::size_t points = 0, residual_bytes = 0;
    // Without the cross-scan test (codec.cross_scan off, the default) no scan depends on
    // another: every rank codes its scans at once and sends them to rank 0, which appends them
    // in order. With it, scan t waits for scan t − 1's decoded points: a chain across the ranks.
    const bool independent = !config.codec.cross_scan;
    // Scan t, coded on its owner, appended here.
    const auto receive_scan = [&](std::size_t t) {
        std::vector<std::uint8_t> msg;
        timed(times.wait, [&] { msg = comm.receive(owner(t), kScanTag); });
        timed(times.append, [&] {
            unpack_scan(msg, "scan " + std::to_string(t) + " from rank " + std::to_string(owner(t)),
                        encoder);
        });
    };
    // This rank's scan t is coded: load its next one.
    const auto next_own = [&](std::size_t t) {
        ++times.own_scans;
        own.reset();
        if (t + ranks < n_scans) own = load(t + ranks);
    };
    for (std::size_t t = 0; t < n_scans; ++t) {
        if (me == fail_rank && t == fail_after) {
            spdlog::warn("RECUR3D_TEST_FAIL_RANK: {} dies after {} scans", mpi::rank_label(), t);
            std::raise(SIGKILL);
        }
        if (independent) {
            if (owner(t) == comm.rank()) {
                timed(times.code, [&] {
                    CodedScan c = code_scan_alone(own->scan, own->sigmas, own->alpha,
                                                  config.likelihood.lambda, config.codec);
                    encoder.add_coded_scan(std::move(c.info), std::move(c.residual),
                                           std::move(c.report));
                });
                if (me != 0) {
                    const std::vector<std::uint8_t> msg = pack_last_scan(encoder.so_far());
                    timed(times.send, [&] { comm.send(0, kScanTag, msg); });
                }
                next_own(t);
            } else if (me == 0) {
                receive_scan(t);
            } else {
                continue;  // another rank's scan, not needed here
            }
        } else if (owner(t) == comm.rank()) {
            if (!own->marks)
                timed(times.mark,
                      [&] { own->marks = encoder.mark_earlier(own->scan, own->sigmas); });
            timed(times.code, [&] {
                encoder.add_scan_marked(own->scan, own->sigmas, own->alpha,
                                        config.likelihood.lambda, std::move(*own->marks));
            });
            const std::vector<std::uint8_t> msg = pack_last_scan(encoder.so_far());
            // The next scan's owner first: it waits for these bytes, the others do not yet.
            timed(times.send, [&] {
                for (std::size_t k = 1; k < ranks; ++k) comm.send(owner(t + k), kScanTag, msg);
            });
            timed(times.merge, [&] { encoder.consolidate(); });
            next_own(t);
        } else {
            // Test the next own scan against all that is known while scan t is coded elsewhere.
            if (own && own->index == t + 1)
                timed(times.mark,
                      [&] { own->marks = encoder.mark_earlier(own->scan, own->sigmas); });
            receive_scan(t);
        }
        const CompactScanReport& r = encoder.so_far().scans.back();
        points += r.points;
        residual_bytes += r.residual_bytes;
        progress.update(t + 1,
                        fmt::format("{} points, {:.2f} bits a point", points,
                                    8.0 * static_cast<double>(residual_bytes) /
                                        static_cast<double>(std::max<std::size_t>(points, 1))));
    }
    progress.finish();
    times.bytes_sent = comm.bytes_sent();
    times.bytes_received = comm.bytes_received();

    // Where each rank's time went, logged by rank 0 (one all-gather of a few numbers).
    Writer w;
    for (const double v :
         {times.read, times.mark, times.code, times.send, times.wait, times.append, times.merge})
        w.f64(v);
    w.u64(times.bytes_sent);
    w.u64(times.bytes_received);
    w.u64(times.own_scans);
    const auto all = comm.all_gather(w.bytes);
    if (me == 0)
        for (std::size_t r = 0; r < all.size(); ++r) {
            Reader rd(all[r], "times of rank " + std::to_string(r));
            double v[7];
            for (double& x : v) x = rd.f64();
            const std::uint64_t sent = rd.u64(), received = rd.u64(), scans = rd.u64();
            spdlog::info(
                "compress: rank {}: {} scans; read+σ {:.2f} s, early test {:.2f} s, code {:.2f} s, "
                "send {:.2f} s, wait {:.2f} s, append {:.2f} s, merge {:.2f} s; sent {} B, "
                "received {} B",
                r, scans, v[0], v[1], v[2], v[3], v[4], v[5], v[6], sent, received);
        }

    CompressOutcome out;
    out.compact = encoder.finish();
    out.codec_s = std::chrono::duration<double>(Clock::now() - t0).count();
    complete_direct_outcome(out);  // logs on rank 0 (the others log warnings only)
    return out;
}

}  // namespace recur3d::pipeline
