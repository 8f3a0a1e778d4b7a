// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Helpers the scan readers and writers share: whole-file reads, atomic writes, number parsing
// and printing, and RawScan, the unfiltered scan every reader produces before finish_scan.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/input_config.hpp"
#include "stages/types.hpp"

namespace recur3d::io {

/// A scan as a reader found it: every point of the file, in metres, in the file's frame.
struct RawScan {
    std::string name;                     ///< e.g. "scan000" or the file stem
    std::string source;                   ///< the file read
    std::vector<Eigen::Vector3d> points;  ///< file frame, metres, unfiltered (may hold NaN)
    /// Maps the file frame to the world (3DTK: the .pose; a manifest pose replaces it).
    Eigen::Isometry3d T_world_file = Eigen::Isometry3d::Identity();
    /// Sensor pose inside the file frame (PCD: VIEWPOINT; others identity).
    Eigen::Isometry3d T_file_sensor = Eigen::Isometry3d::Identity();
    double alpha_h_rad = 0.0;  ///< α stored in the file, radians; 0 = none
    double alpha_v_rad = 0.0;  ///< as alpha_h_rad, along elevation
};

/// The post-processing every format shares, done once here: transforms the points to the
/// world, drops non-finite, zero-range, below min_range_m, at-or-beyond max_range_m (range
/// from the sensor origin) and, if enabled, exact duplicates, counting each in Scan::dropped;
/// sets raw_points; α from config, else from the file, else estimate_alpha (logged at info).
Scan finish_scan(RawScan raw, const InputConfig& config);

/// Metres per file unit: config.unit_scale if set (> 0), else the format's default.
inline double unit_scale(const InputConfig& config, double format_default) {
    return config.unit_scale > 0.0 ? config.unit_scale : format_default;
}

/// Bytes a reader needs per point of a scan, an upper estimate: the raw point (3 doubles), the
/// kept point (3 floats) and its entry in the duplicate filter's hash set.
inline constexpr std::uint64_t kBytesPerReadPoint = 80;

/// Refuses (MemoryLimitError, io/memory_limit.hpp) a scan of `points` points whose reading
/// would need more than --max-memory, before anything is allocated for it.
void check_point_memory(const std::string& path, std::uint64_t points);

/// The whole file as bytes; throws naming the file if it cannot be opened or read, or if it is
/// larger than --max-memory.
std::string read_file_bytes(const std::string& path);

/// Writes bytes to PATH.tmp, then renames it to PATH, so no half-written file is left behind.
void write_file_atomic(const std::string& path, std::string_view bytes);

/// Parses a whole token as a double ("nan", "inf" accepted); nullopt if it is not a number.
std::optional<double> parse_double(std::string_view token);

/// Parses a whole token as a non-negative integer; nullopt if it is not one.
std::optional<std::size_t> parse_size(std::string_view token);

/// Splits on spaces, tabs and carriage returns (and commas if `commas`), dropping empties.
std::vector<std::string_view> split_tokens(std::string_view line, bool commas = false);

/// Appends the shortest text that reads back to exactly the same float (std::to_chars).
void append_number(std::string& out, float value);

/// Appends the shortest text that reads back to exactly the same double.
void append_number(std::string& out, double value);

/// The file name without folder and extension ("scan000" for "/a/scan000.3d").
std::string file_stem(const std::string& path);

/// Line-by-line view of a text buffer, counting lines from 1 and stripping a trailing '\r'.
class LineReader {
public:
    explicit LineReader(std::string_view text) : text_(text) {}
    /// The next line; false at the end of the text.
    bool next(std::string_view& line);
    /// Number of the line last returned (1-based).
    std::size_t line_number() const { return line_; }
    /// Byte offset just after the line last returned (where the next line starts).
    std::size_t offset() const { return pos_; }

private:
    std::string_view text_;
    std::size_t pos_ = 0;
    std::size_t line_ = 0;
};

}  // namespace recur3d::io
