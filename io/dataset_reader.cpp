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

// One entry of a data set, read when asked for: a scan file, a manifest entry, or a scan of an
// HDF5 data set.
struct ScanSource::Impl {
    std::string path;
    InputConfig config;
    std::string name;
    enum class Kind { kFiles, kManifest, kH5 } kind = Kind::kFiles;
    std::vector<std::pair<std::string, InputFormat>> files;  // kFiles: in name order
    Manifest manifest;                                       // kManifest
    std::unique_ptr<H5DatasetReader> h5;                     // kH5
};

ScanSource::ScanSource(const std::string& path, const InputConfig& config)
    : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.path = path;
    m.config = config;
    try {
        config.validate();
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path + ": input settings: " + e.what());
    }
    std::error_code ec;
    if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such file or folder");
    if (fs::is_directory(path, ec)) {
        m.name = folder_name(path);
        for (const auto& entry : fs::directory_iterator(path)) {
            if (!entry.is_regular_file()) continue;
            const std::string file = entry.path().string();
            const std::optional<InputFormat> f = format_by_extension(file);
            if (!is_scan_format(f) || (config.format != InputFormat::kAuto && config.format != *f))
                continue;
            m.files.emplace_back(file, *f);
        }
        if (m.files.empty())
            throw std::runtime_error(path +
                                     ": expected scan files (.pcd .ply .xyz .txt .asc .bin "
                                     ".3d) in the folder, found none");
        std::sort(m.files.begin(), m.files.end());
        return;
    }
    const InputFormat format = resolve_format(path, config.format);
    m.name = file_stem(path);
    if (format == InputFormat::kManifest) {
        m.kind = Impl::Kind::kManifest;
        m.manifest = read_manifest(path, config);
        m.name = m.manifest.name;
    } else if (format == InputFormat::kH5) {
        m.kind = Impl::Kind::kH5;
        m.h5 = std::make_unique<H5DatasetReader>(path);
        m.name = m.h5->name();
    } else {
        m.files.emplace_back(path, format);
    }
}

ScanSource::~ScanSource() = default;

const std::string& ScanSource::name() const { return impl_->name; }

std::size_t ScanSource::size() const {
    std::size_t n = 0;
    switch (impl_->kind) {
        case Impl::Kind::kManifest:
            n = impl_->manifest.scans.size();
            break;
        case Impl::Kind::kH5:
            n = impl_->h5->size();
            break;
        default:
            n = impl_->files.size();
    }
    return impl_->config.max_scans > 0 ? std::min(n, impl_->config.max_scans) : n;
}

Scan ScanSource::read(std::size_t i) const {
    const Impl& m = *impl_;
    if (i >= size())
        throw std::out_of_range(m.path + ": scan " + std::to_string(i) + " of " +
                                std::to_string(size()));
    switch (m.kind) {
        case Impl::Kind::kManifest: {
            const ManifestScan& s = m.manifest.scans[i];
            RawScan raw = read_raw_scan(s.file, resolve_format(s.file, s.config.format), s.config);
            if (s.T_world_file) raw.T_world_file = *s.T_world_file;
            return finish_scan(std::move(raw), s.config);
        }
        case Impl::Kind::kH5: {
            Dataset one;
            one.scans.push_back(m.h5->read(i));
            return std::move(refilter_h5(std::move(one), m.config).scans.front());
        }
        default:
            return finish_scan(read_raw_scan(m.files[i].first, m.files[i].second, m.config),
                               m.config);
    }
}

Dataset read_dataset(const std::string& path, const InputConfig& config) {
    const ScanSource source(path, config);
    Dataset data;
    data.name = source.name();
    for (std::size_t i = 0; i < source.size(); ++i) data.scans.push_back(source.read(i));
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
