// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace recur3d {

/// A 3D point in metres, single precision as in the input files.
using Point3f = Eigen::Vector3f;
/// A point cloud; std::vector of fixed-size Eigen vectors needs no aligned allocator (12 bytes).
using PointCloud = std::vector<Point3f>;

/// What a reader left out of a scan, counted so that the log can say it.
struct DropCounts {
    std::size_t non_finite = 0;    ///< NaN or infinite coordinates
    std::size_t zero_range = 0;    ///< range exactly 0 (the sensor origin: no return)
    std::size_t too_near = 0;      ///< closer than the reader's min_range_m (self-hits)
    std::size_t out_of_range = 0;  ///< at or beyond max_range_m (no-return readings)
    std::size_t duplicates = 0;    ///< exact duplicates of an earlier point of the same scan
    std::size_t total() const {
        return non_finite + zero_range + too_near + out_of_range + duplicates;
    }
};

/// One laser scan: world-frame points and the sensor that measured them.
struct Scan {
    std::string name;    ///< short name, e.g. "scan000" or the file stem
    std::string source;  ///< the file it was read from ("" when simulated)
    PointCloud points;   ///< world frame, metres; finite, non-zero range
    Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();  ///< sensor pose o_s
    double alpha_h_rad = 0.0;  ///< angular resolution along azimuth, radians; 0 = unknown
    double alpha_v_rad = 0.0;  ///< angular resolution along elevation, radians; 0 = unknown
    std::string alpha_source;  ///< where α came from: "config", "file", "estimated"; "" = unknown
    DropCounts dropped;        ///< what the reader dropped
    std::size_t raw_points = 0;  ///< points in the file before dropping
};

/// A data set: scans sharing one world frame.
struct Dataset {
    std::string name;         ///< e.g. the file or folder stem
    std::vector<Scan> scans;  ///< in name (acquisition) order
    std::size_t total_points() const {
        std::size_t n = 0;
        for (const auto& s : scans) n += s.points.size();
        return n;
    }
};

/// Sensor origin of a scan in the world frame.
inline Eigen::Vector3d sensor_origin(const Scan& scan) { return scan.T_world_sensor.translation(); }

/// The angular spacing σ uses: the coarser of the two axes (DESIGN.md, Notation).
inline double coarser_alpha_rad(const Scan& scan) {
    return scan.alpha_h_rad > scan.alpha_v_rad ? scan.alpha_h_rad : scan.alpha_v_rad;
}

/// Where a feature point came from.
enum class FeatureKind : std::uint8_t {
    kInterest = 0,  ///< range-image LoG interest point
    kUniform = 1,   ///< Poisson-disk cover point
};

/// Which rung of the normal fallback chain produced the normal (DESIGN.md, last section).
enum class NormalSource : std::uint8_t {
    kPcaHalfDelta = 0,   ///< PCA of the points within δ/2
    kPcaDelta = 1,       ///< PCA of the points within δ
    kViewDirection = 2,  ///< too few non-collinear points: direction toward the sensor
};

/// A feature: a point of a scan with a 6DOF frame and a descriptor.
struct Feature {
    /// Frame: z = normal (toward the sensor), y = upright, origin = the feature point.
    Eigen::Isometry3d T_world_feature = Eigen::Isometry3d::Identity();
    std::vector<float> descriptor;  ///< P×P height patch, row-major, values in [−1, 1]
    FeatureKind kind = FeatureKind::kUniform;
    NormalSource normal_source = NormalSource::kPcaHalfDelta;
    std::uint32_t scan = 0;         ///< index of the scan in the data set
    std::uint32_t point_index = 0;  ///< index of the point in that scan
    std::uint32_t support = 0;      ///< points of the scan within δ of the feature point
};

/// A word of the alphabet: a prototype local point cloud (Eq. 1) and its descriptor.
struct Word {
    std::vector<float> descriptor;     ///< as Feature::descriptor
    PointCloud points;                 ///< points within δ, in the word's own (feature) frame
    std::uint32_t source_scan = 0;     ///< scan of the feature it was made from
    std::uint32_t source_feature = 0;  ///< index of that feature in the data set's feature list
};

/// The alphabet A.
struct Alphabet {
    std::vector<Word> words;
    double delta_m = 0.0;  ///< word radius δ the words were made with, metres
    int patch_size = 0;    ///< descriptor side P
};

/// One model entry m_j = ⟨id_j, T_j⟩.
struct Instance {
    std::uint32_t word = 0;                                          ///< index into Alphabet::words
    Eigen::Isometry3d T_world_word = Eigen::Isometry3d::Identity();  ///< places the word's points
    std::uint32_t feature = 0;  ///< the data-set feature this instance explains
};

/// The model M(A, D).
struct Model {
    std::vector<Instance> instances;
};

}  // namespace recur3d
