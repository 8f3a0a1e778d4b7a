// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/features_file.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "io/hdf5.hpp"

namespace recur3d::io {
namespace {

constexpr const char* kFormat = "recur3d.features";
constexpr int kVersion = 1;

std::string scan_group(std::size_t s) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "scans/%06zu", s);
    return buf;
}

void write_counts(H5File& f, const std::string& g, const FeatureCounts& c) {
    f.write_attr_uint64(g, "points", c.points);
    f.write_attr_uint64(g, "interest", c.interest);
    f.write_attr_uint64(g, "uniform", c.uniform);
    f.write_attr_uint64(g, "normal_delta", c.normal_delta);
    f.write_attr_uint64(g, "normal_view", c.normal_view);
    f.write_attr_uint64(g, "rejected_support", c.rejected_support);
    f.write_attr_uint64(g, "interest_candidates", c.interest_candidates);
}

FeatureCounts read_counts(const H5File& f, const std::string& g) {
    FeatureCounts c;
    c.points = f.read_attr_uint64(g, "points");
    c.interest = f.read_attr_uint64(g, "interest");
    c.uniform = f.read_attr_uint64(g, "uniform");
    c.normal_delta = f.read_attr_uint64(g, "normal_delta");
    c.normal_view = f.read_attr_uint64(g, "normal_view");
    c.rejected_support = f.read_attr_uint64(g, "rejected_support");
    c.interest_candidates = f.read_attr_uint64(g, "interest_candidates");
    return c;
}

[[noreturn]] void bad(const std::string& path, const std::string& object, const std::string& what) {
    throw std::runtime_error(path + ": " + object + ": " + what);
}

}  // namespace

void write_features_h5(const std::string& path,
                       const DatasetFeatures& features,
                       const FeaturesFileInfo& info) {
    const std::size_t scans = features.scans.size();
    if (features.scan_begin.size() != scans + 1 ||
        features.scan_begin.back() != features.features.size())
        throw std::invalid_argument("write_features_h5(" + path +
                                    "): scan_begin does not match the features");
    if (!info.scan_names.empty() && info.scan_names.size() != scans)
        throw std::invalid_argument("write_features_h5(" + path +
                                    "): " + std::to_string(info.scan_names.size()) +
                                    " scan names for " + std::to_string(scans) + " scans");
    const auto P2 =
        static_cast<std::size_t>(info.patch_size) * static_cast<std::size_t>(info.patch_size);
    H5File f = H5File::create(path);
    write_format(f, kFormat, kVersion);
    f.write_attr_string("/", "dataset_name", info.dataset_name);
    f.write_attr_string("/", "config", info.config_yaml);
    f.write_attr_double("/", "delta_m", info.delta_m);
    f.write_attr_int64("/", "patch_size", info.patch_size);
    f.write_attr_uint64("/", "scan_count", scans);
    f.write_attr_string("/", "units", "m");
    f.create_group("scans");
    for (std::size_t s = 0; s < scans; ++s) {
        const std::string g = scan_group(s);
        f.create_group(g);
        f.write_attr_string(
            g, "name", info.scan_names.empty() ? "scan" + std::to_string(s) : info.scan_names[s]);
        write_counts(f, g, features.scans[s]);
        const std::size_t begin = features.scan_begin[s];
        const std::size_t n = features.scan_begin[s + 1] - begin;
        std::vector<double> position, pose, quaternion;
        std::vector<float> descriptor;
        std::vector<std::uint8_t> kind, normal_source;
        std::vector<std::uint32_t> point_index, support;
        position.reserve(3 * n);
        pose.reserve(16 * n);
        quaternion.reserve(4 * n);
        descriptor.reserve(P2 * n);
        for (std::size_t k = begin; k < begin + n; ++k) {
            const Feature& ft = features.features[k];
            if (ft.descriptor.size() != P2)
                throw std::invalid_argument(
                    "write_features_h5(" + path + "): feature " + std::to_string(k) + " has " +
                    std::to_string(ft.descriptor.size()) +
                    " descriptor values, expected P² = " + std::to_string(P2));
            const Eigen::Matrix4d m = ft.T_world_feature.matrix();
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) pose.push_back(m(r, c));
            const Eigen::Vector3d t = ft.T_world_feature.translation();
            position.insert(position.end(), {t.x(), t.y(), t.z()});
            const Eigen::Quaterniond q(ft.T_world_feature.linear());
            quaternion.insert(quaternion.end(), {q.w(), q.x(), q.y(), q.z()});
            descriptor.insert(descriptor.end(), ft.descriptor.begin(), ft.descriptor.end());
            kind.push_back(static_cast<std::uint8_t>(ft.kind));
            normal_source.push_back(static_cast<std::uint8_t>(ft.normal_source));
            point_index.push_back(ft.point_index);
            support.push_back(ft.support);
        }
        f.write_2d<double>(g + "/position", position, n, 3);
        f.write_2d<double>(g + "/T_world_feature", pose, n, 16);
        f.write_2d<double>(g + "/quaternion_wxyz", quaternion, n, 4);
        f.write_2d<float>(g + "/descriptor", descriptor, n, P2);
        f.write_1d(g + "/kind", kind);
        f.write_1d(g + "/normal_source", normal_source);
        f.write_1d(g + "/point_index", point_index);
        f.write_1d(g + "/support", support);
    }
    f.commit();
}

DatasetFeatures read_features_h5(const std::string& path, FeaturesFileInfo* info) {
    const H5File f = H5File::open_read(path);
    check_format(f, kFormat, kVersion);
    FeaturesFileInfo meta;
    meta.dataset_name = f.read_attr_string("/", "dataset_name");
    meta.config_yaml = f.read_attr_string("/", "config");
    meta.delta_m = f.read_attr_double("/", "delta_m");
    const std::int64_t patch = f.read_attr_int64("/", "patch_size");
    const std::uint64_t scans = f.read_attr_uint64("/", "scan_count");
    if (patch < 1 || patch > 64)
        bad(path, "/", "patch_size must be in 1..64, found " + std::to_string(patch));
    if (!(meta.delta_m > 0.0 && std::isfinite(meta.delta_m)))
        bad(path, "/",
            "delta_m must be a finite length > 0, found " + std::to_string(meta.delta_m));
    meta.patch_size = static_cast<int>(patch);
    const auto P2 =
        static_cast<std::size_t>(meta.patch_size) * static_cast<std::size_t>(meta.patch_size);
    const std::vector<std::string> groups =
        f.has("scans") ? f.list("scans") : std::vector<std::string>{};
    if (groups.size() != scans)
        bad(path, "/scans",
            "expected " + std::to_string(scans) + " scan groups (scan_count), found " +
                std::to_string(groups.size()));
    DatasetFeatures out;
    out.scan_begin.push_back(0);
    for (std::size_t s = 0; s < scans; ++s) {
        const std::string g = scan_group(s);
        if (!f.has(g)) bad(path, "/" + g, "missing scan group");
        meta.scan_names.push_back(f.read_attr_string(g, "name"));
        out.scans.push_back(read_counts(f, g));
        const auto position = f.read_2d<double>(g + "/position", kAnyExtent, 3);
        const std::size_t n = position.rows;
        const auto pose = f.read_2d<double>(g + "/T_world_feature", n, 16);
        const auto descriptor = f.read_2d<float>(g + "/descriptor", n, P2);
        const auto kind = f.read_1d<std::uint8_t>(g + "/kind");
        const auto normal_source = f.read_1d<std::uint8_t>(g + "/normal_source");
        const auto point_index = f.read_1d<std::uint32_t>(g + "/point_index");
        const auto support = f.read_1d<std::uint32_t>(g + "/support");
        for (const auto* v : {&kind, &normal_source})
            if (v->size() != n)
                bad(path, "/" + g,
                    "expected " + std::to_string(n) + " kind/normal_source values, found " +
                        std::to_string(v->size()));
        if (point_index.size() != n || support.size() != n)
            bad(path, "/" + g,
                "expected " + std::to_string(n) + " point_index/support values, found " +
                    std::to_string(point_index.size()) + "/" + std::to_string(support.size()));
        for (std::size_t k = 0; k < n; ++k) {
            Feature ft;
            Eigen::Matrix4d m;
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    m(r, c) = pose.values[16 * k + static_cast<std::size_t>(4 * r + c)];
            if (!m.allFinite() || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
                bad(path, "/" + g + "/T_world_feature",
                    "row " + std::to_string(k) +
                        ": expected a finite rigid transform with last row 0 0 0 1");
            ft.T_world_feature.matrix() = m;
            ft.descriptor.assign(
                descriptor.values.begin() + static_cast<std::ptrdiff_t>(k * P2),
                descriptor.values.begin() + static_cast<std::ptrdiff_t>((k + 1) * P2));
            if (kind[k] > 1)
                bad(path, "/" + g + "/kind", "expected 0 or 1, found " + std::to_string(kind[k]));
            if (normal_source[k] > 2)
                bad(path, "/" + g + "/normal_source",
                    "expected 0..2, found " + std::to_string(normal_source[k]));
            ft.kind = static_cast<FeatureKind>(kind[k]);
            ft.normal_source = static_cast<NormalSource>(normal_source[k]);
            ft.scan = static_cast<std::uint32_t>(s);
            ft.point_index = point_index[k];
            ft.support = support[k];
            out.features.push_back(std::move(ft));
        }
        out.scan_begin.push_back(out.features.size());
    }
    if (info) *info = std::move(meta);
    return out;
}

}  // namespace recur3d::io
