// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The compact file `.r3d` (layout in docs/formats.md): a 12-byte header (magic, version, section
// count, CRC-32 of the header) and sections, each a 4-letter tag, a length, a CRC-32 of its
// payload and the payload. Little-endian, no padding. The payloads hold the entropy-coded
// streams of codec/ as they are; this file only lays them out and checks them.
//
// Usage:
//   io::R3dFile f = ...;                      // filled by pipeline/compress
//   io::write_r3d("scan.r3d", f);             // scan.r3d.tmp, then renamed
//   io::R3dFile g = io::read_r3d("scan.r3d"); // throws naming the file and the section
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codec/instance_coder.hpp"
#include "codec/residual_coder.hpp"

namespace recur3d::io {

/// Magic bytes and the format version this build reads and writes.
inline constexpr std::array<std::uint8_t, 4> kR3dMagic{'R', '3', 'D', 0x1A};
inline constexpr std::uint16_t kR3dVersion = 1;

/// One scan of the compressed data set.
struct R3dScan {
    std::string name;                                                  ///< scan name
    Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();  ///< sensor pose
    double alpha_rad = 0.0;     ///< the α that σ uses, radians
    double sigma_factor = 0.0;  ///< σ_i = sigma_factor · range_i (λ·tan(α/2), Eq. 13)
    std::uint64_t points = 0;   ///< data points of the scan the file was made from (N_s)
};

/// The coded alphabet, in the file or referenced by content hash.
struct R3dAlphabet {
    std::uint32_t words = 0;          ///< |A|
    std::uint64_t hash = 0;           ///< content hash of `bytes` (content_hash)
    std::vector<std::uint8_t> bytes;  ///< codec::encode_alphabet stream; empty when linked
    std::string link;                 ///< non-empty: the alphabet is the file of this name (an
                                      ///< .r3a next to this file) with this hash
};

/// The coded instances of one scan.
struct R3dInstances {
    std::uint32_t count = 0;          ///< instances
    std::vector<std::uint8_t> bytes;  ///< codec::encode_instances stream
};

/// Everything an .r3d file holds.
struct R3dFile {
    std::string writer;       ///< program and version that wrote it, e.g. "recur3d 0.2.0"
    std::string config_yaml;  ///< the effective config (YAML)
    std::vector<R3dScan> scans;
    R3dAlphabet alphabet;
    codec::InstanceQuantization quantization;   ///< position and rotation steps of the instances
    std::vector<R3dInstances> instances;        ///< one per scan
    std::vector<codec::ResidualScan> residual;  ///< one per scan
};

/// Size of each part of a file as written, for `inspect` and reports.
struct R3dSection {
    std::string tag;          ///< "CONF", "SCAN", "ALPH", "INST", "RESI"
    std::uint64_t bytes = 0;  ///< payload bytes plus the 16-byte section header
};

/// The file's bytes (header and sections); `sections` receives their sizes.
std::vector<std::uint8_t> serialize_r3d(const R3dFile& file,
                                        std::vector<R3dSection>* sections = nullptr);

/// Parses bytes; throws std::runtime_error "NAME: ..." naming the section and the problem for a
/// bad magic, a newer version, a bad CRC, a truncated section or inconsistent counts.
R3dFile parse_r3d(std::span<const std::uint8_t> bytes,
                  const std::string& name,
                  std::vector<R3dSection>* sections = nullptr);

/// Writes PATH via PATH.tmp and a rename; returns the file size.
std::uint64_t write_r3d(const std::string& path, const R3dFile& file);

/// Reads and parses a whole file.
R3dFile read_r3d(const std::string& path, std::vector<R3dSection>* sections = nullptr);

/// A standalone alphabet file (.r3a): the same container with one ALPH section.
std::uint64_t write_r3a(const std::string& path, const R3dAlphabet& alphabet);
R3dAlphabet read_r3a(const std::string& path);

/// 64-bit content hash of bytes (for linked alphabets).
std::uint64_t content_hash(std::span<const std::uint8_t> bytes);

}  // namespace recur3d::io
