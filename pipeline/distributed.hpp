// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// One data set across the ranks of an MPI job (issue 15, pipeline/mpi.hpp): the streamed
// compress with its scans shared out, and the learning rounds with their candidates shared
// out. Both give the files of one process, bit for bit, at any rank count; rank 0 writes them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "io/dataset_reader.hpp"
#include "pipeline/compress.hpp"
#include "pipeline/mpi.hpp"
#include "pipeline/run.hpp"

namespace recur3d::pipeline {

/// compress_streaming across the ranks of `comm`. Scan s belongs to rank s mod N, which reads
/// it, computes its σ_i and codes it; its coded bytes go to every other rank, which decodes
/// them into its own cross-scan index (and rank 0 into the file). The chain stays serial — scan
/// s is tested against the decoded points of scans 0…s−1 — but the owner of s tests it against
/// 0…s−2 while scan s−1 is being coded elsewhere, so only the test against s−1 and the coding
/// itself wait for s−1. Communication per scan: its coded bytes (≈ 0.4 B a point) to N − 1
/// ranks. Every rank returns the whole outcome (the same file).
CompressOutcome compress_distributed(const io::ScanSource& source,
                                     const PipelineConfig& config,
                                     const CompressRequest& request,
                                     const mpi::Communicator& comm);

/// A learning round over the ranks of `comm`: rank r evaluates the candidates i ≡ r (mod N) of
/// the round, then one all-gather of the exact results (the BIC terms as their bits) gives
/// every rank every slot, so every rank accepts the same candidate and stays in the same
/// state. Each rank holds the whole learner: this divides the candidates' work, not memory.
RoundEvaluator distributed_round_evaluator(const mpi::Communicator& comm);

/// Bytes a learning round's all-gather carries per candidate (the cost model).
inline constexpr std::size_t kBytesPerCandidateTerms = 7 * 8;

}  // namespace recur3d::pipeline
