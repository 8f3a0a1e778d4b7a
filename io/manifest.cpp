// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "io/reader_util.hpp"
#include "stages/geometry.hpp"

namespace recur3d::io {
namespace {

const std::set<InputFormat> kScanFormats = {
    InputFormat::kAuto,  InputFormat::kPcd,  InputFormat::kPly, InputFormat::kXyz,
    InputFormat::kKitti, InputFormat::k3dtk, InputFormat::kLas};

// Reads the keys of a YAML map into InputConfig fields (the config's visit() order).
class InputReader {
public:
    InputReader(const YAML::Node& node, std::string where)
        : node_(node), where_(std::move(where)) {}

    template <class T>
    void operator()(const char* key, T& value) {
        known_.insert(key);
        const YAML::Node child = node_[key];
        if (!child) return;
        if (!child.IsScalar())
            throw std::runtime_error(where_ + ": key '" + key + "': expected a single value");
        if constexpr (NamedEnum<T>) {
            const auto parsed = parse_enum<T>(child.Scalar());
            if (!parsed)
                throw std::runtime_error(where_ + ": key '" + key + "': expected " +
                                         enum_choices<T>() + ", found '" + child.Scalar() + "'");
            value = *parsed;
        } else {
            try {
                value = child.as<T>();
            } catch (const YAML::Exception&) {
                const char* type = std::is_same_v<T, bool>          ? "a boolean"
                                   : std::is_same_v<T, std::string> ? "a string"
                                                                    : "a number";
                throw std::runtime_error(where_ + ": key '" + key + "': expected " + type +
                                         ", found '" + child.Scalar() + "'");
            }
        }
    }

    void reject_unknown(const std::set<std::string>& also_allowed = {}) const {
        for (const auto& kv : node_) {
            const auto key = kv.first.as<std::string>();
            if (!known_.count(key) && !also_allowed.count(key))
                throw std::runtime_error(where_ + ": unknown key '" + key + "'");
        }
    }

private:
    YAML::Node node_;
    std::string where_;
    std::set<std::string> known_;
};

Eigen::Isometry3d parse_pose(const YAML::Node& node, const std::string& where) {
    if (!node.IsSequence() || node.size() != 16)
        throw std::runtime_error(where +
                                 ": key 'pose': expected a list of 16 numbers (row-major "
                                 "4x4, metres)");
    Eigen::Matrix4d m;
    for (std::size_t i = 0; i < 16; ++i) {
        try {
            m(static_cast<Eigen::Index>(i / 4), static_cast<Eigen::Index>(i % 4)) =
                node[i].as<double>();
        } catch (const YAML::Exception&) {
            throw std::runtime_error(where + ": key 'pose': expected a number at position " +
                                     std::to_string(i + 1));
        }
    }
    if (!m.allFinite() || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
        throw std::runtime_error(where +
                                 ": key 'pose': expected a rigid transform with last row "
                                 "0 0 0 1");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
        r.determinant() < 0.0)
        throw std::runtime_error(where +
                                 ": key 'pose': expected a rotation (orthonormal, det +1) "
                                 "in the upper-left 3x3");
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = nearest_rotation(r);
    t.translation() = m.topRightCorner<3, 1>();
    return t;
}

}  // namespace

Manifest read_manifest(const std::string& path, const InputConfig& base) {
    const std::string text = read_file_bytes(path);
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(path + ": not valid YAML: " + e.what());
    }
    if (!root.IsMap())
        throw std::runtime_error(path + ": expected a YAML map with 'scans:', found " +
                                 (root.IsNull() ? std::string("an empty file") : "something else"));
    for (const auto& kv : root) {
        const auto key = kv.first.as<std::string>();
        if (key != "name" && key != "input" && key != "scans")
            throw std::runtime_error(path + ": unknown key '" + key +
                                     "' (expected name, input, scans)");
    }
    Manifest m;
    m.name = root["name"] ? root["name"].as<std::string>() : file_stem(path);

    InputConfig common = base;
    common.format = InputFormat::kAuto;  // the caller's format named the manifest itself
    if (const YAML::Node input = root["input"]) {
        if (!input.IsMap()) throw std::runtime_error(path + ": key 'input': expected a map");
        InputReader reader(input, path + ": input");
        common.visit(reader);
        reader.reject_unknown();
    }

    const YAML::Node scans = root["scans"];
    if (!scans || !scans.IsSequence() || scans.size() == 0)
        throw std::runtime_error(path + ": expected 'scans:' with a list of at least one scan");
    const std::filesystem::path folder = std::filesystem::path(path).parent_path();
    for (std::size_t i = 0; i < scans.size(); ++i) {
        const YAML::Node entry = scans[i];
        const std::string where = path + ": scans[" + std::to_string(i) + "]";
        if (!entry.IsMap()) throw std::runtime_error(where + ": expected a map with 'file:'");
        ManifestScan s;
        s.config = common;
        for (const auto& kv : entry) {
            const auto key = kv.first.as<std::string>();
            static const std::set<std::string> allowed = {
                "file",        "format",     "pose",        "alpha_h_deg",
                "alpha_v_deg", "unit_scale", "min_range_m", "max_range_m"};
            if (!allowed.count(key))
                throw std::runtime_error(where + ": unknown key '" + key +
                                         "' (expected file, format, pose, alpha_h_deg, "
                                         "alpha_v_deg, unit_scale, min_range_m, max_range_m)");
        }
        if (!entry["file"] || !entry["file"].IsScalar())
            throw std::runtime_error(where + ": expected key 'file'");
        // Only these keys of InputConfig may be set per scan; the reader sees the rest.
        YAML::Node subset(YAML::NodeType::Map);
        for (const char* key :
             {"format", "alpha_h_deg", "alpha_v_deg", "unit_scale", "min_range_m", "max_range_m"})
            if (entry[key]) subset[key] = entry[key];
        InputReader reader(subset, where);
        s.config.visit(reader);
        if (!kScanFormats.count(s.config.format))
            throw std::runtime_error(where +
                                     ": key 'format': expected auto, pcd, ply, xyz, kitti "
                                     "or 3dtk, found '" +
                                     std::string(enum_name(s.config.format)) + "'");
        try {
            s.config.validate();
        } catch (const std::invalid_argument& e) {
            throw std::runtime_error(where + ": " + e.what());
        }
        const std::filesystem::path file = entry["file"].as<std::string>();
        s.file = (file.is_absolute() ? file : folder / file).string();
        if (entry["pose"]) s.T_world_file = parse_pose(entry["pose"], where);
        m.scans.push_back(std::move(s));
    }
    return m;
}

}  // namespace recur3d::io
