// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#ifdef RECUR3D_MPI
// The C API only: Open MPI's mpi.h would pull in its deprecated C++ bindings (libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace recur3d::pipeline::mpi {
namespace {

Communicator g_world;  // the one per process; a job of one until Session fills it in

bool env_set(const char* name) {
    const char* v = std::getenv(name);
    return v != nullptr && *v != '\0';
}

#ifdef RECUR3D_MPI
int to_int(std::size_t n, const char* what) {
    if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw std::runtime_error(std::string("MPI: a message of ") + std::to_string(n) +
                                 " bytes is larger than MPI's int count (" + what + ")");
    return static_cast<int>(n);
}

// Polls `done` with sleeps growing from 20 µs to 1 ms: MPI_Wait would spin on the core. A signal
// does not end the wait: the peers are alive (a dead one ends the job through mpirun or srun),
// and a learning run checks for the signal after the round, with its checkpoint.
template <class Done>
void wait_polling(Done&& done) {
    auto pause = std::chrono::microseconds(20);
    while (!done()) {
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 2, std::chrono::microseconds(1000));
    }
}

void check(int rc, const char* call) {
    if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + call + " failed");
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef RECUR3D_MPI
    return true;
#else
    return false;
#endif
}

bool launched_as_job() {
    if (const char* force = std::getenv("RECUR3D_MPI_INIT"); force != nullptr && *force != '\0')
        return std::string(force) != "0";
    // mpirun (Open MPI), srun --mpi=pmix, srun --mpi=pmi2.
    return env_set("OMPI_COMM_WORLD_SIZE") || env_set("PMIX_RANK") || env_set("PMI_RANK");
}

const Communicator& world() { return g_world; }

std::string rank_label() {
    if (!g_world.distributed()) return "";
    return "rank " + std::to_string(g_world.rank()) + " of " + std::to_string(g_world.size());
}

Session::Session([[maybe_unused]] int& argc, [[maybe_unused]] char**& argv) {
#ifdef RECUR3D_MPI
    if (!launched_as_job()) return;
    int provided = 0;
    check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    initialised_ = true;
    // Errors come back as codes (turned into exceptions here), not as an abort inside MPI.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &g_world.size_);
#endif
}

Session::~Session() {
#ifdef RECUR3D_MPI
    if (initialised_) MPI_Finalize();
#endif
}

void Communicator::send([[maybe_unused]] int to,
                        [[maybe_unused]] int tag,
                        [[maybe_unused]] std::span<const std::uint8_t> bytes) const {
#ifdef RECUR3D_MPI
    if (size_ < 2) throw std::logic_error("Communicator::send in a job of one");
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Isend(bytes.data(), to_int(bytes.size(), "send"), MPI_BYTE, to, tag, MPI_COMM_WORLD,
                    &req),
          "MPI_Isend");
    wait_polling([&] {
        int flag = 0;
        check(MPI_Test(&req, &flag, MPI_STATUS_IGNORE), "MPI_Test");
        return flag != 0;
    });
    sent_ += bytes.size();
    ++messages_;
#else
    throw std::logic_error("Communicator::send: this build has no MPI");
#endif
}

std::vector<std::uint8_t> Communicator::receive([[maybe_unused]] int from,
                                                [[maybe_unused]] int tag) const {
#ifdef RECUR3D_MPI
    if (size_ < 2) throw std::logic_error("Communicator::receive in a job of one");
    MPI_Message msg = MPI_MESSAGE_NULL;
    MPI_Status status;
    wait_polling([&] {
        int flag = 0;
        check(MPI_Improbe(from, tag, MPI_COMM_WORLD, &flag, &msg, &status), "MPI_Improbe");
        return flag != 0;
    });
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(count));
    check(MPI_Mrecv(bytes.data(), count, MPI_BYTE, &msg, MPI_STATUS_IGNORE), "MPI_Mrecv");
    received_ += bytes.size();
    return bytes;
#else
    throw std::logic_error("Communicator::receive: this build has no MPI");
#endif
}

std::vector<std::vector<std::uint8_t>> Communicator::all_gather(
    std::span<const std::uint8_t> bytes) const {
    if (size_ < 2) return {std::vector<std::uint8_t>(bytes.begin(), bytes.end())};
#ifdef RECUR3D_MPI
    const auto n = static_cast<std::size_t>(size_);
    const auto wait = [](MPI_Request& req) {
        wait_polling([&] {
            int flag = 0;
            check(MPI_Test(&req, &flag, MPI_STATUS_IGNORE), "MPI_Test");
            return flag != 0;
        });
    };
    int mine = to_int(bytes.size(), "all_gather");
    std::vector<int> counts(n), offsets(n);
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Iallgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD, &req),
          "MPI_Iallgather");
    wait(req);
    std::size_t total = 0;
    for (std::size_t r = 0; r < n; ++r) {
        offsets[r] = to_int(total, "all_gather");
        total += static_cast<std::size_t>(counts[r]);
    }
    std::vector<std::uint8_t> all(std::max<std::size_t>(total, 1));
    check(MPI_Iallgatherv(bytes.data(), mine, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                          MPI_BYTE, MPI_COMM_WORLD, &req),
          "MPI_Iallgatherv");
    wait(req);
    std::vector<std::vector<std::uint8_t>> out(n);
    for (std::size_t r = 0; r < n; ++r)
        out[r].assign(all.begin() + offsets[r], all.begin() + offsets[r] + counts[r]);
    sent_ += bytes.size() * (n - 1);  // what an allgather moves from this rank at most
    received_ += total - bytes.size();
    ++messages_;
    return out;
#else
    return {};
#endif
}

void Communicator::barrier() const {
#ifdef RECUR3D_MPI
    if (size_ < 2) return;
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Ibarrier(MPI_COMM_WORLD, &req), "MPI_Ibarrier");
    wait_polling([&] {
        int flag = 0;
        check(MPI_Test(&req, &flag, MPI_STATUS_IGNORE), "MPI_Test");
        return flag != 0;
    });
#endif
}

void Communicator::abort([[maybe_unused]] int code) const {
#ifdef RECUR3D_MPI
    if (size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
}

}  // namespace recur3d::pipeline::mpi
