// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
//
// A small RAII layer over the HDF5 C API; hdf5.h stays inside io/hdf5.cpp. Every failure throws
// std::runtime_error "FILE: OBJECT: what was expected, what was found" (HDF5's own reason appended
// where it has one); HDF5's automatic error printing is off.
//
// Writing (to PATH.tmp; commit() renames it onto PATH; without commit() the tmp is removed):
//     io::H5File f = io::H5File::create(path);
//     io::write_format(f, "recur3d.features", 1);           // root attrs format, format_version
//     f.write_attr_string("/", "config", yaml_text);
//     f.create_group("scans/000000");                      // intermediate groups too; idempotent
//     f.write_attr_double("scans/000000", "alpha_h_rad", 0.0087);
//     f.write_2d<float>("scans/000000/points", std::span<const float>(xyz), n, 3);  // row-major
//     f.write_1d("scans/000000/kind", kinds);               // std::vector<std::uint8_t>
//     f.commit();
// Reading:
//     io::H5File f = io::H5File::open_read(path);          // clear error: missing / not HDF5
//     io::check_format(f, "recur3d.features", 1);          // returns the file's version
//     for (const auto& name : f.list("scans")) { ... }     // children sorted by name
//     auto pts = f.read_2d<float>("scans/000000/points", io::kAnyExtent, 3);  // pts.rows × 3
//     std::vector<std::uint8_t> k = f.read_1d<std::uint8_t>("scans/000000/kind");
//     double a = f.read_attr_double("scans/000000", "alpha_h_rad");  // missing → error naming it
// Reads check rank, shape and element type first. Object paths are relative to the root ("a/b"
// and "/a/b" are the same); "/" is the root group. Element types: float, double, std::int32_t,
// std::uint32_t, std::uint8_t, std::int64_t, std::uint64_t. Arrays of at least kChunkMinBytes are
// chunked and deflated (zlib, with the shuffle filter); smaller ones are stored contiguous.
// Files are reproducible (no object times): the same writes give the same bytes.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace recur3d::io {

/// Element types a dataset may hold.
template <class T>
concept H5Element =
    std::same_as<T, float> || std::same_as<T, double> || std::same_as<T, std::int32_t> ||
    std::same_as<T, std::uint32_t> || std::same_as<T, std::uint8_t> ||
    std::same_as<T, std::int64_t> || std::same_as<T, std::uint64_t>;

/// Default zlib level of chunked datasets; 0 = no compression, 1..9.
inline constexpr int kDefaultDeflate = 4;
/// Arrays of at least this many bytes are chunked (and deflated when the level is > 0).
inline constexpr std::size_t kChunkMinBytes = 16 * 1024;
/// An extent read_2d accepts whatever its value.
inline constexpr std::size_t kAnyExtent = std::numeric_limits<std::size_t>::max();

/// A 2-D array as read from a dataset: row-major values, rows × cols.
template <class T>
struct H5Array2d {
    std::vector<T> values;  ///< rows·cols values, row-major
    std::size_t rows = 0;
    std::size_t cols = 0;
};

/// An open HDF5 file: created for writing (via PATH.tmp) or opened read-only. Move-only. Not for
/// concurrent use of one object from several threads (the library itself is built thread-safe).
class H5File {
public:
    /// Creates PATH.tmp (truncating an old one); commit() makes it PATH.
    static H5File create(const std::string& path);
    /// Opens an existing HDF5 file read-only; throws for a missing file or one that is not HDF5.
    static H5File open_read(const std::string& path);

    H5File(H5File&&) noexcept;
    H5File& operator=(H5File&&) noexcept;
    H5File(const H5File&) = delete;
    H5File& operator=(const H5File&) = delete;
    /// Closes; a created file that was not committed is removed (PATH.tmp), PATH stays untouched.
    ~H5File();

    /// Closes the created file and renames PATH.tmp onto PATH. The object is closed afterwards.
    void commit();
    /// The final path (PATH, not PATH.tmp).
    const std::string& path() const;

    /// Creates a group and any missing parents; does nothing if the group exists.
    void create_group(const std::string& path);
    /// True if a group or dataset exists at path (missing parents give false).
    bool has(const std::string& path) const;
    /// Names of the children (groups and datasets) of a group, sorted by name.
    std::vector<std::string> list(const std::string& group) const;
    /// True if the object at path has the attribute.
    bool has_attr(const std::string& object, const std::string& name) const;

    /// Attribute writers on any object (group or dataset); an existing attribute is replaced.
    void write_attr_string(const std::string& object,
                           const std::string& name,
                           const std::string& value);
    void write_attr_double(const std::string& object, const std::string& name, double value);
    void write_attr_int64(const std::string& object, const std::string& name, std::int64_t value);
    void write_attr_uint64(const std::string& object, const std::string& name, std::uint64_t value);
    void write_attr_doubles(const std::string& object,
                            const std::string& name,
                            std::span<const double> values);

    /// Attribute readers; a missing attribute or one of another type is an error naming it.
    std::string read_attr_string(const std::string& object, const std::string& name) const;
    double read_attr_double(const std::string& object, const std::string& name) const;
    std::int64_t read_attr_int64(const std::string& object, const std::string& name) const;
    std::uint64_t read_attr_uint64(const std::string& object, const std::string& name) const;
    std::vector<double> read_attr_doubles(const std::string& object, const std::string& name) const;

    /// Writes a new 1-D dataset (parents created); deflate_level 0..9.
    template <H5Element T>
    void write_1d(const std::string& path,
                  std::span<const T> values,
                  int deflate_level = kDefaultDeflate);
    template <H5Element T>
    void write_1d(const std::string& path,
                  const std::vector<T>& values,
                  int deflate_level = kDefaultDeflate) {
        write_1d<T>(path, std::span<const T>(values), deflate_level);
    }
    /// Writes a new 2-D dataset rows × cols from row-major values (values.size() == rows·cols).
    template <H5Element T>
    void write_2d(const std::string& path,
                  std::span<const T> values,
                  std::size_t rows,
                  std::size_t cols,
                  int deflate_level = kDefaultDeflate);

    /// Reads a 1-D dataset of exactly type T (class, size, sign checked before reading).
    template <H5Element T>
    std::vector<T> read_1d(const std::string& path) const;
    /// Reads a 2-D dataset of type T; rows/cols other than kAnyExtent must match.
    template <H5Element T>
    H5Array2d<T> read_2d(const std::string& path,
                         std::size_t rows = kAnyExtent,
                         std::size_t cols = kAnyExtent) const;
    /// Extents of a dataset (1 or 2 entries for the datasets this layer writes).
    std::vector<std::size_t> shape(const std::string& path) const;

private:
    struct Impl;  // the HDF5 handles; defined in io/hdf5.cpp
    explicit H5File(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

/// Writes the root attributes "format" (string) and "format_version" (int64).
void write_format(H5File& file, const std::string& name, std::int64_t version);

/// Checks the root attributes "format" == expected_name and 1 ≤ "format_version" ≤ max_version;
/// throws "FILE: not a NAME file (format attribute is 'X')" or "FILE: NAME version V is newer than
/// this recur3d reads (≤ M)". Returns the file's version.
std::int64_t check_format(const H5File& file, const std::string& expected_name, int max_version);

}  // namespace recur3d::io
