// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "pipeline/distributed.hpp"

namespace recur3d::pipeline {
namespace {

void put(std::vector<std::uint8_t>& out, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get(std::span<const std::uint8_t> b, std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t{b[at + static_cast<std::size_t>(i)]} << (8 * i);
    return v;
}
std::uint64_t bits(double d) {
    std::uint64_t b = 0;
    std::memcpy(&b, &d, 8);
    return b;
}
double from_bits(std::uint64_t b) {
    double d = 0.0;
    std::memcpy(&d, &b, 8);
    return d;
}

}  // namespace

namespace {

// What this rank did over the rounds, logged when the run drops its evaluator (the cost model in
// docs/performance.md; ranks other than 0 log it with --verbose).
struct RoundStats {
    std::size_t rounds = 0;
    std::size_t candidates = 0;  // evaluated on this rank
    std::size_t bytes = 0;       // all-gathered, every rank's slots
    double evaluate_s = 0.0;
    double gather_s = 0.0;  // the all-gather, including waiting for the slowest rank
    ~RoundStats() {
        if (rounds > 0)
            spdlog::info(
                "learning over MPI ranks: {} {} rounds, {} candidates evaluated here in {:.2f} s, "
                "{:.2f} s in the all-gathers ({} B of results, {:.0f} B a round)",
                mpi::rank_label(), rounds, candidates, evaluate_s, gather_s, bytes,
                static_cast<double>(bytes) / static_cast<double>(rounds));
    }
};

}  // namespace

RoundEvaluator distributed_round_evaluator(const mpi::Communicator& comm) {
    auto stats = std::make_shared<RoundStats>();
    return [&comm, stats](const AlphabetLearner& learner, std::span<const std::uint32_t> batch) {
        using Clock = std::chrono::steady_clock;
        const auto t0 = Clock::now();
        const auto ranks = static_cast<std::size_t>(comm.size());
        const auto me = static_cast<std::size_t>(comm.rank());
        // Slots i ≡ me (mod N): round robin, so a round of fewer candidates than ranks still
        // spreads, and each rank's share is known to all without a message.
        std::vector<std::uint32_t> mine;
        for (std::size_t i = me; i < batch.size(); i += ranks) mine.push_back(batch[i]);
        const std::vector<BicTerms> terms = learner.evaluate(mine);
        std::vector<std::uint8_t> bytes;
        bytes.reserve(terms.size() * kBytesPerCandidateTerms);
        for (const BicTerms& t : terms) {
            // The doubles as their bits: every rank then compares the same numbers.
            put(bytes, bits(t.log_likelihood));
            put(bytes, t.k);
            put(bytes, t.word_points);
            put(bytes, t.instances);
            put(bytes, t.reconstruction_size);
            put(bytes, t.covered);
            put(bytes, bits(t.bic));
        }
        const auto t1 = Clock::now();
        const auto all = comm.all_gather(bytes);
        const auto t2 = Clock::now();
        ++stats->rounds;
        stats->candidates += mine.size();
        stats->bytes += batch.size() * kBytesPerCandidateTerms;
        stats->evaluate_s += std::chrono::duration<double>(t1 - t0).count();
        stats->gather_s += std::chrono::duration<double>(t2 - t1).count();
        std::vector<BicTerms> out(batch.size());
        for (std::size_t r = 0; r < ranks; ++r) {
            const std::size_t expected = (batch.size() + ranks - 1 - r) / ranks;
            if (all[r].size() != expected * kBytesPerCandidateTerms)
                throw std::runtime_error("learning round: rank " + std::to_string(r) + " sent " +
                                         std::to_string(all[r].size()) + " bytes, expected " +
                                         std::to_string(expected * kBytesPerCandidateTerms));
            for (std::size_t j = 0; j < expected; ++j) {
                const std::size_t at = j * kBytesPerCandidateTerms;
                BicTerms& t = out[r + j * ranks];
                t.log_likelihood = from_bits(get(all[r], at));
                t.k = static_cast<std::size_t>(get(all[r], at + 8));
                t.word_points = static_cast<std::size_t>(get(all[r], at + 16));
                t.instances = static_cast<std::size_t>(get(all[r], at + 24));
                t.reconstruction_size = static_cast<std::size_t>(get(all[r], at + 32));
                t.covered = static_cast<std::size_t>(get(all[r], at + 40));
                t.bic = from_bits(get(all[r], at + 48));
            }
        }
        return out;
    };
}

}  // namespace recur3d::pipeline
