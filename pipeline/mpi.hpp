// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The processes of one job (issue 15): a thin layer over MPI (only pipeline/mpi.cpp includes
// mpi.h), and a job of one process when the build has no MPI (RECUR3D_MPI off) or the process
// was not started by mpirun or srun. Every call works in both cases, so the commands are
// written once: a job of one sends nothing and gathers its own bytes.
//
// Usage:
//   const mpi::Session session(argc, argv);     // main: MPI_Init only when launched by mpirun/srun
//   const mpi::Communicator& comm = mpi::world();
//   if (comm.rank() == 0) write(...);           // rank 0 writes every output
//   comm.send(to, tag, bytes); auto b = comm.receive(from, tag);
//   auto all = comm.all_gather(bytes);          // slot r holds rank r's bytes
//
// Waiting polls with short sleeps instead of MPI's busy wait, so a waiting rank leaves its core
// to the others (ranks oversubscribed on a small machine, or a rank beside its own threads).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace recur3d::pipeline::mpi {

/// Whether this binary was built with MPI (-DRECUR3D_MPI=ON).
bool built_with_mpi();

/// Whether the environment says this process is one rank of a launched job (Open MPI's mpirun,
/// srun with PMIx or PMI-2); RECUR3D_MPI_INIT=1 or 0 forces the answer.
bool launched_as_job();

/// The ranks of the job (MPI_COMM_WORLD), or this process alone.
class Communicator {
public:
    int rank() const { return rank_; }  ///< 0 … size() − 1
    int size() const { return size_; }  ///< ranks; 1 without MPI
    bool distributed() const { return size_ > 1; }

    /// Sends bytes to rank `to` under `tag` (>= 0); returns when the buffer may be reused.
    void send(int to, int tag, std::span<const std::uint8_t> bytes) const;
    /// The next message from rank `from` under `tag` (blocks until it arrives).
    std::vector<std::uint8_t> receive(int from, int tag) const;
    /// Every rank's bytes (any sizes), slot r for rank r; a collective call.
    std::vector<std::vector<std::uint8_t>> all_gather(std::span<const std::uint8_t> bytes) const;
    /// Waits for every rank.
    void barrier() const;
    /// Ends every rank of the job with `code` (MPI_Abort); returns only without MPI.
    void abort(int code) const;

    /// Payload bytes this rank sent and received so far (for the cost model).
    std::uint64_t bytes_sent() const { return sent_; }
    std::uint64_t bytes_received() const { return received_; }
    std::uint64_t messages_sent() const { return messages_; }

private:
    friend class Session;
    int rank_ = 0;
    int size_ = 1;
    mutable std::uint64_t sent_ = 0;
    mutable std::uint64_t received_ = 0;
    mutable std::uint64_t messages_ = 0;
};

/// The job's communicator (a job of one until a Session initialised MPI).
const Communicator& world();

/// MPI for the lifetime of main: MPI_Init_thread (funneled: only the main thread calls MPI) if
/// the build has MPI and launched_as_job(), MPI_Finalize at the end. One per process.
class Session {
public:
    Session(int& argc, char**& argv);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

private:
    bool initialised_ = false;
};

/// "rank 1 of 3" for logs ("" in a job of one).
std::string rank_label();

}  // namespace recur3d::pipeline::mpi
