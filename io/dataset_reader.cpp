// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/dataset_reader.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "io/hdf5_dataset.hpp"
#include "io/kitti_bin.hpp"
#include "io/las.hpp"
#include "io/manifest.hpp"
#include "io/pcd.hpp"
#include "io/ply.hpp"
#include "io/reader_util.hpp"
#include "io/scan3d.hpp"
#include "io/xyz.hpp"

namespace recur3d::io {
namespace {

namespace fs = std::filesystem;

std::optional<InputFormat> format_by_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".pcd") return InputFormat::kPcd;
    if (ext == ".ply") return InputFormat::kPly;
    if (ext == ".xyz" || ext == ".txt" || ext == ".asc") return InputFormat::kXyz;
    if (ext == ".bin") return InputFormat::kKitti;
    if (ext == ".3d") return InputFormat::k3dtk;
    if (ext == ".yaml" || ext == ".yml") return InputFormat::kManifest;
    if (ext == ".h5" || ext == ".hdf5") return InputFormat::kH5;
    if (ext == ".las") return InputFormat::kLas;
    return std::nullopt;
}

bool is_scan_format(std::optional<InputFormat> f) {
    return f == InputFormat::kPcd || f == InputFormat::kPly || f == InputFormat::kXyz ||
           f == InputFormat::kKitti || f == InputFormat::k3dtk || f == InputFormat::kLas;
}

InputFormat resolve_format(const std::string& path, InputFormat configured) {
    if (configured != InputFormat::kAuto) return configured;
    const std::optional<InputFormat> f = format_by_extension(path);
    if (!f)
        throw std::runtime_error(path + ": unknown file type '" +
                                 fs::path(path).extension().string() +
                                 "'; expected .pcd .ply .xyz .txt .asc .bin .3d .las .yaml .yml "
                                 ".h5 .hdf5 or a folder, or "
                                 "set input.format");
    return *f;
}

RawScan read_raw_scan(const std::string& path, InputFormat format, const InputConfig& config) {
    switch (format) {
        case InputFormat::kPcd:
            return read_pcd_raw(path, config);
        case InputFormat::kPly:
            return read_ply_raw(path, config);
        case InputFormat::kXyz:
            return read_xyz_raw(path, config);
        case InputFormat::kKitti:
            return read_kitti_bin_raw(path, config);
        case InputFormat::k3dtk:
            return read_scan3d_raw(path, config);
        case InputFormat::kLas:
            return read_las_raw(path, config);
        default:
            break;
    }
    throw std::runtime_error(path +
                             ": expected a scan format (pcd, ply, xyz, kitti, 3dtk, las), found '" +
                             std::string(enum_name(format)) + "'");
}

std::string folder_name(const std::string& path) {
    fs::path p(path);
    if (p.filename().empty()) p = p.parent_path();
    return p.filename().string();
}

// HDF5 data sets were filtered when written; the config's gates and α overrides still apply.
Dataset refilter_h5(Dataset data, const InputConfig& config) {
    for (Scan& s : data.scans) {
        RawScan raw;
        raw.name = s.name;
        raw.source = s.source;
        raw.T_file_sensor = s.T_world_sensor;
        raw.alpha_h_rad = s.alpha_h_rad;
        raw.alpha_v_rad = s.alpha_v_rad;
        const double scale = unit_scale(config, 1.0);
        raw.T_file_sensor.translation() *= scale;
        raw.points.reserve(s.points.size());
        for (const auto& p : s.points) raw.points.push_back(p.cast<double>() * scale);
        Scan out = finish_scan(std::move(raw), config);
        out.raw_points = std::max(s.raw_points, s.points.size());
        out.dropped.non_finite += s.dropped.non_finite;
        out.dropped.zero_range += s.dropped.zero_range;
        out.dropped.too_near += s.dropped.too_near;
        out.dropped.out_of_range += s.dropped.out_of_range;
        out.dropped.duplicates += s.dropped.duplicates;
        s = std::move(out);
    }
    return data;
}

}  // namespace

Dataset read_dataset(const std::string& path, const InputConfig& config) {
    try {
        config.validate();
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path + ": input settings: " + e.what());
    }
    std::error_code ec;
    if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such file or folder");

    Dataset data;
    if (fs::is_directory(path, ec)) {
        data.name = folder_name(path);
        std::vector<std::pair<std::string, InputFormat>> files;
        for (const auto& entry : fs::directory_iterator(path)) {
            if (!entry.is_regular_file()) continue;
            const std::string file = entry.path().string();
            const std::optional<InputFormat> f = format_by_extension(file);
            if (!is_scan_format(f) || (config.format != InputFormat::kAuto && config.format != *f))
                continue;
            files.emplace_back(file, *f);
        }
        if (files.empty())
            throw std::runtime_error(path +
                                     ": expected scan files (.pcd .ply .xyz .txt .asc .bin "
                                     ".3d) in the folder, found none");
        std::sort(files.begin(), files.end());
        for (const auto& [file, f] : files)
            data.scans.push_back(finish_scan(read_raw_scan(file, f, config), config));
    } else {
        const InputFormat format = resolve_format(path, config.format);
        data.name = file_stem(path);
        if (format == InputFormat::kManifest) {
            const Manifest m = read_manifest(path, config);
            data.name = m.name;
            for (const ManifestScan& s : m.scans) {
                RawScan raw =
                    read_raw_scan(s.file, resolve_format(s.file, s.config.format), s.config);
                if (s.T_world_file) raw.T_world_file = *s.T_world_file;
                data.scans.push_back(finish_scan(std::move(raw), s.config));
            }
        } else if (format == InputFormat::kH5) {
            data = refilter_h5(read_dataset_h5(path), config);
        } else {
            data.scans.push_back(finish_scan(read_raw_scan(path, format, config), config));
        }
    }
    std::size_t dropped = 0;
    for (const auto& s : data.scans) dropped += s.dropped.total();
    spdlog::info("{}: {} scans, {} points ({} dropped)", path, data.scans.size(),
                 data.total_points(), dropped);
    return data;
}

std::vector<std::string> supported_formats() {
    return {"pcd: .pcd (DATA ascii, binary, binary_compressed; VIEWPOINT = sensor pose)",
            "ply: .ply (ascii, binary_little_endian, binary_big_endian; vertex x y z)",
            "xyz: .xyz .txt .asc (text x y z [more columns], '#' comments)",
            "kitti: .bin (KITTI velodyne float32 x y z intensity)",
            "3dtk: .3d (3DTK uos scanNNN.3d in cm with scanNNN.pose or .frames)",
            "las: .las (ASPRS LAS 1.0-1.4, point formats 0-3 and 6-8; not LAZ)",
            "manifest: .yaml .yml (list of scan files with pose, alpha and unit overrides)",
            "h5: .h5 .hdf5 (recur3d HDF5 data set)",
            "folder: every scan file in it, in name order"};
}

}  // namespace recur3d::io
