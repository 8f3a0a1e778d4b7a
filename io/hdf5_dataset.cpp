// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/hdf5_dataset.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/hdf5.hpp"

#ifndef RECUR3D_VERSION_STRING
#error "RECUR3D_VERSION_STRING: recur3d_set_target_properties (CMakeLists.txt) defines it"
#endif

namespace recur3d::io {
namespace {

constexpr const char* kFormatName = "recur3d.dataset";
constexpr int kFormatVersion = 1;

// Points are written straight from the PointCloud's memory as N×3 floats.
static_assert(sizeof(Point3f) == 3 * sizeof(float), "Point3f must be three packed floats");

/// Zero-padded group name: name order is scan order.
std::string scan_group(std::size_t index, std::size_t count) {
    std::size_t width = 6;
    for (std::size_t n = count; n >= 1000000; n /= 10) ++width;
    std::string digits = std::to_string(index);
    return "scans/" + std::string(width > digits.size() ? width - digits.size() : 0, '0') + digits;
}

}  // namespace

void write_dataset_h5(const std::string& path,
                      const Dataset& data,
                      const std::string& config_yaml) {
    H5File file = H5File::create(path);
    write_format(file, kFormatName, kFormatVersion);
    file.write_attr_string("/", "name", data.name);
    file.write_attr_string("/", "config", config_yaml);
    file.write_attr_string("/", "created_by", std::string("recur3d ") + RECUR3D_VERSION_STRING);
    file.create_group("scans");
    for (std::size_t i = 0; i < data.scans.size(); ++i) {
        const Scan& scan = data.scans[i];
        const std::string group = scan_group(i, data.scans.size());
        file.create_group(group);
        file.write_attr_string(group, "name", scan.name);
        file.write_attr_string(group, "source", scan.source);
        file.write_attr_string(group, "units", "m");
        file.write_attr_double(group, "alpha_h_rad", scan.alpha_h_rad);
        file.write_attr_double(group, "alpha_v_rad", scan.alpha_v_rad);
        file.write_attr_string(group, "alpha_source", scan.alpha_source);
        file.write_attr_uint64(group, "raw_points", scan.raw_points);
        file.write_attr_uint64(group, "dropped_non_finite", scan.dropped.non_finite);
        file.write_attr_uint64(group, "dropped_zero_range", scan.dropped.zero_range);
        file.write_attr_uint64(group, "dropped_too_near", scan.dropped.too_near);
        file.write_attr_uint64(group, "dropped_out_of_range", scan.dropped.out_of_range);
        file.write_attr_uint64(group, "dropped_duplicates", scan.dropped.duplicates);
        const std::size_t n = scan.points.size();
        const float* xyz = n > 0 ? scan.points.front().data() : nullptr;
        file.write_2d<float>(group + "/points", std::span<const float>(xyz, 3 * n), n, 3);
        // Row-major on disk (what h5py and numpy show), Eigen is column-major in memory.
        std::array<double, 16> pose{};
        const Eigen::Matrix4d& m = scan.T_world_sensor.matrix();
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) pose[static_cast<std::size_t>(4 * r + c)] = m(r, c);
        file.write_2d<double>(group + "/T_world_sensor", std::span<const double>(pose), 4, 4);
    }
    file.commit();
    spdlog::debug("wrote {} ({} scans, {} points)", path, data.scans.size(), data.total_points());
}

struct H5DatasetReader::Impl {
    std::string path;
    H5File file;
    std::string name;
    std::vector<std::string> groups;
};

H5DatasetReader::H5DatasetReader(const std::string& path)
    : impl_(std::make_unique<Impl>(Impl{path, H5File::open_read(path), {}, {}})) {
    check_format(impl_->file, kFormatName, kFormatVersion);
    impl_->name = impl_->file.read_attr_string("/", "name");
    for (const std::string& child : impl_->file.list("scans"))
        impl_->groups.push_back("scans/" + child);
}

H5DatasetReader::~H5DatasetReader() = default;
H5DatasetReader::H5DatasetReader(H5DatasetReader&&) noexcept = default;
H5DatasetReader& H5DatasetReader::operator=(H5DatasetReader&&) noexcept = default;

const std::string& H5DatasetReader::name() const { return impl_->name; }

std::size_t H5DatasetReader::size() const { return impl_->groups.size(); }

Scan H5DatasetReader::read(std::size_t i) const {
    const std::string& path = impl_->path;
    const H5File& file = impl_->file;
    const std::string& group = impl_->groups.at(i);
    Scan scan;
    scan.name = file.read_attr_string(group, "name");
    scan.source = file.read_attr_string(group, "source");
    const std::string units = file.read_attr_string(group, "units");
    if (units != "m")
        throw std::runtime_error(path + ": /" + group + ": expected units 'm', found '" + units +
                                 "'");
    scan.alpha_h_rad = file.read_attr_double(group, "alpha_h_rad");
    scan.alpha_v_rad = file.read_attr_double(group, "alpha_v_rad");
    for (const double a : {scan.alpha_h_rad, scan.alpha_v_rad})
        if (!(a >= 0.0 && a <= 3.14159265358979323846))
            throw std::runtime_error(path + ": /" + group +
                                     ": expected alpha_h_rad and alpha_v_rad in [0, pi] (0 = "
                                     "unknown), found " +
                                     std::to_string(a));
    // Optional: a file written by another tool says nothing about it, yet α is in the file.
    scan.alpha_source = file.has_attr(group, "alpha_source")
                            ? file.read_attr_string(group, "alpha_source")
                            : std::string("file");
    scan.raw_points = file.read_attr_uint64(group, "raw_points");
    scan.dropped.non_finite = file.read_attr_uint64(group, "dropped_non_finite");
    scan.dropped.zero_range = file.read_attr_uint64(group, "dropped_zero_range");
    // Optional: files written before it counted the points below min_range_m as zero range.
    if (file.has_attr(group, "dropped_too_near"))
        scan.dropped.too_near = file.read_attr_uint64(group, "dropped_too_near");
    scan.dropped.out_of_range = file.read_attr_uint64(group, "dropped_out_of_range");
    scan.dropped.duplicates = file.read_attr_uint64(group, "dropped_duplicates");

    const auto points = file.read_2d<float>(group + "/points", kAnyExtent, 3);
    scan.points.resize(points.rows);
    for (std::size_t k = 0; k < points.rows; ++k)
        scan.points[k] =
            Point3f(points.values[3 * k], points.values[3 * k + 1], points.values[3 * k + 2]);

    const auto pose = file.read_2d<double>(group + "/T_world_sensor", 4, 4);
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = pose.values[static_cast<std::size_t>(4 * r + c)];
    if (!m.allFinite() || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
        throw std::runtime_error(path + ": /" + group +
                                 "/T_world_sensor: expected a finite rigid transform with last "
                                 "row 0 0 0 1");
    scan.T_world_sensor.matrix() = m;  // all 16 values: the round trip is bit-exact
    return scan;
}

Dataset read_dataset_h5(const std::string& path) {
    const H5DatasetReader reader(path);
    Dataset data;
    data.name = reader.name();
    for (std::size_t i = 0; i < reader.size(); ++i) data.scans.push_back(reader.read(i));
    spdlog::debug("read {} ({} scans, {} points)", path, data.scans.size(), data.total_points());
    return data;
}

bool is_hdf5_file(const std::string& path) {
    // The signature sits at byte 0, or at 512, 1024, 2048, … after a user block.
    static constexpr char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return false;
    for (std::uintmax_t offset = 0; offset + 8 <= size; offset = offset == 0 ? 512 : 2 * offset) {
        char head[8];
        in.seekg(static_cast<std::streamoff>(offset));
        if (!in.read(head, 8)) return false;
        if (std::equal(head, head + 8, kSignature)) return true;
    }
    return false;
}

}  // namespace recur3d::io
