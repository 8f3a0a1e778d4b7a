// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "io/hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "io/memory_limit.hpp"

namespace recur3d::io {
namespace {

// The error stack and the auto-print setting are per thread in a thread-safe HDF5 build, so
// printing is switched off on every thread that touches the library.
void quiet_hdf5() {
    thread_local bool done = false;
    if (!done) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        done = true;
    }
}

/// The innermost message of HDF5's error stack (where the failure was detected), then cleared.
std::string hdf5_reason() {
    std::string reason;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
            if (n == 0 && err->desc) *static_cast<std::string*>(data) = err->desc;
            return 0;
        },
        &reason);
    H5Eclear2(H5E_DEFAULT);
    return reason;
}

std::string normalized(const std::string& object) {
    if (object.empty() || object == "/") return "/";
    return object.front() == '/' ? object : "/" + object;
}

/// Owns one hid_t and closes it with the matching H5?close.
class Handle {
public:
    using Closer = herr_t (*)(hid_t);
    Handle() = default;
    Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    Handle(Handle&& other) noexcept
        : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, H5I_INVALID_HID);
            closer_ = other.closer_;
        }
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { reset(); }
    hid_t get() const { return id_; }
    void reset() {
        if (id_ >= 0 && closer_) closer_(id_);
        id_ = H5I_INVALID_HID;
    }

private:
    hid_t id_ = H5I_INVALID_HID;
    Closer closer_ = nullptr;
};

template <class T>
hid_t native_type() {
    if constexpr (std::same_as<T, float>) return H5T_NATIVE_FLOAT;
    if constexpr (std::same_as<T, double>) return H5T_NATIVE_DOUBLE;
    if constexpr (std::same_as<T, std::int32_t>) return H5T_NATIVE_INT32;
    if constexpr (std::same_as<T, std::uint32_t>) return H5T_NATIVE_UINT32;
    if constexpr (std::same_as<T, std::uint8_t>) return H5T_NATIVE_UINT8;
    if constexpr (std::same_as<T, std::int64_t>) return H5T_NATIVE_INT64;
    if constexpr (std::same_as<T, std::uint64_t>) return H5T_NATIVE_UINT64;
}

template <class T>
std::string type_label() {
    if constexpr (std::is_floating_point_v<T>) return "float" + std::to_string(8 * sizeof(T));
    if constexpr (std::is_signed_v<T>) return "int" + std::to_string(8 * sizeof(T));
    return "uint" + std::to_string(8 * sizeof(T));
}

/// "float32", "int64", "string", … for a file type, to say what was found.
std::string type_label(hid_t type) {
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t bits = 8 * H5Tget_size(type);
    switch (cls) {
        case H5T_FLOAT:
            return "float" + std::to_string(bits);
        case H5T_INTEGER:
            return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
        case H5T_STRING:
            return "string";
        case H5T_COMPOUND:
            return "compound";
        case H5T_ENUM:
            return "enum";
        case H5T_ARRAY:
            return "array";
        case H5T_VLEN:
            return "variable-length sequence";
        default:
            return "an unsupported type";
    }
}

/// True if the file type holds exactly T (same class, size and signedness).
template <class T>
bool type_matches(hid_t type) {
    const H5T_class_t cls = H5Tget_class(type);
    if (H5Tget_size(type) != sizeof(T)) return false;
    if constexpr (std::is_floating_point_v<T>) {
        return cls == H5T_FLOAT;
    } else {
        if (cls != H5T_INTEGER) return false;
        return (H5Tget_sign(type) == H5T_SGN_NONE) == std::is_unsigned_v<T>;
    }
}

std::string shape_text(const std::vector<std::size_t>& dims) {
    if (dims.empty()) return "a scalar";
    std::string s;
    for (std::size_t i = 0; i < dims.size(); ++i) {
        if (i) s += "×";
        s += dims[i] == kAnyExtent ? "any" : std::to_string(dims[i]);
    }
    return s;
}

}  // namespace

// Deflate codes at most 258 bytes with a 1-bit-per-literal minimum of ~2 bits: no block inflates
// more than 1032 times; shuffle and fletcher32 do not change the size. With some slack for the
// chunk index and partial chunks.
constexpr std::uint64_t kDeflateMaxRatio = 1100;

struct H5File::Impl {
    std::string path;      // the final path
    std::string tmp_path;  // PATH.tmp while writing, "" when read-only
    Handle file;
    std::uint64_t file_bytes = 0;  // size of the file opened for reading

    /// Refuses a read of `bytes` that the file cannot hold or the memory limit does not allow,
    /// before the buffer for it is allocated.
    void check_size(const std::string& object, const std::string& what, std::uint64_t bytes) const {
        check_memory(path + ": " + object, what, bytes);
        if (!tmp_path.empty() || bytes <= file_bytes) return;
        fail(object, what + " needs " + std::to_string(bytes) + " bytes, more than the whole " +
                         std::to_string(file_bytes) + "-byte file");
    }

    /// The stored bytes of a dataset against the bytes its extents declare: unfiltered data must
    /// be all there, deflated data can inflate at most kDeflateMaxRatio times. External files and
    /// virtual datasets (data in other files) are refused.
    void check_storage(hid_t dset, const std::string& p, std::uint64_t bytes) const {
        const Handle dcpl(check(H5Dget_create_plist(dset), p, "cannot get creation properties"),
                          H5Pclose);
        const H5D_layout_t layout = H5Pget_layout(dcpl.get());
        if (layout == H5D_VIRTUAL)
            fail(p,
                 "expected data stored in this file, found a virtual "
                 "dataset (data in other files)");
        if (check(H5Pget_external_count(dcpl.get()), p, "cannot query external storage") > 0)
            fail(p, "expected data stored in this file, found external raw data files");
        const int nfilters = check(H5Pget_nfilters(dcpl.get()), p, "cannot query filters");
        bool bounded = true;
        for (int i = 0; i < nfilters; ++i) {
            unsigned flags = 0, config = 0;
            std::size_t cd_count = 0;
            const H5Z_filter_t f = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags,
                                                  &cd_count, nullptr, 0, nullptr, &config);
            if (f != H5Z_FILTER_DEFLATE && f != H5Z_FILTER_SHUFFLE && f != H5Z_FILTER_FLETCHER32)
                bounded = false;
        }
        const hsize_t stored = H5Dget_storage_size(dset);
        const std::string declared = std::to_string(bytes) + " bytes declared by its shape";
        if (nfilters == 0 && stored < bytes)
            fail(p, "expected " + declared + ", found " + std::to_string(stored) +
                        " bytes stored (truncated or corrupt?)");
        if (nfilters > 0 && bounded && bytes / kDeflateMaxRatio > stored)
            fail(p, "expected " + declared + " to inflate from at most " +
                        std::to_string(kDeflateMaxRatio) + " times fewer, found only " +
                        std::to_string(stored) + " compressed bytes stored (corrupt?)");
    }

    [[noreturn]] void fail(const std::string& object, const std::string& what) const {
        std::string message = path + ": ";
        if (!object.empty()) message += object + ": ";
        message += what;
        const std::string reason = hdf5_reason();
        if (!reason.empty()) message += " (HDF5: " + reason + ")";
        throw std::runtime_error(message);
    }

    /// Throws naming the object when an HDF5 call returned a negative value.
    template <class R>
    R check(R result, const std::string& object, const std::string& what) const {
        if (result < 0) fail(object, what);
        return result;
    }

    void require_open(const std::string& object) const {
        if (file.get() < 0) fail(object, "file is closed (already committed?)");
    }
    void require_writable(const std::string& object) const {
        require_open(object);
        if (tmp_path.empty()) fail(object, "file is open read-only");
    }

    // Creates the groups on the way to `p` that are missing (and `p` itself if `self`), each
    // without modification times: HDF5's intermediate groups would take the default group
    // properties, which store them, and the same content would then give other bytes a second
    // later.
    void make_groups(const std::string& p, bool self) const {
        Handle gcpl;  // made for the first missing group; every group below it is missing too
        std::size_t pos = 0;
        while (pos != std::string::npos) {
            pos = p.find('/', pos + 1);
            if (pos == std::string::npos && !self) break;
            const std::string prefix = p.substr(0, pos);
            if (gcpl.get() < 0) {
                if (exists(prefix)) continue;
                gcpl = Handle(check(H5Pcreate(H5P_GROUP_CREATE), p, "H5Pcreate"), H5Pclose);
                check(H5Pset_obj_track_times(gcpl.get(), 0), p, "H5Pset_obj_track_times");
            }
            const Handle group(
                check(H5Gcreate2(file.get(), prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                      p, "cannot create group " + prefix),
                H5Gclose);
        }
    }

    bool exists(const std::string& object) const {
        const std::string p = normalized(object);
        if (p == "/") return true;
        // H5Lexists fails (rather than returning false) when a parent is missing, so walk down.
        std::size_t pos = 0;
        while (pos != std::string::npos) {
            pos = p.find('/', pos + 1);
            const std::string prefix = p.substr(0, pos);
            const htri_t link = H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT);
            if (link <= 0) {
                H5Eclear2(H5E_DEFAULT);
                return false;
            }
            const htri_t obj = H5Oexists_by_name(file.get(), prefix.c_str(), H5P_DEFAULT);
            if (obj <= 0) {
                H5Eclear2(H5E_DEFAULT);
                return false;
            }
        }
        return true;
    }

    Handle open_object(const std::string& object) const {
        require_open(object);
        const std::string p = normalized(object);
        if (!exists(p)) fail(p, "no such group or dataset");
        return Handle(check(H5Oopen(file.get(), p.c_str(), H5P_DEFAULT), p, "cannot open object"),
                      H5Oclose);
    }

    Handle open_dataset(const std::string& object) const {
        require_open(object);
        const std::string p = normalized(object);
        if (!exists(p)) fail(p, "dataset not found");
        H5O_info_t info;
        check(H5Oget_info_by_name(file.get(), p.c_str(), &info, H5P_DEFAULT), p,
              "cannot query object");
        if (info.type != H5O_TYPE_DATASET) fail(p, "expected a dataset, found a group");
        return Handle(check(H5Dopen2(file.get(), p.c_str(), H5P_DEFAULT), p, "cannot open dataset"),
                      H5Dclose);
    }

    std::string attr_label(const std::string& object, const std::string& name) const {
        return "attribute '" + name + "' of '" + normalized(object) + "'";
    }

    Handle open_attr(const std::string& object, const std::string& name) const {
        const Handle obj = open_object(object);
        const std::string label = attr_label(object, name);
        const htri_t present = check(H5Aexists(obj.get(), name.c_str()), label, "cannot query");
        if (!present) fail("", label + " not found");
        return Handle(check(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), label, "cannot open"),
                      H5Aclose);
    }

    /// Opens an attribute for writing, replacing an existing one of that name.
    Handle create_attr(const std::string& object,
                       const std::string& name,
                       hid_t file_type,
                       hid_t space) const {
        require_writable(object);
        const Handle obj = open_object(object);
        const std::string label = attr_label(object, name);
        if (check(H5Aexists(obj.get(), name.c_str()), label, "cannot query") > 0)
            check(H5Adelete(obj.get(), name.c_str()), label, "cannot replace");
        return Handle(
            check(H5Acreate2(obj.get(), name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                  label, "cannot create"),
            H5Aclose);
    }

    /// Reads a scalar numeric attribute of exactly type T.
    template <class T>
    T read_scalar_attr(const std::string& object, const std::string& name) const {
        const Handle attr = open_attr(object, name);
        const std::string label = attr_label(object, name);
        const Handle type(check(H5Aget_type(attr.get()), label, "cannot get type"), H5Tclose);
        const Handle space(check(H5Aget_space(attr.get()), label, "cannot get space"), H5Sclose);
        const hssize_t n = check(H5Sget_simple_extent_npoints(space.get()), label, "bad space");
        if (!type_matches<T>(type.get()) || n != 1)
            fail("", label + ": expected one " + type_label<T>() + ", found " + std::to_string(n) +
                         " of " + type_label(type.get()));
        T value{};
        check(H5Aread(attr.get(), native_type<T>(), &value), label, "cannot read");
        return value;
    }

    template <class T>
    void write_scalar_attr(const std::string& object, const std::string& name, T value) const {
        const Handle space(check(H5Screate(H5S_SCALAR), object, "cannot create dataspace"),
                           H5Sclose);
        const Handle attr = create_attr(object, name, native_type<T>(), space.get());
        check(H5Awrite(attr.get(), native_type<T>(), &value), attr_label(object, name),
              "cannot write");
    }

    /// Creates the dataset (chunked + deflated when large) and writes the values.
    template <class T>
    void write_array(const std::string& object,
                     std::span<const T> values,
                     const std::vector<std::size_t>& dims,
                     int deflate_level) const {
        require_writable(object);
        const std::string p = normalized(object);
        if (deflate_level < 0 || deflate_level > 9)
            fail(p, "deflate level must be 0..9, got " + std::to_string(deflate_level));
        std::size_t count = 1;
        for (auto d : dims) count *= d;
        if (values.size() != count)
            fail(p, "shape " + shape_text(dims) + " needs " + std::to_string(count) +
                        " values, got " + std::to_string(values.size()));
        if (exists(p)) fail(p, "dataset already exists");

        std::vector<hsize_t> hdims(dims.begin(), dims.end());
        const Handle space(
            check(H5Screate_simple(static_cast<int>(hdims.size()), hdims.data(), nullptr), p,
                  "cannot create dataspace"),
            H5Sclose);
        make_groups(p, false);
        const Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), p, "H5Pcreate"), H5Pclose);
        check(H5Pset_obj_track_times(dcpl.get(), 0), p, "H5Pset_obj_track_times");
        if (count * sizeof(T) >= kChunkMinBytes) {
            // Whole rows per chunk, about 256 KiB each: well inside HDF5's 1 MiB chunk cache.
            constexpr std::size_t kChunkBytes = 256 * 1024;
            std::vector<hsize_t> chunk = hdims;
            const std::size_t row_bytes = (dims.size() == 2 ? dims[1] : 1) * sizeof(T);
            chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(hdims[0], kChunkBytes / row_bytes));
            check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), p,
                  "H5Pset_chunk");
            if (deflate_level > 0) {
                if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0)
                    fail(p, "this HDF5 library has no deflate (zlib) filter");
                check(H5Pset_shuffle(dcpl.get()), p, "H5Pset_shuffle");
                check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate_level)), p,
                      "H5Pset_deflate");
            }
        }
        const Handle dset(check(H5Dcreate2(file.get(), p.c_str(), native_type<T>(), space.get(),
                                           H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                                p, "cannot create dataset"),
                          H5Dclose);
        // HDF5 rejects a null buffer even for an empty selection.
        if (count > 0)
            check(H5Dwrite(dset.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                           values.data()),
                  p, "cannot write dataset");
    }

    /// Reads a dataset of rank dims.size(), checking type and the extents that are not kAnyExtent.
    template <class T>
    std::vector<T> read_array(const std::string& object, std::vector<std::size_t>& dims) const {
        const std::string p = normalized(object);
        const Handle dset = open_dataset(p);
        const Handle type(check(H5Dget_type(dset.get()), p, "cannot get type"), H5Tclose);
        const Handle space(check(H5Dget_space(dset.get()), p, "cannot get dataspace"), H5Sclose);
        const int rank = check(H5Sget_simple_extent_ndims(space.get()), p, "bad dataspace");
        std::vector<hsize_t> found(static_cast<std::size_t>(rank));
        if (rank > 0)
            check(H5Sget_simple_extent_dims(space.get(), found.data(), nullptr), p, "dims");
        std::vector<std::size_t> found_dims(found.begin(), found.end());
        bool shape_ok = found_dims.size() == dims.size();
        for (std::size_t i = 0; shape_ok && i < dims.size(); ++i)
            shape_ok = dims[i] == kAnyExtent || dims[i] == found_dims[i];
        if (!shape_ok)
            fail(p, "expected shape " + shape_text(dims) + " (rank " + std::to_string(dims.size()) +
                        "), found " + shape_text(found_dims) + " (rank " + std::to_string(rank) +
                        ")");
        if (!type_matches<T>(type.get()))
            fail(p, "expected " + type_label<T>() + " elements, found " + type_label(type.get()));
        std::size_t count = 1;
        for (auto d : found_dims) count = checked_mul(path + ": " + p + ": shape", count, d);
        const std::uint64_t bytes = checked_mul(path + ": " + p + ": shape", count, sizeof(T));
        if (count > 0) {
            check_memory(path + ": " + p,
                         "a " + shape_text(found_dims) + " array of " + type_label<T>(), bytes);
            check_storage(dset.get(), p, bytes);
        }
        std::vector<T> values(count);
        if (count > 0)
            check(
                H5Dread(dset.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                p, "cannot read dataset (file truncated or corrupt?)");
        dims = found_dims;
        return values;
    }
};

H5File::H5File(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
H5File::H5File(H5File&&) noexcept = default;
H5File& H5File::operator=(H5File&& other) noexcept {
    if (this != &other) {
        H5File old(std::move(*this));  // closes (and removes an uncommitted tmp) of what we held
        impl_ = std::move(other.impl_);
    }
    return *this;
}

H5File::~H5File() {
    if (!impl_) return;
    impl_->file.reset();
    if (!impl_->tmp_path.empty()) {
        std::error_code ignored;
        std::filesystem::remove(impl_->tmp_path, ignored);
    }
}

H5File H5File::create(const std::string& path) {
    quiet_hdf5();
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    const std::string tmp = path + ".tmp";
    const Handle fcpl(impl->check(H5Pcreate(H5P_FILE_CREATE), "", "H5Pcreate"), H5Pclose);
    // No modification times in object headers: the same content gives the same bytes.
    impl->check(H5Pset_obj_track_times(fcpl.get(), 0), "", "H5Pset_obj_track_times");
    const Handle fapl(impl->check(H5Pcreate(H5P_FILE_ACCESS), "", "H5Pcreate"), H5Pclose);
    // The 1.8 object format: readable by any HDF5 ≥ 1.8, and attributes may exceed 64 KiB.
    impl->check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), "",
                "H5Pset_libver_bounds");
    impl->check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "", "H5Pset_fclose_degree");
    const hid_t id = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
    if (id < 0) impl->fail("", "cannot create " + tmp);
    impl->file = Handle(id, H5Fclose);
    impl->tmp_path = tmp;
    return H5File(std::move(impl));
}

H5File H5File::open_read(const std::string& path) {
    quiet_hdf5();
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) impl->fail("", "no such file");
    if (std::filesystem::is_directory(path, ec)) impl->fail("", "is a directory, not an HDF5 file");
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) impl->fail("", "cannot open for reading");
    }
    const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
    if (is_hdf5 <= 0) {
        H5Eclear2(H5E_DEFAULT);
        throw std::runtime_error(path + ": not an HDF5 file (no HDF5 signature)");
    }
    const Handle fapl(impl->check(H5Pcreate(H5P_FILE_ACCESS), "", "H5Pcreate"), H5Pclose);
    impl->check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "", "H5Pset_fclose_degree");
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
    if (id < 0) impl->fail("", "cannot open HDF5 file (truncated or corrupt?)");
    impl->file = Handle(id, H5Fclose);
    hsize_t file_bytes = 0;
    impl->check(H5Fget_filesize(id, &file_bytes), "", "cannot get the file size");
    impl->file_bytes = file_bytes;
    return H5File(std::move(impl));
}

void H5File::commit() {
    impl_->require_writable("");
    const hid_t id = impl_->file.get();
    // Close explicitly to see its result: a failed final flush must not be renamed into place.
    const herr_t closed = H5Fclose(id);
    impl_->file = Handle();
    if (closed < 0) impl_->fail("", "cannot close " + impl_->tmp_path);
    std::error_code ec;
    std::filesystem::rename(impl_->tmp_path, impl_->path, ec);
    if (ec) impl_->fail("", "cannot rename " + impl_->tmp_path + " onto it: " + ec.message());
    impl_->tmp_path.clear();
}

const std::string& H5File::path() const { return impl_->path; }

void H5File::create_group(const std::string& path) {
    impl_->require_writable(path);
    const std::string p = normalized(path);
    if (impl_->exists(p)) {
        H5O_info_t info;
        impl_->check(H5Oget_info_by_name(impl_->file.get(), p.c_str(), &info, H5P_DEFAULT), p,
                     "cannot query object");
        if (info.type != H5O_TYPE_GROUP) impl_->fail(p, "exists and is not a group");
        return;
    }
    impl_->make_groups(p, true);
}

bool H5File::has(const std::string& path) const {
    impl_->require_open(path);
    return impl_->exists(path);
}

std::vector<std::string> H5File::list(const std::string& group) const {
    const std::string p = normalized(group);
    const Handle obj = impl_->open_object(p);
    H5O_info_t info;
    impl_->check(H5Oget_info(obj.get(), &info), p, "cannot query object");
    if (info.type != H5O_TYPE_GROUP) impl_->fail(p, "expected a group, found a dataset");
    std::vector<std::string> names;
    hsize_t index = 0;
    impl_->check(H5Literate(
                     obj.get(), H5_INDEX_NAME, H5_ITER_INC, &index,
                     [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
                         static_cast<std::vector<std::string>*>(data)->emplace_back(name);
                         return 0;
                     },
                     &names),
                 p, "cannot list group");
    std::sort(names.begin(), names.end());
    return names;
}

bool H5File::has_attr(const std::string& object, const std::string& name) const {
    const Handle obj = impl_->open_object(object);
    return impl_->check(H5Aexists(obj.get(), name.c_str()), impl_->attr_label(object, name),
                        "cannot query") > 0;
}

void H5File::write_attr_string(const std::string& object,
                               const std::string& name,
                               const std::string& value) {
    const std::string label = impl_->attr_label(object, name);
    // Fixed length (at least 1: HDF5 has no zero-size type), null-padded, UTF-8.
    const Handle type(impl_->check(H5Tcopy(H5T_C_S1), label, "H5Tcopy"), H5Tclose);
    impl_->check(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), label,
                 "H5Tset_size");
    impl_->check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), label, "H5Tset_strpad");
    impl_->check(H5Tset_cset(type.get(), H5T_CSET_UTF8), label, "H5Tset_cset");
    const Handle space(impl_->check(H5Screate(H5S_SCALAR), label, "H5Screate"), H5Sclose);
    const Handle attr = impl_->create_attr(object, name, type.get(), space.get());
    std::string buffer = value;
    buffer.resize(std::max<std::size_t>(1, value.size()), '\0');
    impl_->check(H5Awrite(attr.get(), type.get(), buffer.data()), label, "cannot write");
}

void H5File::write_attr_double(const std::string& object, const std::string& name, double value) {
    impl_->write_scalar_attr(object, name, value);
}
void H5File::write_attr_int64(const std::string& object,
                              const std::string& name,
                              std::int64_t value) {
    impl_->write_scalar_attr(object, name, value);
}
void H5File::write_attr_uint64(const std::string& object,
                               const std::string& name,
                               std::uint64_t value) {
    impl_->write_scalar_attr(object, name, value);
}

void H5File::write_attr_doubles(const std::string& object,
                                const std::string& name,
                                std::span<const double> values) {
    const std::string label = impl_->attr_label(object, name);
    const hsize_t n = values.size();
    const Handle space(impl_->check(H5Screate_simple(1, &n, nullptr), label, "H5Screate_simple"),
                       H5Sclose);
    const Handle attr = impl_->create_attr(object, name, H5T_NATIVE_DOUBLE, space.get());
    if (n > 0)
        impl_->check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, values.data()), label, "cannot write");
}

std::string H5File::read_attr_string(const std::string& object, const std::string& name) const {
    const Handle attr = impl_->open_attr(object, name);
    const std::string label = impl_->attr_label(object, name);
    const Handle type(impl_->check(H5Aget_type(attr.get()), label, "cannot get type"), H5Tclose);
    const Handle space(impl_->check(H5Aget_space(attr.get()), label, "cannot get space"), H5Sclose);
    const hssize_t n = impl_->check(H5Sget_simple_extent_npoints(space.get()), label, "bad space");
    if (H5Tget_class(type.get()) != H5T_STRING || n != 1)
        impl_->fail("", label + ": expected one string, found " + std::to_string(n) + " of " +
                            type_label(type.get()));
    if (impl_->check(H5Tis_variable_str(type.get()), label, "H5Tis_variable_str") > 0) {
        // Written by other tools (h5py writes variable-length strings).
        const Handle mem(impl_->check(H5Tcopy(H5T_C_S1), label, "H5Tcopy"), H5Tclose);
        impl_->check(H5Tset_size(mem.get(), H5T_VARIABLE), label, "H5Tset_size");
        impl_->check(H5Tset_cset(mem.get(), H5Tget_cset(type.get())), label, "H5Tset_cset");
        char* text = nullptr;
        impl_->check(H5Aread(attr.get(), mem.get(), &text), label, "cannot read");
        std::string value = text ? text : "";
        H5free_memory(text);
        return value;
    }
    const std::size_t size = H5Tget_size(type.get());
    impl_->check_size(label, "a string of " + std::to_string(size) + " bytes", size);
    std::string value(size, '\0');
    impl_->check(H5Aread(attr.get(), type.get(), value.data()), label, "cannot read");
    value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
    return value;
}

double H5File::read_attr_double(const std::string& object, const std::string& name) const {
    return impl_->read_scalar_attr<double>(object, name);
}
std::int64_t H5File::read_attr_int64(const std::string& object, const std::string& name) const {
    return impl_->read_scalar_attr<std::int64_t>(object, name);
}
std::uint64_t H5File::read_attr_uint64(const std::string& object, const std::string& name) const {
    return impl_->read_scalar_attr<std::uint64_t>(object, name);
}

std::vector<double> H5File::read_attr_doubles(const std::string& object,
                                              const std::string& name) const {
    const Handle attr = impl_->open_attr(object, name);
    const std::string label = impl_->attr_label(object, name);
    const Handle type(impl_->check(H5Aget_type(attr.get()), label, "cannot get type"), H5Tclose);
    const Handle space(impl_->check(H5Aget_space(attr.get()), label, "cannot get space"), H5Sclose);
    const int rank = impl_->check(H5Sget_simple_extent_ndims(space.get()), label, "bad space");
    const hssize_t n = impl_->check(H5Sget_simple_extent_npoints(space.get()), label, "bad space");
    if (!type_matches<double>(type.get()) || rank != 1)
        impl_->fail("", label + ": expected a 1-D float64 array, found rank " +
                            std::to_string(rank) + " of " + type_label(type.get()));
    impl_->check_size(label, std::to_string(n) + " float64 values",
                      checked_mul(path() + ": " + label, static_cast<std::uint64_t>(n), 8));
    std::vector<double> values(static_cast<std::size_t>(n));
    if (n > 0)
        impl_->check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, values.data()), label, "cannot read");
    return values;
}

template <H5Element T>
void H5File::write_1d(const std::string& path, std::span<const T> values, int deflate_level) {
    impl_->write_array<T>(path, values, {values.size()}, deflate_level);
}

template <H5Element T>
void H5File::write_2d(const std::string& path,
                      std::span<const T> values,
                      std::size_t rows,
                      std::size_t cols,
                      int deflate_level) {
    impl_->write_array<T>(path, values, {rows, cols}, deflate_level);
}

template <H5Element T>
std::vector<T> H5File::read_1d(const std::string& path) const {
    std::vector<std::size_t> dims{kAnyExtent};
    return impl_->read_array<T>(path, dims);
}

template <H5Element T>
H5Array2d<T> H5File::read_2d(const std::string& path, std::size_t rows, std::size_t cols) const {
    std::vector<std::size_t> dims{rows, cols};
    H5Array2d<T> array;
    array.values = impl_->read_array<T>(path, dims);
    array.rows = dims[0];
    array.cols = dims[1];
    return array;
}

std::vector<std::size_t> H5File::shape(const std::string& path) const {
    const std::string p = normalized(path);
    const Handle dset = impl_->open_dataset(p);
    const Handle space(impl_->check(H5Dget_space(dset.get()), p, "cannot get dataspace"), H5Sclose);
    const int rank = impl_->check(H5Sget_simple_extent_ndims(space.get()), p, "bad dataspace");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0)
        impl_->check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), p, "dims");
    return {dims.begin(), dims.end()};
}

#define RECUR3D_H5_INSTANTIATE(T)                                                          \
    template void H5File::write_1d<T>(const std::string&, std::span<const T>, int);        \
    template void H5File::write_2d<T>(const std::string&, std::span<const T>, std::size_t, \
                                      std::size_t, int);                                   \
    template std::vector<T> H5File::read_1d<T>(const std::string&) const;                  \
    template H5Array2d<T> H5File::read_2d<T>(const std::string&, std::size_t, std::size_t) const;
RECUR3D_H5_INSTANTIATE(float)
RECUR3D_H5_INSTANTIATE(double)
RECUR3D_H5_INSTANTIATE(std::int32_t)
RECUR3D_H5_INSTANTIATE(std::uint32_t)
RECUR3D_H5_INSTANTIATE(std::uint8_t)
RECUR3D_H5_INSTANTIATE(std::int64_t)
RECUR3D_H5_INSTANTIATE(std::uint64_t)
#undef RECUR3D_H5_INSTANTIATE

void write_format(H5File& file, const std::string& name, std::int64_t version) {
    file.write_attr_string("/", "format", name);
    file.write_attr_int64("/", "format_version", version);
}

std::int64_t check_format(const H5File& file, const std::string& expected_name, int max_version) {
    if (!file.has_attr("/", "format"))
        throw std::runtime_error(file.path() + ": not a " + expected_name +
                                 " file (no format attribute)");
    const std::string found = file.read_attr_string("/", "format");
    if (found != expected_name)
        throw std::runtime_error(file.path() + ": not a " + expected_name +
                                 " file (format attribute is '" + found + "')");
    if (!file.has_attr("/", "format_version"))
        throw std::runtime_error(file.path() + ": " + expected_name +
                                 " file without a format_version attribute");
    const std::int64_t version = file.read_attr_int64("/", "format_version");
    if (version > max_version)
        throw std::runtime_error(file.path() + ": " + expected_name + " version " +
                                 std::to_string(version) + " is newer than this recur3d reads (≤ " +
                                 std::to_string(max_version) + ")");
    if (version < 1)
        throw std::runtime_error(file.path() + ": " + expected_name + " version " +
                                 std::to_string(version) + " is not a valid version (≥ 1)");
    return version;
}

}  // namespace recur3d::io
