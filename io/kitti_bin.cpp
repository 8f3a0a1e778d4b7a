// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/kitti_bin.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

namespace recur3d::io {

static_assert(std::endian::native == std::endian::little, "KITTI .bin files are little-endian");

RawScan read_kitti_bin_raw(const std::string& path, const InputConfig& config) {
    const std::string bytes = read_file_bytes(path);
    const std::size_t size = bytes.size();
    if (size == 0)
        throw std::runtime_error(path +
                                 ": empty file, expected float32 records x y z intensity (16 "
                                 "bytes each)");
    if (size % 16 != 0)
        throw std::runtime_error(
            path + ": file size " + std::to_string(size) +
            " is not a multiple of 16 (float32 x y z intensity); the record at byte offset " +
            std::to_string(size - size % 16) + " is truncated (" + std::to_string(size % 16) +
            " of 16 bytes)");
    const double scale = unit_scale(config, 1.0);
    RawScan raw;
    raw.name = file_stem(path);
    raw.source = path;
    const std::size_t n = size / 16;
    raw.points.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        float v[4];
        std::memcpy(v, bytes.data() + 16 * i, 16);
        raw.points[i] = Eigen::Vector3d(v[0], v[1], v[2]) * scale;
    }
    return raw;
}

Scan read_kitti_bin(const std::string& path, const InputConfig& config) {
    return finish_scan(read_kitti_bin_raw(path, config), config);
}

void write_kitti_bin(const std::string& path,
                     const PointCloud& points,
                     const std::vector<float>* intensity) {
    if (points.empty())
        throw std::runtime_error(path + ": refusing to write an empty KITTI .bin (no points)");
    if (intensity && intensity->size() != points.size())
        throw std::runtime_error(path + ": expected " + std::to_string(points.size()) +
                                 " intensities (one per point), found " +
                                 std::to_string(intensity->size()));
    std::string out(points.size() * 16, '\0');
    for (std::size_t i = 0; i < points.size(); ++i) {
        const float v[4] = {points[i].x(), points[i].y(), points[i].z(),
                            intensity ? (*intensity)[i] : 0.0F};
        std::memcpy(out.data() + 16 * i, v, 16);
    }
    write_file_atomic(path, out);
}

}  // namespace recur3d::io
