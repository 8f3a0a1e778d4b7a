// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/reader_util.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "io/memory_limit.hpp"
#include "stages/alpha_estimation.hpp"

namespace recur3d::io {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

struct PointKey {
    std::array<std::uint32_t, 3> bits;
    bool operator==(const PointKey& o) const { return bits == o.bits; }
};

struct PointKeyHash {
    std::size_t operator()(const PointKey& k) const {
        std::uint64_t h = 1469598103934665603ULL;
        for (const std::uint32_t b : k.bits) h = (h ^ b) * 1099511628211ULL;
        return static_cast<std::size_t>(h ^ (h >> 29));
    }
};

// The keys seen so far: open addressing with linear probing in a power-of-two table sized for
// every point at most half full (std::unordered_set allocates a node a point, and the filter
// was a tenth of a compress).
class SeenKeys {
public:
    explicit SeenKeys(std::size_t capacity) {
        if (capacity >= kEmpty) throw std::length_error("duplicate filter: too many points");
        std::size_t size = 16;
        while (size < 2 * capacity) size *= 2;
        slots_.assign(size, kEmpty);
        keys_.reserve(capacity);
    }
    /// Whether k is new (and now remembered).
    bool insert(const PointKey& k) {
        const std::size_t mask = slots_.size() - 1;
        for (std::size_t i = PointKeyHash{}(k)&mask;; i = (i + 1) & mask) {
            if (slots_[i] == kEmpty) {
                slots_[i] = static_cast<std::uint32_t>(keys_.size());
                keys_.push_back(k);
                return true;
            }
            if (keys_[slots_[i]] == k) return false;
        }
    }

private:
    static constexpr std::uint32_t kEmpty = 0xFFFFFFFFU;
    std::vector<std::uint32_t> slots_;
    std::vector<PointKey> keys_;
};

PointKey key_of(const Point3f& p) {
    PointKey k{};
    for (int i = 0; i < 3; ++i) {
        // +0 and −0 are the same point: compare values, not sign bits.
        const float v = p[i] == 0.0F ? 0.0F : p[i];
        std::memcpy(&k.bits[static_cast<std::size_t>(i)], &v, sizeof v);
    }
    return k;
}

}  // namespace

Scan finish_scan(RawScan raw, const InputConfig& config) {
    // Text readers learn the point count only by reading: what the rest of reading needs is
    // checked here, before the kept copy and the duplicate filter are allocated.
    check_point_memory(raw.source, raw.points.size());
    Scan scan;
    scan.name = std::move(raw.name);
    scan.source = std::move(raw.source);
    scan.T_world_sensor = raw.T_world_file * raw.T_file_sensor;
    scan.raw_points = raw.points.size();
    const Eigen::Vector3d origin = scan.T_world_sensor.translation();
    const double min_r = config.min_range_m;
    const double max_r = config.max_range_m;

    // Skipping the identity keeps coordinates bit-exact (1·(−0) + 0 would turn −0 into +0).
    const bool moved = !raw.T_world_file.matrix().isIdentity(0.0);
    SeenKeys seen(config.drop_duplicates ? raw.points.size() : 0);
    scan.points.reserve(raw.points.size());
    for (const Eigen::Vector3d& p_file : raw.points) {
        if (!p_file.allFinite()) {
            ++scan.dropped.non_finite;
            continue;
        }
        // The range is taken in double before the cast to float, so that gates at round
        // numbers (3DTK: 48 cm) keep exactly the points a double computation keeps.
        const Eigen::Vector3d p_world = moved ? Eigen::Vector3d(raw.T_world_file * p_file) : p_file;
        const double range = (p_world - origin).norm();
        if (range == 0.0) {
            ++scan.dropped.zero_range;
            continue;
        }
        if (range < min_r) {
            ++scan.dropped.too_near;
            continue;
        }
        if (max_r > 0.0 && range >= max_r) {
            ++scan.dropped.out_of_range;
            continue;
        }
        const Point3f q = p_world.cast<float>();
        if (!q.allFinite()) {  // beyond float's range
            ++scan.dropped.non_finite;
            continue;
        }
        if (config.drop_duplicates && !seen.insert(key_of(q))) {
            ++scan.dropped.duplicates;
            continue;
        }
        scan.points.push_back(q);
    }

    // α per axis: config, else file, else estimated from the data.
    bool from_config = false, from_file = false, estimated = false;
    auto pick = [&](double config_deg, double file_rad, double& out) {
        if (config_deg > 0.0) {
            out = config_deg * kRadPerDeg;
            from_config = true;
        } else if (file_rad > 0.0) {
            out = file_rad;
            from_file = true;
        }
    };
    pick(config.alpha_h_deg, raw.alpha_h_rad, scan.alpha_h_rad);
    pick(config.alpha_v_deg, raw.alpha_v_rad, scan.alpha_v_rad);
    if (scan.alpha_h_rad == 0.0 || scan.alpha_v_rad == 0.0) {
        const AlphaEstimate est = estimate_alpha(scan);
        if (est.valid) {
            if (scan.alpha_h_rad == 0.0) scan.alpha_h_rad = est.alpha_h_rad;
            if (scan.alpha_v_rad == 0.0) scan.alpha_v_rad = est.alpha_v_rad;
            estimated = true;
            spdlog::info("{}: estimated alpha_h {:.4f} deg, alpha_v {:.4f} deg from {} points",
                         scan.source, scan.alpha_h_rad / kRadPerDeg, scan.alpha_v_rad / kRadPerDeg,
                         est.samples);
        } else {
            spdlog::warn("{}: too few points ({}) to estimate alpha; alpha left unknown (0)",
                         scan.source, scan.points.size());
        }
    }
    // One label per scan: "estimated" if either axis was, else where the values came from.
    scan.alpha_source = estimated ? "estimated" : from_config ? "config" : from_file ? "file" : "";
    spdlog::debug(
        "{}: {} raw points, {} kept; dropped {} non-finite, {} zero range, {} below min_range_m, "
        "{} out of range, {} duplicates",
        scan.source, scan.raw_points, scan.points.size(), scan.dropped.non_finite,
        scan.dropped.zero_range, scan.dropped.too_near, scan.dropped.out_of_range,
        scan.dropped.duplicates);
    return scan;
}

void check_point_memory(const std::string& path, std::uint64_t points) {
    check_memory(path,
                 "reading " + std::to_string(points) + " points (" +
                     std::to_string(kBytesPerReadPoint) + " bytes each)",
                 checked_mul(path + ": points x bytes per point", points, kBytesPerReadPoint));
}

std::string read_file_bytes(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw std::runtime_error(path + ": expected a file, found a folder");
    // A FIFO or a device (a manifest may name any path) would block or never end.
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
        throw std::runtime_error(path +
                                 ": expected a regular file, found a device, FIFO or socket");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open file for reading");
    std::string bytes;
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw std::runtime_error(path + ": cannot determine the file size");
    check_memory(path, "the whole file read into memory", static_cast<std::uint64_t>(size));
    bytes.resize(static_cast<std::size_t>(size));
    in.seekg(0, std::ios::beg);
    in.read(bytes.data(), size);
    if (in.gcount() != size) throw std::runtime_error(path + ": read error");
    return bytes;
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(tmp + ": cannot open file for writing");
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) {
            out.close();
            std::remove(tmp.c_str());
            throw std::runtime_error(tmp + ": write failed (disk full?)");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot rename " + tmp + " to it: " + ec.message());
    }
}

std::optional<double> parse_double(std::string_view token) {
    if (token.empty()) return std::nullopt;
    if (token.front() == '+') token.remove_prefix(1);
    double value = 0.0;
    const char* end = token.data() + token.size();
    const auto [ptr, ec] = std::from_chars(token.data(), end, value);
    // Out-of-range magnitudes become ±inf, which the non-finite filter then counts.
    if (ec == std::errc::result_out_of_range && ptr == end) {
        return token.front() == '-' ? -HUGE_VAL : HUGE_VAL;
    }
    if (ec != std::errc() || ptr != end) return std::nullopt;
    return value;
}

std::optional<std::size_t> parse_size(std::string_view token) {
    std::size_t value = 0;
    const char* end = token.data() + token.size();
    const auto [ptr, ec] = std::from_chars(token.data(), end, value);
    if (token.empty() || ec != std::errc() || ptr != end) return std::nullopt;
    return value;
}

std::vector<std::string_view> split_tokens(std::string_view line, bool commas) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    auto is_sep = [&](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || (commas && c == ',');
    };
    while (i < line.size()) {
        while (i < line.size() && is_sep(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_sep(line[i])) ++i;
        if (i > start) out.push_back(line.substr(start, i - start));
    }
    return out;
}

void append_number(std::string& out, float value) {
    char buf[32];
    const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
    out.append(buf, ptr);
}

void append_number(std::string& out, double value) {
    char buf[32];
    const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
    out.append(buf, ptr);
}

std::string file_stem(const std::string& path) {
    return std::filesystem::path(path).stem().string();
}

bool LineReader::next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    ++line_;
    return true;
}

}  // namespace recur3d::io
