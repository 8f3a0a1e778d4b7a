// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "pipeline/export.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <sstream>

#include "io/hdf5_dataset.hpp"
#include "io/las.hpp"
#include "io/pcd.hpp"
#include "io/ply.hpp"
#include "io/xyz.hpp"
#include "pipeline/cli.hpp"

namespace recur3d::pipeline {
namespace {

enum class ExportFormat { kH5, kPly, kPcd, kXyz, kLas };

ExportFormat format_of(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".h5" || ext == ".hdf5") return ExportFormat::kH5;
    if (ext == ".ply") return ExportFormat::kPly;
    if (ext == ".pcd") return ExportFormat::kPcd;
    if (ext == ".xyz" || ext == ".txt") return ExportFormat::kXyz;
    if (ext == ".las") return ExportFormat::kLas;
    throw UsageError(path + ": cannot write '" +
                     (ext.empty() ? std::string("(no extension)") : ext) + "' files; use " +
                     export_formats());
}

PointCloud merged_points(const Dataset& data) {
    PointCloud all;
    for (const Scan& s : data.scans) all.insert(all.end(), s.points.begin(), s.points.end());
    return all;
}

}  // namespace

std::string export_formats() { return ".h5 (data set), .ply, .pcd, .xyz, .las"; }

void check_export_format(const std::string& path) { (void)format_of(path); }

void export_dataset(const std::string& path, const Dataset& data, const std::string& config_yaml) {
    switch (format_of(path)) {
        case ExportFormat::kH5:
            io::write_dataset_h5(path, data, config_yaml);
            return;
        case ExportFormat::kPcd: {
            if (data.scans.size() == 1) {
                io::write_pcd(path, data.scans.front(), io::PcdEncoding::kBinary);
                return;
            }
            // PCD holds one VIEWPOINT: the points of every scan in the world frame, at identity.
            Scan merged;
            merged.points = merged_points(data);
            spdlog::warn(
                "{}: {} scans merged in the world frame (PCD has one VIEWPOINT); use .h5 "
                "to keep the poses",
                path, data.scans.size());
            io::write_pcd(path, merged, io::PcdEncoding::kBinary);
            return;
        }
        case ExportFormat::kPly: {
            std::vector<std::string> comments;
            for (const Scan& s : data.scans) {
                std::ostringstream c;
                c.precision(17);
                c << "recur3d scan " << s.name << " points " << s.points.size()
                  << " T_world_sensor";
                for (int r = 0; r < 3; ++r)
                    for (int k = 0; k < 4; ++k) c << ' ' << s.T_world_sensor.matrix()(r, k);
                comments.push_back(c.str());
            }
            io::write_ply(path, merged_points(data), nullptr, io::PlyEncoding::kBinaryLittleEndian,
                          &comments);
            return;
        }
        case ExportFormat::kXyz:
            if (data.scans.size() > 1)
                spdlog::info("{}: {} scans written in the world frame (XYZ has no poses)", path,
                             data.scans.size());
            io::write_xyz(path, merged_points(data));
            return;
        case ExportFormat::kLas:
            if (data.scans.size() > 1)
                spdlog::info("{}: {} scans written in the world frame (LAS has no poses)", path,
                             data.scans.size());
            io::write_las(path, merged_points(data));
            return;
    }
}

void export_cloud(const std::string& path,
                  const PointCloud& points,
                  const std::vector<std::array<std::uint8_t, 3>>* rgb,
                  const std::string& config_yaml,
                  const std::vector<std::string>* ply_comments) {
    const ExportFormat format = format_of(path);
    if (format == ExportFormat::kPly) {
        io::write_ply(path, points, rgb, io::PlyEncoding::kBinaryLittleEndian, ply_comments);
        return;
    }
    if (rgb != nullptr)
        spdlog::info("{}: plain points (the colours are kept in .ply output only)", path);
    Dataset data;
    data.name = std::filesystem::path(path).stem().string();
    Scan scan;
    scan.name = data.name;
    scan.points = points;
    scan.raw_points = points.size();
    data.scans.push_back(std::move(scan));
    export_dataset(path, data, config_yaml);
}

}  // namespace recur3d::pipeline
