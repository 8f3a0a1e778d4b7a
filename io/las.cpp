// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Field offsets are those of the ASPRS LAS 1.4 R15 specification, Table 3 (public header
// block) and Tables 7–16 (point data records); LAS 1.0–1.3 headers are prefixes of it.
#include "io/las.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace recur3d::io {
namespace {

// Little-endian reads from the file bytes (the caller checked the bounds).
template <class T>
T get(const std::string& bytes, std::size_t offset) {
    T v;
    std::memcpy(&v, bytes.data() + offset, sizeof v);
    return v;
}

template <class T>
void put(std::string& bytes, std::size_t offset, T v) {
    std::memcpy(bytes.data() + offset, &v, sizeof v);
}

// The smallest record of each point data record format (Tables 7–16).
std::size_t min_record_length(int format) {
    switch (format) {
        case 0:
            return 20;
        case 1:
            return 28;
        case 2:
            return 26;
        case 3:
            return 34;
        case 6:
            return 30;
        case 7:
            return 36;
        case 8:
            return 38;
        default:
            return 0;
    }
}

constexpr std::size_t kHeader12 = 227;  // LAS 1.0–1.2 public header size
constexpr std::size_t kHeader14 = 375;  // LAS 1.4

}  // namespace

RawScan read_las_raw(const std::string& path, const InputConfig& config) {
    const std::string bytes = read_file_bytes(path);
    const auto fail = [&](const std::string& what) {
        throw std::runtime_error(path + ": " + what);
    };
    if (bytes.size() < kHeader12 || bytes.compare(0, 4, "LASF") != 0)
        fail("not a LAS file (expected the signature 'LASF' and a header of at least 227 bytes)");
    const int major = static_cast<unsigned char>(bytes[24]);
    const int minor = static_cast<unsigned char>(bytes[25]);
    if (major != 1 || minor > 4)
        fail("LAS version " + std::to_string(major) + "." + std::to_string(minor) +
             " is not supported (1.0 to 1.4)");
    const std::size_t header_size = get<std::uint16_t>(bytes, 94);
    const std::size_t point_offset = get<std::uint32_t>(bytes, 96);
    const int raw_format = static_cast<unsigned char>(bytes[104]);
    const std::size_t record_length = get<std::uint16_t>(bytes, 105);
    std::uint64_t count = get<std::uint32_t>(bytes, 107);
    if (raw_format & 0xC0)
        fail("compressed point records (LAZ) are not supported; decompress it first (laszip)");
    const int format = raw_format & 0x3F;
    const std::size_t min_length = min_record_length(format);
    if (min_length == 0)
        fail("point data record format " + std::to_string(format) +
             " is not supported (0-3 and 6-8)");
    if (header_size < kHeader12 || header_size > bytes.size())
        fail("header size " + std::to_string(header_size) + " outside the file (" +
             std::to_string(bytes.size()) + " bytes)");
    if (minor >= 4) {
        if (header_size < kHeader14)
            fail("LAS 1.4 header size " + std::to_string(header_size) + ", expected >= 375");
        const std::uint64_t count14 = get<std::uint64_t>(bytes, 247);
        if (count == 0 || count14 != 0) count = count14;  // the legacy count is 0 for formats ≥ 6
    }
    if (record_length < min_length)
        fail("point record length " + std::to_string(record_length) + " is below the " +
             std::to_string(min_length) + " bytes of format " + std::to_string(format));
    if (point_offset < header_size || point_offset > bytes.size())
        fail("offset to point data " + std::to_string(point_offset) + " outside the file");
    const std::uint64_t available = (bytes.size() - point_offset) / record_length;
    if (count > available)
        fail("header declares " + std::to_string(count) + " points, the file holds " +
             std::to_string(available) + " records of " + std::to_string(record_length) + " bytes");
    double scale[3], offset[3];
    for (int a = 0; a < 3; ++a) {
        scale[a] = get<double>(bytes, 131 + 8 * static_cast<std::size_t>(a));
        offset[a] = get<double>(bytes, 155 + 8 * static_cast<std::size_t>(a));
        if (!std::isfinite(scale[a]) || scale[a] == 0.0 || !std::isfinite(offset[a]))
            fail("scale or offset of axis " + std::string(1, "xyz"[a]) + " is zero or not finite");
    }
    const double unit = unit_scale(config, 1.0);
    RawScan raw;
    raw.name = file_stem(path);
    raw.source = path;
    raw.points.reserve(static_cast<std::size_t>(count));
    for (std::uint64_t i = 0; i < count; ++i) {
        const std::size_t at = point_offset + static_cast<std::size_t>(i) * record_length;
        Eigen::Vector3d p;
        for (int a = 0; a < 3; ++a)
            p[a] = (static_cast<double>(
                        get<std::int32_t>(bytes, at + 4 * static_cast<std::size_t>(a))) *
                        scale[a] +
                    offset[a]) *
                   unit;
        raw.points.push_back(p);
    }
    return raw;
}

Scan read_las(const std::string& path, const InputConfig& config) {
    return finish_scan(read_las_raw(path, config), config);
}

void write_las(const std::string& path, const PointCloud& points) {
    constexpr double kScale = 1e-4;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const Point3f& p : points) {
        if (!p.allFinite())
            throw std::runtime_error(path + ": LAS cannot store a non-finite point");
        lo = lo.cwiseMin(p.cast<double>());
        hi = hi.cwiseMax(p.cast<double>());
    }
    if (points.empty()) lo = hi = Eigen::Vector3d::Zero();
    const Eigen::Vector3d offset = lo.array().floor();
    if (((hi - offset) / kScale).maxCoeff() > 2147483647.0)
        throw std::runtime_error(path + ": the points span more than 214 km, beyond LAS int32 at " +
                                 "0.1 mm");
    std::string bytes(kHeader12 + 20 * points.size(), '\0');
    bytes.replace(0, 4, "LASF");
    bytes[24] = 1;  // version 1.2
    bytes[25] = 2;
    std::memcpy(bytes.data() + 26, "recur3d", 7);             // system identifier (32 bytes)
    std::memcpy(bytes.data() + 58, "recur3d write_las", 17);  // generating software (32 bytes)
    put<std::uint16_t>(bytes, 94, static_cast<std::uint16_t>(kHeader12));
    put<std::uint32_t>(bytes, 96, static_cast<std::uint32_t>(kHeader12));
    put<std::uint32_t>(bytes, 100, 0);  // VLRs
    bytes[104] = 0;                     // point data record format 0
    put<std::uint16_t>(bytes, 105, 20);
    if (points.size() > std::numeric_limits<std::uint32_t>::max())
        throw std::runtime_error(path + ": more than 2^32 - 1 points do not fit LAS 1.2");
    put<std::uint32_t>(bytes, 107, static_cast<std::uint32_t>(points.size()));
    put<std::uint32_t>(bytes, 111, static_cast<std::uint32_t>(points.size()));  // return 1
    for (int a = 0; a < 3; ++a) {
        const auto k = static_cast<std::size_t>(a);
        put<double>(bytes, 131 + 8 * k, kScale);
        put<double>(bytes, 155 + 8 * k, offset[a]);
        put<double>(bytes, 179 + 16 * k, hi[a]);  // max x, min x, max y, ...
        put<double>(bytes, 187 + 16 * k, lo[a]);
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        const std::size_t at = kHeader12 + 20 * i;
        for (int a = 0; a < 3; ++a)
            put<std::int32_t>(bytes, at + 4 * static_cast<std::size_t>(a),
                              static_cast<std::int32_t>(std::llround(
                                  (static_cast<double>(points[i][a]) - offset[a]) / kScale)));
        bytes[at + 14] = 0x09;  // return number 1 of 1
    }
    write_file_atomic(path, bytes);
}

}  // namespace recur3d::io
