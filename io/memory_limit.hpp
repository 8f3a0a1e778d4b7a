// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The process-wide memory budget (`--max-memory`) and the checks every reader runs on sizes a
// file declares before allocating anything for them.
//
// Usage:
//   io::set_memory_limit(8ULL << 30);                       // main, from --max-memory
//   const std::uint64_t bytes = io::checked_mul(path + ": points", n, 24);  // throws on overflow
//   io::check_memory(path, "POINTS 400000000 x 24 bytes", bytes);    // throws above the limit
//   const std::uint64_t budget = io::memory_limit();        // e.g. a pre-run estimate (issue 13)
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

// Defined when ASan or TSan replace malloc and new (GCC's and clang's spellings): the program
// then leaves the allocator to them (tune_allocator, pipeline/main.cpp's operator new).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RECUR3D_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define RECUR3D_SANITIZED 1
#endif
#endif

namespace recur3d::io {

/// An input that declares, or is estimated to need, more memory than --max-memory allows.
struct MemoryLimitError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Total physical memory of the machine in bytes (/proc/meminfo MemTotal, else sysconf); 0 if
/// neither can be read.
std::uint64_t physical_memory_bytes();

/// The budget in bytes: what set_memory_limit set, else physical_memory_bytes() (no limit when
/// that is unknown: then the largest uint64).
std::uint64_t memory_limit();

/// Sets the budget for the whole process (main, from --max-memory); 0 restores the default.
void set_memory_limit(std::uint64_t bytes);

/// Throws MemoryLimitError "WHERE: WHAT needs N bytes (X GiB), more than --max-memory M (Y GiB)"
/// if bytes > memory_limit().
void check_memory(const std::string& where, const std::string& what, std::uint64_t bytes);

/// a·b, or std::runtime_error "WHERE: a x b overflows 64 bits" if the product does not fit.
std::uint64_t checked_mul(const std::string& where, std::uint64_t a, std::uint64_t b);

/// a + b, or std::runtime_error "WHERE: a + b overflows 64 bits".
std::uint64_t checked_add(const std::string& where, std::uint64_t a, std::uint64_t b);

/// A size with an optional binary suffix, as --max-memory takes it: "4096", "512M", "8G", "1.5T",
/// "64KiB" (K, M, G, T = 2^10, 2^20, 2^30, 2^40; an optional "B" or "iB" after the letter).
/// nullopt if the text is not such a size or does not fit 64 bits.
std::optional<std::uint64_t> parse_byte_size(std::string_view text);

/// "1.5 GiB", "512 MiB", "42 bytes": bytes for messages.
std::string format_bytes(std::uint64_t bytes);

/// Fixes glibc malloc's mmap and trim thresholds (32 MiB, 128 MiB) instead of its adaptive
/// ones, which with several threads hand the coder's per-scan buffers back to the kernel at
/// every free (page faults: corridor_31 at 2 threads 0.80 -> 0.68 s, docs/performance.md).
/// Call once at start, before threads. Does nothing under the sanitizers, without glibc, or
/// when the user set GLIBC_TUNABLES' glibc.malloc.* or MALLOC_MMAP/TRIM_THRESHOLD_.
void tune_allocator();

}  // namespace recur3d::io
