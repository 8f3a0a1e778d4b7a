// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <span>
#include <stdexcept>
#include <string>

#include "stages/enum_names.hpp"

namespace recur3d::io {

/// The file format of an input.
enum class InputFormat { kAuto, kPcd, kPly, kXyz, kKitti, k3dtk, kH5, kManifest, kLas };
inline constexpr EnumName<InputFormat> kInputFormatNames[] = {
    {InputFormat::kAuto, "auto"},   {InputFormat::kPcd, "pcd"},
    {InputFormat::kPly, "ply"},     {InputFormat::kXyz, "xyz"},
    {InputFormat::kKitti, "kitti"}, {InputFormat::k3dtk, "3dtk"},
    {InputFormat::kH5, "h5"},       {InputFormat::kManifest, "manifest"},
    {InputFormat::kLas, "las"}};
constexpr std::span<const EnumName<InputFormat>> enum_names(InputFormat) {
    return kInputFormatNames;
}

/// Where a 3DTK scan's pose comes from.
enum class PoseSource {
    kPose,    ///< scanNNN.pose
    kFrames,  ///< the last matrix of scanNNN.frames
};
inline constexpr EnumName<PoseSource> kPoseSourceNames[] = {{PoseSource::kPose, "pose"},
                                                            {PoseSource::kFrames, "frames"}};
constexpr std::span<const EnumName<PoseSource>> enum_names(PoseSource) { return kPoseSourceNames; }

/// How scans are read: unit conversion, range gates and α overrides. A manifest entry can
/// override each of these per scan.
struct InputConfig {
    /// auto (by extension), pcd, ply, xyz, kitti, 3dtk, h5, manifest, las.
    InputFormat format = InputFormat::kAuto;
    double unit_scale = 0.0;   ///< multiply coordinates by this to get metres; 0 = format default
    double min_range_m = 0.0;  ///< drop points closer to the sensor (self-hits); >= 0
    double max_range_m = 0.0;  ///< drop points at or beyond (no-returns); 0 = keep all
    double alpha_h_deg = 0.0;  ///< azimuth resolution; 0 = from the file, else estimated
    double alpha_v_deg = 0.0;  ///< elevation resolution; 0 = from the file, else estimated
    bool drop_duplicates = true;          ///< drop exact duplicate points (DESIGN.md, Metrics)
    PoseSource pose = PoseSource::kPose;  ///< 3DTK: pose (.pose files) or frames (.frames)
    std::size_t max_scans = 0;  ///< read only the data set's first max_scans scans; 0 = all

    template <class V>
    void visit(V& v) {
        v("format", format);
        v("unit_scale", unit_scale);
        v("min_range_m", min_range_m);
        v("max_range_m", max_range_m);
        v("alpha_h_deg", alpha_h_deg);
        v("alpha_v_deg", alpha_v_deg);
        v("drop_duplicates", drop_duplicates);
        v("pose", pose);
        v("max_scans", max_scans);
    }
    void validate() const;
};

}  // namespace recur3d::io
