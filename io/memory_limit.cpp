// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/memory_limit.hpp"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#if defined(__GLIBC__) && !defined(RECUR3D_SANITIZED)
#include <malloc.h>
#endif

namespace recur3d::io {
namespace {

// 0 = not set: the machine's RAM. Atomic because readers run on TBB worker threads.
std::atomic<std::uint64_t> g_limit{0};

constexpr std::uint64_t kUnlimited = std::numeric_limits<std::uint64_t>::max();

}  // namespace

std::uint64_t physical_memory_bytes() {
    // MemTotal is what the kernel can give us; sysconf answers the same on Linux, but
    // /proc/meminfo also works where _SC_PHYS_PAGES is missing.
    std::ifstream in("/proc/meminfo");
    std::string key;
    std::uint64_t kib = 0;
    std::string unit;
    while (in >> key >> kib >> unit) {
        if (key == "MemTotal:") return kib * 1024;
    }
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page > 0)
        return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
    return 0;
}

std::uint64_t memory_limit() {
    const std::uint64_t set = g_limit.load(std::memory_order_relaxed);
    if (set != 0) return set;
    // Read once: the machine's RAM does not change while we run.
    static const std::uint64_t machine = [] {
        const std::uint64_t ram = physical_memory_bytes();
        return ram == 0 ? kUnlimited : ram;
    }();
    return machine;
}

void set_memory_limit(std::uint64_t bytes) { g_limit.store(bytes, std::memory_order_relaxed); }

std::string format_bytes(std::uint64_t bytes) {
    if (bytes < 1024) return std::to_string(bytes) + " bytes";
    const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double v = static_cast<double>(bytes);
    int u = -1;
    while (v >= 1024.0 && u < 5) {
        v /= 1024.0;
        ++u;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, v < 10.0 ? "%.2f %s" : (v < 100.0 ? "%.1f %s" : "%.0f %s"), v,
                  units[u]);
    return buf;
}

void check_memory(const std::string& where, const std::string& what, std::uint64_t bytes) {
    const std::uint64_t limit = memory_limit();
    if (bytes <= limit) return;
    throw MemoryLimitError(where + ": " + what + " needs " + std::to_string(bytes) + " bytes (" +
                           format_bytes(bytes) + "), more than --max-memory " +
                           std::to_string(limit) + " (" + format_bytes(limit) +
                           "); raise --max-memory if the machine has the memory");
}

std::uint64_t checked_mul(const std::string& where, std::uint64_t a, std::uint64_t b) {
    std::uint64_t r = 0;
    if (__builtin_mul_overflow(a, b, &r))
        throw std::runtime_error(where + ": " + std::to_string(a) + " x " + std::to_string(b) +
                                 " overflows 64 bits");
    return r;
}

std::uint64_t checked_add(const std::string& where, std::uint64_t a, std::uint64_t b) {
    std::uint64_t r = 0;
    if (__builtin_add_overflow(a, b, &r))
        throw std::runtime_error(where + ": " + std::to_string(a) + " + " + std::to_string(b) +
                                 " overflows 64 bits");
    return r;
}

std::optional<std::uint64_t> parse_byte_size(std::string_view text) {
    std::size_t i = 0;
    while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.'))
        ++i;
    const std::string number(text.substr(0, i));
    if (number.empty() || number == "." || number.find('.') != number.rfind('.'))
        return std::nullopt;
    std::string suffix(text.substr(i));
    for (char& c : suffix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (!suffix.empty() && suffix.front() == ' ') suffix.erase(0, 1);
    double scale = 1.0;
    if (!suffix.empty() && suffix != "B") {
        const std::string_view letters = "KMGT";
        const auto p = letters.find(suffix.front());
        if (p == std::string_view::npos) return std::nullopt;
        const std::string rest = suffix.substr(1);
        if (!rest.empty() && rest != "B" && rest != "IB") return std::nullopt;
        scale = std::ldexp(1.0, 10 * static_cast<int>(p + 1));
    }
    double value = 0.0;
    std::istringstream s(number);
    s.imbue(std::locale::classic());
    if (!(s >> value) || !std::isfinite(value)) return std::nullopt;
    const double bytes = std::floor(value * scale);
    // 2^64 is exactly representable; anything at or above it does not fit.
    if (!(bytes < 18446744073709551616.0)) return std::nullopt;
    return static_cast<std::uint64_t>(bytes);
}

void tune_allocator() {
#if defined(__GLIBC__) && !defined(RECUR3D_SANITIZED)
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.") != nullptr) return;
    if (std::getenv("MALLOC_MMAP_THRESHOLD_") != nullptr ||
        std::getenv("MALLOC_TRIM_THRESHOLD_") != nullptr)
        return;
    // Setting either fixes both (glibc stops adapting them): both are set.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);   // buffers above 32 MiB still come from mmap
    mallopt(M_TRIM_THRESHOLD, 128 << 20);  // up to 128 MiB free at the heap's top stays
#endif
}

}  // namespace recur3d::io
